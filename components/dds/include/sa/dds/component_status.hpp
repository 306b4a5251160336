#pragma once
// A component's status sample (topic sa/status) as plain C++ values, for the tools that
// show it: the launcher's status table and the inspector's graph.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "sa/idl/msgs.hpp"

namespace sa::dds {

struct ComponentStatusView {
  std::string component, type, process, host, state, detail;
  int pid = 0;
  double rate_configured_hz = 0, rate_measured_hz = 0, jitter_p50_us = 0, jitter_p99_us = 0, step_p99_us = 0;
  uint64_t ticks = 0, overruns = 0, deadline_misses = 0;
  std::vector<std::pair<std::string, int64_t>> counters;
  std::vector<std::string> writes, reads;
};

// "UNCONFIGURED", "INACTIVE", "ACTIVE", "FINALIZED", "ERROR" ("?" for an unknown value).
const char* lifecycle_state_name(sa_msg_LifecycleState s) noexcept;
ComponentStatusView to_view(const sa_msg_ComponentStatus& s);

}  // namespace sa::dds
