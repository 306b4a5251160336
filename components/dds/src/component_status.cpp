#include "sa/dds/component_status.hpp"

#include "sa/common/time.hpp"
#include "sa/dds/topic_registry.hpp"

namespace sa::dds {

const char* lifecycle_state_name(sa_msg_LifecycleState s) noexcept {
  switch (s) {
    case sa_msg_STATE_UNCONFIGURED: return "UNCONFIGURED";
    case sa_msg_STATE_INACTIVE: return "INACTIVE";
    case sa_msg_STATE_ACTIVE: return "ACTIVE";
    case sa_msg_STATE_FINALIZED: return "FINALIZED";
    case sa_msg_STATE_ERROR: return "ERROR";
  }
  return "?";
}

ComponentStatusView to_view(const sa_msg_ComponentStatus& s) {
  ComponentStatusView v;
  v.component = s.component;
  v.type = s.type;
  v.process = s.process;
  v.host = s.host;
  v.pid = s.pid;
  v.state = lifecycle_state_name(s.state);
  v.detail = s.detail;
  v.rate_configured_hz = s.rate_configured_hz;
  v.rate_measured_hz = s.rate_measured_hz;
  v.jitter_p50_us = s.jitter_p50_us;
  v.jitter_p99_us = s.jitter_p99_us;
  v.step_p99_us = s.step_time_p99_us;
  v.ticks = s.ticks;
  v.overruns = s.overruns;
  v.deadline_misses = s.deadline_misses;
  for (uint32_t i = 0; i < s.counters._length; ++i) {
    v.counters.emplace_back(s.counters._buffer[i].name, s.counters._buffer[i].value);
  }
  for (uint32_t i = 0; i < s.writes._length; ++i) v.writes.emplace_back(s.writes._buffer[i]);
  for (uint32_t i = 0; i < s.reads._length; ++i) v.reads.emplace_back(s.reads._buffer[i]);
  return v;
}

StatusCollector::StatusCollector(Participant& p) : reader_(p, topics::status()) {}

int StatusCollector::poll() {
  std::lock_guard lock(mutex_);
  int valid = 0;
  // Raw take: the invalid samples (instance no longer alive) matter here too.
  for (;;) {
    constexpr int kBatch = 64;
    void* ptrs[kBatch] = {};
    dds_sample_info_t infos[kBatch];
    const dds_return_t n = dds_take(reader_.handle(), ptrs, infos, kBatch, kBatch);
    if (n <= 0) break;
    for (int i = 0; i < n; ++i) {
      const auto& s = *static_cast<const sa_msg_ComponentStatus*>(ptrs[i]);
      if (infos[i].valid_data) {
        ComponentHealth& h = latest_[s.component];
        h = ComponentHealth{};
        static_cast<ComponentStatusView&>(h) = to_view(s);
        h.received_mono_ns = monotonic_now_ns();
        ++valid;
      } else if (infos[i].instance_state != DDS_IST_ALIVE) {
        // Key fields are set in invalid samples.
        auto it = latest_.find(s.component);
        if (it != latest_.end()) it->second.alive = false;
      }
    }
    dds_return_loan(reader_.handle(), ptrs, n);
    if (n < kBatch) break;
  }
  return valid;
}

std::map<std::string, ComponentHealth> StatusCollector::snapshot() const {
  std::lock_guard lock(mutex_);
  return latest_;
}

}  // namespace sa::dds
