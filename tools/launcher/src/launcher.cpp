#include "sa/launcher/launcher.hpp"

#include <cmath>
#include <cstdio>
#include <memory>
#include <random>

#include <spdlog/spdlog.h>

#include "launch_preflight.hpp"
#include "sa/catalog/catalog.hpp"
#include "sa/common/key_values.hpp"
#include "sa/common/logging.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/launcher/status_table.hpp"
#include "sa/preflight/peer_link.hpp"
#include "sa/preflight/preflight.hpp"
#include "sa/runtime/process_host.hpp"
#include "status_board.hpp"
#include "supervisor.hpp"

namespace sa::launcher {
namespace {

// Events worth telling the operator about as they happen (SPEC §8 cross-host safety).
bool is_safety_event(std::string_view kind) {
  return kind == "feedback_lost" || kind == "feedback_resumed" || kind == "stale_input" ||
         kind == "input_resumed" || kind == "safety_stop" || kind == "input_rejected" || kind == "arm_braked" ||
         kind == "input_bounded" || kind == "reflex_stop" || kind == "arm_reflex";
}

// 64 random bits as hex: this run's token for shutdown commands.
std::string make_token() {
  std::random_device rd;
  char b[17];
  std::snprintf(b, sizeof(b), "%08x%08x", rd(), rd());
  return b;
}

// Composes the launcher's parts: pre-flight (LaunchPreflight), process supervision
// (Supervisor) and what the operator sees (StatusBoard), around one DDS participant.
class Launcher {
 public:
  explicit Launcher(const LaunchOptions& o) : o_(o) {}

  int run() {
    spec_ = runtime::load_deployment(o_.file, o_.vars);
    if (!o_.security.empty()) spec_.security = o_.security;
    if (o_.print_dds_config) return print_dds_config();
    if (spec_.executor == runtime::ExecutorKind::lockstep && !o_.check_only) return run_lockstep();
    resolve_host();
    if (!o_.check_only) supervisor_.select_processes(host_);
    catalog::register_all_components();
    runtime::install_stop_signals(stop_);

    preflight::Report report;
    if (o_.preflight || o_.check_only) preflight_.local_checks(report);
    std::unique_ptr<dds::Participant> participant = join_dds(report);
    if (!participant) {
      if (o_.check_only) return preflight_.finish_check(report, link_.get());
      preflight_.report_before_start(report);
      return preflight_.refuse(link_.get());
    }
    StatusCollector status(*participant);
    // A component may end the deployment (e.g. the trial monitor when the trial is over).
    dds::Reader<sa_msg_Command> commands(*participant, dds::topics::command());
    dds::Reader<sa_msg_Event> events(*participant, dds::topics::event());
    if (!spec_.hosts.empty() && !host_.empty()) {
      link_ = std::make_unique<preflight::PeerLink>(*participant, spec_, host_, token_, ca_fingerprint(spec_));
    }
    if (o_.preflight || o_.check_only) preflight_.peer_checks(report, link_.get());
    if (o_.check_only) return preflight_.finish_check(report, link_.get());
    if (o_.preflight && !preflight_.report_before_start(report)) return preflight_.refuse(link_.get());
    if (stop_.requested()) return 0;
    return supervise(status, commands, events);
  }

 private:
  // The launcher joins DDS like its processes do: this host's generated configuration.
  // Null (with a FAIL in `report`) when it cannot.
  std::unique_ptr<dds::Participant> join_dds(preflight::Report& report) {
    try {
      dds::DomainConfig dc = host_.empty() ? dds::default_domain_config(spec_.domain)
                                           : runtime::host_domain_config(spec_, host_);
      if (!spec_.security.empty()) dc.security = dds::load_identity(spec_.security, "launcher");
      return std::make_unique<dds::Participant>(dc);
    } catch (const std::exception& e) {
      // E.g. the configured interface or address does not exist here (see the network item).
      report.add({"dds join", preflight::Verdict::fail, std::string("cannot join DDS domain with the generated "
                                                                    "configuration: ") + e.what()});
      return nullptr;
    }
  }

  // Starts the processes and supervises them until a stop; returns the exit code.
  int supervise(StatusCollector& status, dds::Reader<sa_msg_Command>& commands, dds::Reader<sa_msg_Event>& events) {
    print_layout();
    supervisor_.start(status);

    const int64_t t0 = monotonic_now_ns();
    int64_t next_table = t0 + s_to_ns(std::max(o_.status_interval_s, 0.5));
    while (!stop_.requested()) {
      supervisor_.pump_output(50);
      status.poll();
      supervisor_.supervise(status);
      board_.watch_peers(status, link_.get());
      const int64_t now = monotonic_now_ns();
      if (o_.duration_s && ns_to_s(now - t0) >= *o_.duration_s) stop_.request("duration reached");
      if (supervisor_.all_gave_up()) stop_.request("every process has exited");
      commands.take_each([this](const sa_msg_Command& c, const dds_sample_info_t&) { on_command(c); });
      events.take_each([](const sa_msg_Event& e, const dds_sample_info_t&) {
        if (is_safety_event(e.kind)) spdlog::warn("event {} from {}: {}", e.kind, e.header.source, e.detail);
      });
      if (now >= next_table) {
        board_.print(status, supervisor_.children());
        next_table = now + s_to_ns(std::max(o_.status_interval_s, 0.5));
      }
    }
    spdlog::info("stopping ({})", stop_.reason());
    if (link_) link_->say_bye(stop_.reason());
    supervisor_.stop_children();
    status.poll();
    board_.print(status, supervisor_.children());
    return supervisor_.any_failed() ? 1 : 0;
  }

  void print_layout() const {
    const auto& children = supervisor_.children();
    spdlog::info("launching '{}'{} ({} process{}, domain {}); Ctrl-C stops", spec_.name,
                 host_.empty() ? "" : " on host '" + host_ + "'", children.size(), children.size() == 1 ? "" : "es",
                 spec_.domain);
    std::vector<const runtime::ProcessSpec*> procs;
    for (const auto& c : children) procs.push_back(c.spec);
    std::printf("layout (process, scheduling, loop threads with their components in tick order):\n%s",
                runtime::layout_text(spec_, procs).c_str());
    std::fflush(stdout);
  }

  // A shutdown ends the run only with this run's token (or a peer launcher's, learned from its
  // hello): any other process on the domain could send one.
  void on_command(const sa_msg_Command& c) {
    if (std::string_view(c.target) != "launcher" || std::string_view(c.verb) != "shutdown") return;
    KeyValues kv = parse_key_values(c.args);
    auto tok = kv.find("token");
    const std::string token = tok == kv.end() ? "" : tok->second;
    const bool ok = !token.empty() && (token == token_ || (link_ && link_->knows_token(token)));
    if (tok != kv.end()) kv.erase(tok);
    const std::string what = format_key_values(kv);
    if (!ok) {
      ++ignored_shutdowns_;
      if (ignored_shutdowns_ == 1 || ignored_shutdowns_ % 100 == 0) {
        spdlog::warn("ignored a shutdown command from '{}' ({}) without this run's token ({} so far)", c.header.source,
                     what, ignored_shutdowns_);
      }
      return;
    }
    stop_.request("shutdown requested (" + what + ")");
  }

  int run_lockstep() {
    catalog::register_all_components();
    runtime::HostOptions ho;
    ho.duration_s = o_.duration_s;
    runtime::ProcessHost host(spec_, "", ho);
    host.configure();
    std::vector<const runtime::ProcessSpec*> procs;
    for (const auto& p : spec_.processes) procs.push_back(&p);
    std::printf("layout: %s", runtime::layout_text(spec_, procs).c_str());
    spdlog::info("running '{}' in lockstep ({} components, simulated time); Ctrl-C stops", spec_.name,
                 host.runners().size());
    const int64_t wall0 = monotonic_now_ns();
    const std::string reason = host.run();
    const double wall = ns_to_s(monotonic_now_ns() - wall0);
    const double sim = ns_to_s(host.clock().now_ns());
    spdlog::info("stopped ({}): {:.3f} s simulated in {:.3f} s wall ({:.1f}x real time)", reason, sim, wall,
                 wall > 0 ? sim / wall : 0.0);
    return 0;
  }

  // Which host of the file this launcher is: --host, else the one whose address is
  // configured here, else the only one.
  void resolve_host() {
    if (spec_.hosts.empty()) {
      host_.clear();
      return;
    }
    std::string names;
    for (const auto& h : spec_.hosts) names += (names.empty() ? "" : ", ") + h.name;
    if (!o_.host.empty()) {
      if (!spec_.find_host(o_.host)) throw ConfigError(spec_.file + ": no host named '" + o_.host + "' (hosts: " + names + ")");
      host_ = o_.host;
      return;
    }
    host_ = preflight::detect_host(spec_, preflight::local_interfaces());
    if (host_.empty() && spec_.hosts.size() == 1) host_ = spec_.hosts.front().name;
    if (!host_.empty()) {
      spdlog::info("this machine is host '{}' (its address is configured here); --host NAME overrides", host_);
      return;
    }
    if (o_.check_only) return;  // host-independent checks only
    throw ConfigError(spec_.file + ": this deployment has hosts (" + names +
                      ") and this machine has none of their addresses; choose one with --host NAME");
  }

  int print_dds_config() {
    if (spec_.hosts.empty()) {
      std::printf("<!-- %s has no hosts: section: single host, every process uses this (CYCLONEDDS_URI overrides) "
                  "-->\n%s\n",
                  spec_.file.c_str(), dds::loopback_domain_xml().c_str());
      return 0;
    }
    std::string host = o_.host;
    if (host.empty()) host = preflight::detect_host(spec_, preflight::local_interfaces());
    if (!host.empty()) {
      std::printf("%s", runtime::host_dds_xml(spec_, host).c_str());
      return 0;
    }
    for (const auto& h : spec_.hosts) std::printf("%s\n", runtime::host_dds_xml(spec_, h.name).c_str());
    return 0;
  }

  const LaunchOptions& o_;
  runtime::DeploymentSpec spec_;
  std::string host_;  // this launcher's host ("" for single-host files)
  runtime::StopToken stop_;
  std::string token_ = make_token();
  std::unique_ptr<preflight::PeerLink> link_;
  LaunchPreflight preflight_{spec_, host_, o_, stop_};
  Supervisor supervisor_{spec_, o_, stop_, token_};
  StatusBoard board_{spec_, host_, o_};
  uint64_t ignored_shutdowns_ = 0;
};

}  // namespace

int launch(const LaunchOptions& options) {
  try {
    // NaN or a negative limit would never be reached: the deployment would run unbounded.
    if (options.duration_s && !(std::isfinite(*options.duration_s) && *options.duration_s > 0)) {
      throw ConfigError("--duration must be a finite number of seconds > 0");
    }
    Launcher l(options);
    return l.run();
  } catch (const ConfigError& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    return 1;
  }
}

int run_process(const std::string& file, const std::string& process, const std::map<std::string, std::string>& vars,
                std::optional<double> duration_s, const std::string& security) {
  init_logging(process);
  catalog::register_all_components();
  try {
    runtime::DeploymentSpec spec = runtime::load_deployment(file, vars);
    runtime::HostOptions ho;
    ho.duration_s = duration_s;
    if (!security.empty()) spec.security = security;
    if (!spec.hosts.empty() && spec.executor == runtime::ExecutorKind::realtime) {
      // The same generated configuration as the launcher and every process of this host.
      const runtime::ProcessSpec* p = spec.find_process(process);
      if (!p) throw ConfigError(file + ": no process named '" + process + "'");
      ho.domain = runtime::host_domain_config(spec, p->host);
    }
    if (!spec.security.empty() && spec.executor == runtime::ExecutorKind::realtime) {
      if (!ho.domain) ho.domain = dds::default_domain_config(spec.domain);
      ho.domain->security = dds::load_identity(spec.security, process);
      spdlog::info("DDS Security: identity '{}' of {}", process, spec.security);
    }
    runtime::ProcessHost host(std::move(spec), process, ho);
    host.configure();
    spdlog::info("{} component(s) configured; running", host.runners().size());
    const std::string reason = host.run();
    spdlog::info("stopped ({})", reason);
    return 0;
  } catch (const ConfigError& e) {
    spdlog::critical("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    return 1;
  }
}

}  // namespace sa::launcher
