#pragma once
// Runs the components of one deployment process (or, for lockstep deployments, of
// all processes in file order) on the deployment's executor.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sa/runtime/deployment.hpp"
#include "sa/runtime/executor.hpp"
#include "sa/runtime/runner.hpp"

namespace sa::runtime {

struct HostOptions {
  std::optional<double> duration_s;  // stop after this much deployment time
  bool install_signal_handlers = true;
  // DDS domain configuration; default: isolated for lockstep, loopback for real time.
  std::optional<dds::DomainConfig> domain;
};

class ProcessHost {
 public:
  // `process` empty: every process (lockstep deployments, or "one process" mode).
  ProcessHost(DeploymentSpec spec, std::string process, HostOptions options = {});
  ~ProcessHost();

  // Creates and configures every component; throws ConfigError naming file:line.
  void configure();
  // Activates, runs until stop (signal, duration, a component's request), deactivates.
  // Returns the stop reason.
  std::string run();

  StopToken& stop_token() { return stop_; }
  dds::Participant& participant() { return *participant_; }
  const Clock& clock() const;
  std::vector<std::unique_ptr<ComponentRunner>>& runners() { return runners_; }
  ComponentRunner* find(std::string_view name);
  const DeploymentSpec& spec() const { return spec_; }
  // What the real-time executor's set-up got (one per loop thread; empty before run()).
  const std::vector<RealtimeSetup>& realtime_setups() const { return setups_; }
  // Lockstep only: runs n more ticks (for tests and trial runners driving the loop).
  uint64_t run_ticks(uint64_t n);
  void activate_all();
  void deactivate_all() noexcept;

 private:
  const ProcessSpec& process_spec() const;

  DeploymentSpec spec_;
  std::string process_;
  HostOptions options_;
  StopToken stop_;
  WallClock wall_;
  SimClock sim_;
  std::unique_ptr<dds::Participant> participant_;
  std::vector<std::unique_ptr<ComponentRunner>> runners_;
  std::unique_ptr<LockstepExecutor> lockstep_;
  std::vector<RealtimeSetup> setups_;
  bool active_ = false;
};

// The real-time set-up a process of the deployment asks for (its realtime: false and
// cpus: over the deployment's realtime: section).
RealtimeOptions realtime_options(const DeploymentSpec& d, const ProcessSpec& p);

// The layout `sa launch` prints: per process, real time or not (with the set-up it asks
// for) and its loop threads, each with its components in tick order, e.g.
//   follower  real time (SCHED_FIFO 80, CPUs 1, memory locked)  1000 Hz: follower_sim -> ... -> follower_control
// Lockstep deployments: one line with the tick order of every component. Component types
// come from the registry (ConfigError for an unknown one).
std::string layout_text(const DeploymentSpec& d, const std::vector<const ProcessSpec*>& processes);

// Installs SIGINT/SIGTERM handlers that request `stop` (once per process).
void install_stop_signals(StopToken& stop);

}  // namespace sa::runtime
