#pragma once
// Benchmarks behind `sa bench` (not tests: the machines are shared and noisy).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace sa::bench {

struct LatencySummary {
  double p50_us = 0, p99_us = 0, mean_us = 0, max_us = 0;
  uint64_t count = 0;
  uint64_t lost = 0;
};

struct RttOptions {
  uint32_t domain = 0;            // 0: pick a free-looking one
  double duration_s = 5.0;        // per side (project, then ddsperf)
  uint64_t warmup = 500;          // round trips discarded at the start
  std::string self_exe;           // the sa binary (spawns `sa bench rtt-pong`)
  std::string dds_xml;            // Cyclone configuration for both sides (default: loopback)
  // Wrap each side in `ip netns exec NS` (two-host measurement); empty: same host.
  std::string ping_netns, pong_netns;
  // DDS Security directory with identities rtt_ping and rtt_pong (rtt_security_spec); empty: plain.
  std::string security_dir;
  bool ddsperf = true;            // also measure the ddsperf anchor
};

struct RttResult {
  LatencySummary project;
  LatencySummary ddsperf;
  double project_all_p99_us = 0;  // p99 over every round trip (not per-second aggregated)
  uint32_t payload_bytes = 0;     // serialized sample size incl. the 4-byte CDR header
  std::string ddsperf_note;       // how the ddsperf figures were aggregated
};

// Ping side: leader joint state out, follower joint state back, through sa::dds.
RttResult run_rtt(const RttOptions& o);
// Pong side (`sa bench rtt-pong`): echoes until `duration_s` passes without a ping.
int run_rtt_pong(uint32_t domain, double idle_timeout_s, const std::string& security_dir = {});
// Makes credentials for the two sides in `dir` with the given protection ("sign" | "encrypt").
void make_rtt_security(const std::string& dir, const std::string& protection);

struct LoopOptions {
  double duration_s = 10.0;
  double rate_hz = 1000.0;
  // With the real-time set-up (runtime::RealtimeOptions): mlockall and prefault, SCHED_FIFO
  // at fifo_priority, pinned to cpu; without it: default scheduler, no locking, no pinning.
  bool setup = true;
  int fifo_priority = 80;
  int cpu = -1;                   // -1: the last CPU
  bool anchor = true;             // also run cyclictest for the same duration, the same way
};

struct LoopResult {
  double jitter_p50_us = 0, jitter_p99_us = 0, jitter_max_us = 0;
  uint64_t periods = 0, overruns = 0;
  bool fifo = false;
  bool memory_locked = false;
  int cpu = -1;                   // pinned CPU, -1: not pinned
  std::string setup;              // runtime::RealtimeSetup::summary() of the loop thread
  // cyclictest (rt-tests) wake-up latency in the same conditions, if available.
  std::optional<double> cyclictest_avg_us, cyclictest_max_us;
  std::string cyclictest_command;
  std::string anchor_note;
};

LoopResult run_loop(const LoopOptions& o);

}  // namespace sa::bench
