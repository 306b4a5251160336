// sa launch FILE: start a deployment; sa run-process: one process of it (used by launch).
#include <optional>

#include "sa/launcher/launcher.hpp"
#include "sa/runtime/deployment.hpp"
#include "sa/tools/checks.hpp"
#include "sa/tools/command.hpp"

namespace {

struct LaunchArgs {
  std::string file;
  std::vector<std::string> set;
  double duration_s = 0.0;
  std::string host;
  std::string process;
  double status_s = 5.0;
  bool check = false;
  bool print_dds = false;
  double peer_timeout_s = -1;
  std::string security;
};

void setup(CLI::App& app) {
  auto args = std::make_shared<LaunchArgs>();
  auto* launch = app.add_subcommand("launch", "Start a deployment (deployment/*.yaml) on this host");
  launch->add_option("file", args->file, "Deployment file")->required()->check(CLI::ExistingFile);
  launch->add_option("--set", args->set, "Override a deployment variable: name=value (repeatable)");
  launch->add_option("--duration", args->duration_s, "Stop after this many seconds (default: until Ctrl-C)");
  launch->add_option("--host", args->host,
                     "Start the processes of this host (two-host deployments; default: the host whose address "
                     "is configured on this machine)");
  launch->add_option("--status-interval", args->status_s, "Seconds between status tables (0: none)")
      ->check(sa::tools::number_in(0, 3600));
  launch->add_flag("--check", args->check,
                   "Run the pre-flight checks only and print each with its verdict (exit 3 on a FAIL)");
  launch->add_flag("--print-dds-config", args->print_dds,
                   "Print the DDS (Cyclone XML) configuration generated for this host and exit");
  launch->add_option("--security", args->security,
                     "DDS Security directory from `sa security init` (overrides the file's security:): every "
                     "process joins with its own identity");
  launch->add_option("--peer-timeout", args->peer_timeout_s,
                     "Seconds to wait for the other hosts' launchers (default 5 with --check, 60 before a start)")
      ->check(sa::tools::number_in(0, 3600));
  launch->footer(
      "Exit codes: 0 clean stop, 1 a process failed, 2 configuration error, 3 pre-flight refused.\n"
      "Two hosts: run `sa launch FILE --host NAME` on each (docs/two_host.md).");
  launch->callback([args] {
    sa::launcher::LaunchOptions o;
    o.file = args->file;
    o.vars = sa::runtime::parse_overrides(args->set);
    if (args->duration_s > 0) o.duration_s = args->duration_s;  // --duration is checked finite and > 0
    o.host = args->host;
    o.status_interval_s = args->status_s;
    o.check_only = args->check;
    o.print_dds_config = args->print_dds;
    if (args->peer_timeout_s >= 0) o.peer_timeout_s = args->peer_timeout_s;
    o.security = args->security;
    sa::tools::set_exit_code(sa::launcher::launch(o));
  });

  auto* run = app.add_subcommand("run-process", "Run one process of a deployment in this process (used by launch)");
  run->group("");  // internal: hidden from --help
  run->add_option("file", args->file, "Deployment file")->required()->check(CLI::ExistingFile);
  run->add_option("--process", args->process, "Process name")->required();
  run->add_option("--set", args->set, "Override a deployment variable: name=value");
  run->add_option("--duration", args->duration_s, "Stop after this many seconds");
  run->add_option("--security", args->security, "DDS Security directory");
  run->callback([args] {
    std::optional<double> d;
    if (args->duration_s > 0) d = args->duration_s;
    sa::tools::set_exit_code(sa::launcher::run_process(args->file, args->process,
                                                       sa::runtime::parse_overrides(args->set), d, args->security));
  });
}

}  // namespace

SA_COMMAND(launch, 10, setup);
