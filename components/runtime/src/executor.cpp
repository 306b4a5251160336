#include "sa/runtime/executor.hpp"

#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <latch>
#include <thread>

#include <spdlog/spdlog.h>

#include "sa/common/error.hpp"

namespace sa::runtime {
namespace {

timespec to_timespec(int64_t ns) {
  timespec ts{};
  ts.tv_sec = ns / kNsPerSec;
  ts.tv_nsec = ns % kNsPerSec;
  return ts;
}

void sleep_until_monotonic(int64_t t_ns) noexcept {
  const timespec ts = to_timespec(t_ns);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

int64_t locked_kib() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmLck:", 0) == 0) return std::strtoll(line.c_str() + 6, nullptr, 10);
  }
  return 0;
}

// Touches every page of a stack frame this size, so the loop's own stack never faults.
[[gnu::noinline]] void prefault_stack() noexcept {
  volatile unsigned char frame[kPrefaultStackBytes];
  for (size_t i = 0; i < sizeof(frame); i += 4096) frame[i] = 0;
}

std::string cpu_list(uint64_t mask) {
  std::string out;
  for (int c = 0; c < 64; ++c) {
    if (mask & (uint64_t{1} << c)) out += (out.empty() ? "" : ",") + std::to_string(c);
  }
  return out;
}

}  // namespace

std::string RealtimeSetup::summary() const {
  std::string s = memory_locked ? "memory locked (" + std::to_string(locked_kib) + " kB)" : "memory not locked";
  s += fifo ? ", SCHED_FIFO " + std::to_string(priority) : ", default scheduler";
  s += cpu_mask ? ", CPUs " + cpu_list(cpu_mask) : "";
  for (const auto& r : refused) s += "; " + r;
  return s;
}

RealtimeSetup prepare_realtime_process(const RealtimeOptions& o) {
  RealtimeSetup s;
  if (!o.lock_memory) return s;
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    s.refused.push_back(std::string("mlockall not permitted (") + std::strerror(errno) + ")");
    return s;
  }
  // Freed memory stays in the (locked) heap instead of going back to the kernel, and large
  // blocks come from it instead of fresh mmaps that would fault on first touch.
  mallopt(M_TRIM_THRESHOLD, -1);
  mallopt(M_MMAP_MAX, 0);
  if (void* heap = std::malloc(kPrefaultHeapBytes)) {
    std::memset(heap, 0, kPrefaultHeapBytes);
    std::free(heap);
  }
  s.memory_locked = true;
  s.locked_kib = locked_kib();
  return s;
}

void prepare_realtime_thread(const RealtimeOptions& o, int index, RealtimeSetup& s) noexcept {
  if (o.fifo_priority > 0) {
    sched_param sp{};
    sp.sched_priority = o.fifo_priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (rc == 0) {
      s.fifo = true;
      s.priority = o.fifo_priority;
    } else {
      s.refused.push_back("SCHED_FIFO priority " + std::to_string(o.fifo_priority) + " not permitted (" +
                          std::strerror(rc) + ")");
    }
  }
  if (!o.cpus.empty()) {
    const int cpu = o.cpus[static_cast<size_t>(index) % o.cpus.size()];
    cpu_set_t set;
    CPU_ZERO(&set);
    if (cpu >= 0 && cpu < CPU_SETSIZE) CPU_SET(cpu, &set);
    const int rc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
    if (rc != 0) s.refused.push_back("CPU " + std::to_string(cpu) + " not available (" + std::strerror(rc) + ")");
  }
  cpu_set_t got;
  CPU_ZERO(&got);
  if (pthread_getaffinity_np(pthread_self(), sizeof(got), &got) == 0) {
    s.cpu_mask = 0;
    for (int c = 0; c < 64; ++c) {
      if (CPU_ISSET(c, &got)) s.cpu_mask |= uint64_t{1} << c;
    }
  }
  if (o.lock_memory && s.memory_locked) prefault_stack();
}

void enforce_realtime(const RealtimeOptions& o, const RealtimeSetup& s) {
  if (!o.required || s.refused.empty()) return;
  std::string why;
  for (const auto& r : s.refused) why += (why.empty() ? "" : "; ") + r;
  throw RuntimeError("real-time set-up required (realtime: required: true) but " + why +
                     ": run as root, or grant CAP_SYS_NICE and CAP_IPC_LOCK (or rtprio/memlock limits)");
}

RealtimeCapabilities probe_realtime_capabilities() {
  RealtimeCapabilities c;
  c.fifo_max_priority = sched_get_priority_max(SCHED_FIFO);
  // Ask on a short-lived thread so the caller's own policy stays untouched.
  std::thread t([&c] {
    sched_param sp{};
    sp.sched_priority = 1;
    c.fifo_permitted = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
  });
  t.join();
  std::ifstream gov("/sys/devices/system/cpu/cpu0/cpufreq/scaling_governor");
  if (gov) std::getline(gov, c.cpu_governor);
  return c;
}

RealtimeExecutor::RealtimeExecutor(StopToken& stop, RealtimeOptions options) : stop_(stop), options_(std::move(options)) {}

namespace {

// Inserts after every runner of the same or an earlier stage: stage order, then order added.
void insert_in_stage_order(std::vector<ComponentRunner*>& v, ComponentRunner* r) {
  const auto at = std::upper_bound(v.begin(), v.end(), r, [](const ComponentRunner* a, const ComponentRunner* b) {
    return a->tick_stage() < b->tick_stage();
  });
  v.insert(at, r);
}

}  // namespace

void RealtimeExecutor::add(ComponentRunner& runner) {
  for (auto& g : groups_) {
    if (g.period_ns == runner.period_ns()) {
      insert_in_stage_order(g.runners, &runner);
      return;
    }
  }
  groups_.push_back(Group{runner.period_ns(), {&runner}});
}

void RealtimeExecutor::run() {
  const RealtimeSetup process = prepare_realtime_process(options_);
  setups_.assign(groups_.size(), process);
  // Every loop thread applies its set-up, then waits until all have: a required set-up
  // that was refused ends the run before any component steps.
  std::latch ready(static_cast<std::ptrdiff_t>(groups_.size()));
  std::atomic<bool> go{false};
  std::vector<std::thread> threads;
  for (size_t i = 0; i < groups_.size(); ++i) {
    threads.emplace_back([this, i, &ready, &go] {
      prepare_realtime_thread(options_, static_cast<int>(i), setups_[i]);
      ready.count_down();
      go.wait(false);
      if (!stop_.requested()) run_group(groups_[i]);
    });
  }
  ready.wait();
  std::vector<std::string> refused;
  for (const auto& s : setups_) {
    for (const auto& r : s.refused) {
      if (std::find(refused.begin(), refused.end(), r) == refused.end()) refused.push_back(r);
    }
  }
  RealtimeSetup all = setups_.empty() ? process : setups_.front();
  all.refused = refused;
  std::string failure;
  try {
    enforce_realtime(options_, all);
  } catch (const RuntimeError& e) {
    failure = e.what();
    stop_.request("real-time set-up refused");
  }
  if (failure.empty()) {
    std::string what;
    for (size_t i = 0; i < setups_.size(); ++i) {
      for (ComponentRunner* r : groups_[i].runners) r->set_realtime(setups_[i], options_.deadline_miss_budget);
      RealtimeSetup line = setups_[i];
      line.refused.clear();
      what += (i ? " | " : "") + line.summary();
    }
    if (refused.empty()) {
      spdlog::info("real-time: {} ({} loop thread{})", what, setups_.size(), setups_.size() == 1 ? "" : "s");
    } else {
      std::string why;
      for (const auto& r : refused) why += (why.empty() ? "" : "; ") + r;
      spdlog::warn("real-time: running without part of the set-up: {} ({})", why, what);
    }
  }
  go.store(true);
  go.notify_all();
  for (auto& t : threads) t.join();
  if (!failure.empty()) throw RuntimeError(failure);
}

void RealtimeExecutor::run_group(Group& g) noexcept {
  const int64_t period = g.period_ns;
  int64_t next = monotonic_now_ns() + period;
  int64_t last_wake = 0;
  int64_t next_status = monotonic_now_ns() + kStatusPeriodNs;
  while (!stop_.requested()) {
    sleep_until_monotonic(next);
    const int64_t wake = monotonic_now_ns();
    const int64_t now = clock_.now_ns();
    for (ComponentRunner* r : g.runners) {
      if (last_wake != 0) r->record_period(wake - last_wake);
      r->step(now);
    }
    last_wake = wake;
    const int64_t end = monotonic_now_ns();
    next += period;
    if (end > next) {
      // Overran into the next period(s): skip the missed deadlines instead of bursting.
      const int64_t missed = (end - next) / period + 1;
      next += missed * period;
      for (ComponentRunner* r : g.runners) r->record_overrun();
      last_wake = 0;  // the period after a skip is not a jitter sample
    }
    if (end >= next_status) {
      for (ComponentRunner* r : g.runners) r->publish_status(clock_.now_ns());
      next_status += kStatusPeriodNs;
    }
  }
}

LockstepExecutor::LockstepExecutor(SimClock& clock, StopToken& stop, int64_t tick_ns)
    : clock_(clock), stop_(stop), tick_ns_(tick_ns) {
  next_status_ns_ = kStatusPeriodNs;
}

void LockstepExecutor::add(ComponentRunner& runner) {
  const auto at = std::upper_bound(slots_.begin(), slots_.end(), runner.tick_stage(),
                                   [](TickStage s, const Slot& slot) { return s < slot.runner->tick_stage(); });
  slots_.insert(at, Slot{&runner, clock_.now_ns()});
}

uint64_t LockstepExecutor::run(uint64_t max_ticks) {
  uint64_t ran = 0;
  while (ran < max_ticks && !stop_.requested()) {
    const int64_t now = static_cast<int64_t>(tick_) * tick_ns_;
    clock_.set(now);
    for (Slot& s : slots_) {
      if (now >= s.next_due_ns) {
        s.runner->step(now);
        s.next_due_ns += s.runner->period_ns();
        // A component slower than its period in sim time cannot fall behind: no bursts.
        if (s.next_due_ns <= now) s.next_due_ns = now + s.runner->period_ns();
      }
    }
    if (now >= next_status_ns_) {
      for (Slot& s : slots_) s.runner->publish_status(now);
      next_status_ns_ += kStatusPeriodNs;
    }
    ++tick_;
    ++ran;
  }
  // Leave the clock at the end of the last tick so that stop-time samples are stamped after it.
  clock_.set(static_cast<int64_t>(tick_) * tick_ns_);
  return ran;
}

}  // namespace sa::runtime
