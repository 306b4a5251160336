#pragma once
// `sa launch`: starts a deployment's processes for this host as child processes
// (`sa run-process`), prefixes their logs, shows a live status table from sa/status,
// restarts per policy, and stops everything cleanly on Ctrl-C/SIGTERM.
// Lockstep deployments run in this process.
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sa/runtime/deployment.hpp"

namespace sa::launcher {

struct LaunchOptions {
  std::string file;
  std::map<std::string, std::string> vars;  // --set name=value
  std::optional<double> duration_s;          // stop after this long (deployment time)
  std::string host;                          // --host NAME (two-host files)
  double status_interval_s = 5.0;            // 0: no status table
  std::string log_dir;                       // also write each process's log to <dir>/<process>.log
  bool quiet_children = false;               // do not echo child logs to stderr
  std::string passthrough_marker;            // child lines containing this go to stdout anyway
  // Extra environment for the children ("NAME=value").
  std::vector<std::string> child_env;
  // Called on every status refresh with the current table (for `sa demo`'s live line).
  std::function<void(const std::string&)> on_status;
};

// Returns the process exit code: 0 after a clean stop, 1 if a process failed, 2 on
// a configuration error.
int launch(const LaunchOptions& options);

// `sa run-process FILE --process NAME`: the child side. Returns its exit code.
int run_process(const std::string& file, const std::string& process, const std::map<std::string, std::string>& vars,
                std::optional<double> duration_s);

}  // namespace sa::launcher
