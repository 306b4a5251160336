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
  // Lockstep only: runs n more ticks (for tests and trial runners driving the loop).
  uint64_t run_ticks(uint64_t n);
  void activate_all();
  void deactivate_all() noexcept;

 private:
  DeploymentSpec spec_;
  std::string process_;
  HostOptions options_;
  StopToken stop_;
  WallClock wall_;
  SimClock sim_;
  std::unique_ptr<dds::Participant> participant_;
  std::vector<std::unique_ptr<ComponentRunner>> runners_;
  std::unique_ptr<LockstepExecutor> lockstep_;
  bool active_ = false;
};

// Installs SIGINT/SIGTERM handlers that request `stop` (once per process).
void install_stop_signals(StopToken& stop);

}  // namespace sa::runtime
