#include "sa/launcher/status_table.hpp"

#include <cstdio>

#include "sa/common/time.hpp"
#include "sa/dds/topic_registry.hpp"

namespace sa::launcher {

std::string to_string(sa_msg_LifecycleState s) {
  switch (s) {
    case sa_msg_STATE_UNCONFIGURED: return "UNCONFIGURED";
    case sa_msg_STATE_INACTIVE: return "INACTIVE";
    case sa_msg_STATE_ACTIVE: return "ACTIVE";
    case sa_msg_STATE_FINALIZED: return "FINALIZED";
    case sa_msg_STATE_ERROR: return "ERROR";
  }
  return "?";
}

ComponentHealth to_health(const sa_msg_ComponentStatus& s) {
  ComponentHealth h;
  h.component = s.component;
  h.type = s.type;
  h.process = s.process;
  h.host = s.host;
  h.pid = s.pid;
  h.state = to_string(s.state);
  h.detail = s.detail;
  h.rate_configured_hz = s.rate_configured_hz;
  h.rate_measured_hz = s.rate_measured_hz;
  h.jitter_p50_us = s.jitter_p50_us;
  h.jitter_p99_us = s.jitter_p99_us;
  h.step_p99_us = s.step_time_p99_us;
  h.ticks = s.ticks;
  h.overruns = s.overruns;
  h.deadline_misses = s.deadline_misses;
  for (uint32_t i = 0; i < s.counters._length; ++i) h.counters.emplace_back(s.counters._buffer[i].name, s.counters._buffer[i].value);
  for (uint32_t i = 0; i < s.writes._length; ++i) h.writes.emplace_back(s.writes._buffer[i]);
  for (uint32_t i = 0; i < s.reads._length; ++i) h.reads.emplace_back(s.reads._buffer[i]);
  h.received_mono_ns = monotonic_now_ns();
  return h;
}

StatusCollector::StatusCollector(dds::Participant& p) : reader_(p, dds::topics::status()) {}

int StatusCollector::poll() {
  std::lock_guard lock(mutex_);
  return reader_.take_each([this](const sa_msg_ComponentStatus& s, const dds_sample_info_t&) {
    latest_[s.component] = to_health(s);
  });
}

std::map<std::string, ComponentHealth> StatusCollector::snapshot() const {
  std::lock_guard lock(mutex_);
  return latest_;
}

std::string format_status_table(const std::map<std::string, ComponentHealth>& health, double stale_s,
                                const std::map<std::string, int>& restarts) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof(line), "%-20s %-12s %-10s %-9s %9s %9s %8s %6s %6s%s\n", "COMPONENT", "PROCESS", "HOST",
                "STATE", "RATE Hz", "JIT p99us", "STEP p99", "OVR", "DLMISS", restarts.empty() ? "" : " RESTARTS");
  out += line;
  const int64_t now = monotonic_now_ns();
  for (const auto& [name, h] : health) {
    const bool stale = ns_to_s(now - h.received_mono_ns) > stale_s;
    std::string restart_col;
    if (!restarts.empty()) {
      auto it = restarts.find(h.process);
      restart_col = " " + std::to_string(it == restarts.end() ? 0 : it->second);
    }
    std::snprintf(line, sizeof(line), "%-20.20s %-12.12s %-10.10s %-9.9s %9.1f %9.1f %8.1f %6llu %6llu%s\n",
                  name.c_str(), h.process.c_str(), h.host.c_str(), stale ? "STALE" : h.state.c_str(),
                  h.rate_measured_hz, h.jitter_p99_us, h.step_p99_us, static_cast<unsigned long long>(h.overruns),
                  static_cast<unsigned long long>(h.deadline_misses), restart_col.c_str());
    out += line;
  }
  return out;
}

}  // namespace sa::launcher
