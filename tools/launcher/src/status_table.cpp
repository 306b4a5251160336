#include "sa/launcher/status_table.hpp"

#include <cstdio>

#include "sa/common/time.hpp"

namespace sa::launcher {

std::string format_status_table(const std::map<std::string, ComponentHealth>& health, double stale_s,
                                const std::map<std::string, int>& restarts) {
  std::string out;
  char line[320];
  std::snprintf(line, sizeof(line), "%-20s %-16s %-10s %-9s %9s %9s %8s %6s %6s%s  %s\n", "COMPONENT", "PROCESS", "HOST",
                "STATE", "RATE Hz", "JIT p99us", "STEP p99", "OVR", "DLMISS", restarts.empty() ? "" : " RESTARTS",
                "DETAIL");
  out += line;
  const int64_t now = monotonic_now_ns();
  for (const auto& [name, h] : health) {
    const bool stale = ns_to_s(now - h.received_mono_ns) > stale_s;
    std::string restart_col;
    if (!restarts.empty()) {
      auto it = restarts.find(h.process);
      char b[16];
      std::snprintf(b, sizeof(b), " %8s", it == restarts.end() ? "-" : std::to_string(it->second).c_str());
      restart_col = b;
    }
    const char* state = !h.alive ? "GONE" : stale ? "STALE" : h.state.c_str();
    std::snprintf(line, sizeof(line), "%-20.20s %-16.16s %-10.10s %-9.9s %9.1f %9.1f %8.1f %6llu %6llu%s  %.40s\n",
                  name.c_str(), h.process.c_str(), h.host.c_str(), state, h.rate_measured_hz, h.jitter_p99_us,
                  h.step_p99_us, static_cast<unsigned long long>(h.overruns),
                  static_cast<unsigned long long>(h.deadline_misses), restart_col.c_str(), h.detail.c_str());
    out += line;
  }
  return out;
}

}  // namespace sa::launcher
