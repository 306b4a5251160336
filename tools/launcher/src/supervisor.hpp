#pragma once
// Process supervision for `sa launch`: this host's processes as `sa run-process` children,
// started in depends_on order, their output forwarded line by line, restarted per policy,
// killed when their components stop publishing sa/status, stopped in reverse start order.
#include <sys/types.h>

#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "sa/launcher/launcher.hpp"
#include "sa/launcher/status_table.hpp"
#include "sa/runtime/deployment.hpp"
#include "sa/runtime/component.hpp"

namespace sa::launcher {

struct Child {
  const runtime::ProcessSpec* spec = nullptr;
  pid_t pid = -1;
  int fd = -1;          // read end of the child's stdout+stderr
  std::string partial;  // incomplete output line
  int restarts = 0;
  int last_status = 0;
  bool running = false;
  bool gave_up = false;
  int64_t restart_at_ns = 0;
  int64_t started_ns = 0;  // monotonic, last spawn
  std::string unhealthy;   // why the launcher killed it (heartbeat), for the exit message
  std::unique_ptr<std::ofstream> log;
};

class Supervisor {
 public:
  // `token`: this run's shutdown token, passed to every child (SA_RUN_TOKEN).
  Supervisor(const runtime::DeploymentSpec& spec, const LaunchOptions& o, runtime::StopToken& stop,
             const std::string& token)
      : spec_(spec), o_(o), stop_(stop), token_(token) {}

  // Takes the processes of `host` (opening their log files); throws ConfigError if it has none.
  void select_processes(const std::string& host);
  const std::vector<Child>& children() const { return children_; }

  // Spawns every process once its dependencies on this host report ACTIVE (or 10 s passed).
  void start(StatusCollector& status);
  // Forwards the children's output, waiting up to timeout_ms for some.
  void pump_output(int timeout_ms);
  // One supervision round: collects exited children, restarts those due, kills the silent.
  void supervise(StatusCollector& status);
  // No child runs and none waits for a restart.
  bool all_gave_up() const;
  // SIGTERM in reverse start order, SIGKILL after 1.5 s.
  void stop_children();
  // Some child gave up or did not exit with code 0.
  bool any_failed() const;

 private:
  Child* find_child(const std::string& name);
  void wait_active(Child& c, StatusCollector& status);
  std::vector<std::string> child_args(const Child& c) const;
  void spawn(Child& c);
  void emit_line(Child& c, const std::string& line);
  void read_output(Child& c);
  void reap(bool stopping);
  void on_exit(Child& c, int status);
  void restart_due();
  void supervise_heartbeats(StatusCollector& status);

  const runtime::DeploymentSpec& spec_;
  const LaunchOptions& o_;
  runtime::StopToken& stop_;
  const std::string& token_;
  std::string exe_;
  std::vector<Child> children_;
  std::vector<Child*> start_order_;
};

}  // namespace sa::launcher
