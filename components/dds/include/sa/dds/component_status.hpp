#pragma once
// A component's status sample (topic sa/status) as plain C++ values, and the latest one of
// every component, for the tools that show them: the launcher's status table and the
// inspector's graph.
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "sa/dds/endpoint.hpp"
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

struct ComponentHealth : ComponentStatusView {
  int64_t received_mono_ns = 0;  // local receive time (monotonic)
  // False once DDS reports the component's status writer gone (its process exited,
  // or its lease expired: liveliness lost), until a new sample arrives.
  bool alive = true;
};

// Collects the latest status per component from a reader on sa/status (reliable,
// transient local: a new collector gets the last status of every live component at once).
// Thread-safe.
class StatusCollector {
 public:
  explicit StatusCollector(Participant& p);
  // Takes new samples; returns how many arrived.
  int poll();
  std::map<std::string, ComponentHealth> snapshot() const;
  dds_entity_t reader_handle() const { return reader_.handle(); }

 private:
  Reader<sa_msg_ComponentStatus> reader_;
  mutable std::mutex mutex_;
  std::map<std::string, ComponentHealth> latest_;
};

}  // namespace sa::dds
