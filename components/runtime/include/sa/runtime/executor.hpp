#pragma once
// Executors: run components on wall-clock time at their rates, or in lockstep
// simulated time tick by tick, in a fixed order, as fast as the CPU allows.
#include <cstdint>
#include <limits>
#include <vector>

#include "sa/common/time.hpp"
#include "sa/runtime/runner.hpp"

namespace sa::runtime {

inline constexpr int64_t kStatusPeriodNs = kNsPerSec;  // status heartbeat, 1 Hz

struct RealtimeOptions {
  int fifo_priority = 0;   // > 0: request SCHED_FIFO at this priority (falls back if not permitted)
  std::vector<int> cpus;   // pin loop threads to these CPUs (round robin); empty: no pinning
};

// What the real-time executor could apply, for pre-flight reports and logs.
struct RealtimeCapabilities {
  bool fifo_permitted = false;
  int fifo_max_priority = 0;
  std::string cpu_governor;  // e.g. "performance", "" if unknown
};
RealtimeCapabilities probe_realtime_capabilities();

// Components with the same rate share one thread and run in the order added, so
// a simulator added before its controller steps first in every period. Each
// thread sleeps to absolute deadlines (clock_nanosleep TIMER_ABSTIME on
// CLOCK_MONOTONIC); a step that overruns its period skips the missed deadlines and
// counts an overrun. Steps are stamped with CLOCK_REALTIME.
class RealtimeExecutor {
 public:
  RealtimeExecutor(StopToken& stop, RealtimeOptions options = {});
  void add(ComponentRunner& runner);
  // Blocks until stop is requested; runners must be active.
  void run();

 private:
  struct Group {
    int64_t period_ns;
    std::vector<ComponentRunner*> runners;
  };
  void run_group(Group& g, int index) noexcept;

  StopToken& stop_;
  RealtimeOptions options_;
  std::vector<Group> groups_;
  WallClock clock_;
};

// One thread, simulated time: at tick k the clock reads k * tick_ns and every
// runner whose next due time has come steps, in the order added. With intra-process
// DDS delivery (synchronous in Cyclone), a sample written by an earlier runner is
// visible to a later one in the same tick, so runs are deterministic.
class LockstepExecutor {
 public:
  LockstepExecutor(SimClock& clock, StopToken& stop, int64_t tick_ns = kNsPerMs);
  void add(ComponentRunner& runner);
  // Runs until stop is requested or max_ticks ticks have run; returns ticks run.
  uint64_t run(uint64_t max_ticks = std::numeric_limits<uint64_t>::max());
  int64_t now_ns() const { return clock_.now_ns(); }
  int64_t tick_ns() const { return tick_ns_; }

 private:
  struct Slot {
    ComponentRunner* runner;
    int64_t next_due_ns;
  };
  SimClock& clock_;
  StopToken& stop_;
  int64_t tick_ns_;
  uint64_t tick_ = 0;
  int64_t next_status_ns_ = 0;
  std::vector<Slot> slots_;
};

}  // namespace sa::runtime
