#pragma once
// Executors: run components on wall-clock time at their rates, or in lockstep
// simulated time tick by tick, in a fixed order, as fast as the CPU allows.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "sa/common/time.hpp"
#include "sa/runtime/runner.hpp"

namespace sa::runtime {

inline constexpr int64_t kStatusPeriodNs = kNsPerSec;  // status heartbeat, 1 Hz

struct RealtimeOptions {
  int fifo_priority = 0;   // > 0: request SCHED_FIFO at this priority (falls back if not permitted)
  std::vector<int> cpus;   // pin loop threads to these CPUs (round robin); empty: no pinning
  // mlockall(MCL_CURRENT | MCL_FUTURE) and prefault the heap (kPrefaultHeapBytes, kept by
  // malloc: no trimming, no mmap) and every loop thread's stack (kPrefaultStackBytes), so
  // that no page fault lands in a 1 kHz step.
  bool lock_memory = false;
  // Refuse to run (RealtimeExecutor::run throws) when something asked for above is not
  // granted; otherwise the process runs without it and says so in one line.
  bool required = false;
  // Allowed overruns + input deadline misses per tick, reported in the status (0.001 = 0.1 %).
  double deadline_miss_budget = 0.001;
};

inline constexpr size_t kPrefaultHeapBytes = size_t{32} << 20;
inline constexpr size_t kPrefaultStackBytes = size_t{512} << 10;

// What a real-time process and one of its loop threads got.
struct RealtimeSetup {
  bool memory_locked = false;
  int64_t locked_kib = 0;            // VmLck of the process after locking and prefaulting
  bool fifo = false;
  int priority = 0;                  // SCHED_FIFO priority; 0 under the default scheduler
  uint64_t cpu_mask = 0;             // CPUs the loop thread may run on (bit i: CPU i; first 64)
  std::vector<std::string> refused;  // what was asked for and not granted, with the reason
  // One line: "memory locked (123456 kB), SCHED_FIFO 80, CPUs 1" plus what was refused.
  std::string summary() const;
};

// What the real-time executor could apply, for pre-flight reports and logs.
struct RealtimeCapabilities {
  bool fifo_permitted = false;
  int fifo_max_priority = 0;
  std::string cpu_governor;  // e.g. "performance", "" if unknown
};
RealtimeCapabilities probe_realtime_capabilities();

// The process part (mlockall, heap prefault): once per process, before loop threads start.
RealtimeSetup prepare_realtime_process(const RealtimeOptions& o);
// The calling thread's part (SCHED_FIFO, affinity to cpus[index % size], stack prefault);
// fills in what the thread got.
void prepare_realtime_thread(const RealtimeOptions& o, int index, RealtimeSetup& s) noexcept;
// With o.required, throws RuntimeError naming everything refused (one line); else no-op.
void enforce_realtime(const RealtimeOptions& o, const RealtimeSetup& s);

// Components with the same rate share one thread and step in tick-stage order
// (TickStage; equal stages in the order added), so in a composed process sensing,
// state understanding, allocator, skill and control run in that order every period. Each
// thread sleeps to absolute deadlines (clock_nanosleep TIMER_ABSTIME on
// CLOCK_MONOTONIC); a step that overruns its period skips the missed deadlines and
// counts an overrun. Steps are stamped with CLOCK_REALTIME. run() first applies the
// real-time set-up (process, then each loop thread), logs what it got in one line, and
// throws RuntimeError if options.required and something was refused.
class RealtimeExecutor {
 public:
  RealtimeExecutor(StopToken& stop, RealtimeOptions options = {});
  void add(ComponentRunner& runner);
  // Blocks until stop is requested; runners must be active.
  void run();
  // What the set-up got, per thread (one per rate), after run() has started them.
  const std::vector<RealtimeSetup>& setups() const { return setups_; }

 private:
  struct Group {
    int64_t period_ns;
    std::vector<ComponentRunner*> runners;
  };
  void run_group(Group& g) noexcept;

  StopToken& stop_;
  RealtimeOptions options_;
  std::vector<Group> groups_;
  std::vector<RealtimeSetup> setups_;
  WallClock clock_;
};

// One thread, simulated time: at tick k the clock reads k * tick_ns and every
// runner whose next due time has come steps, in tick-stage order (equal stages in the
// order added), whichever deployment process it belongs to. With intra-process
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
