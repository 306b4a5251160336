// sa: the SharedAssembly command-line tool (git-style subcommands).
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "sa/common/error.hpp"
#include "sa/common/logging.hpp"
#include "sa/tools/checks.hpp"
#include "sa/tools/command.hpp"

int main(int argc, char** argv) {
  sa::init_logging("sa");
  CLI::App app{"SharedAssembly: shared-autonomy bilateral teleoperation for tight-clearance assembly", "sa"};
  app.require_subcommand(1);
  app.fallthrough(false);
  sa::tools::setup_commands(app);
  sa::tools::add_default_checks(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every usage error (unknown option, failed check,
    // missing argument) exits 2, like ConfigError from a command.
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  } catch (const sa::ConfigError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return sa::tools::exit_code();
}
