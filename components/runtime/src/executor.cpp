#include "sa/runtime/executor.hpp"

#include <pthread.h>
#include <sched.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <thread>

#include <spdlog/spdlog.h>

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

void apply_thread_policy(const RealtimeOptions& o, int index, const std::string& label) {
  if (o.fifo_priority > 0) {
    sched_param sp{};
    sp.sched_priority = o.fifo_priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (rc != 0) {
      spdlog::warn("{}: SCHED_FIFO priority {} not permitted ({}); running with the default scheduler", label,
                   o.fifo_priority, std::strerror(rc));
    }
  }
  if (!o.cpus.empty()) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(o.cpus[static_cast<size_t>(index) % o.cpus.size()], &set);
    const int rc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
    if (rc != 0) spdlog::warn("{}: CPU pinning failed ({})", label, std::strerror(rc));
  }
}

}  // namespace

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

void RealtimeExecutor::add(ComponentRunner& runner) {
  for (auto& g : groups_) {
    if (g.period_ns == runner.period_ns()) {
      g.runners.push_back(&runner);
      return;
    }
  }
  groups_.push_back(Group{runner.period_ns(), {&runner}});
}

void RealtimeExecutor::run() {
  std::vector<std::thread> threads;
  for (size_t i = 0; i < groups_.size(); ++i) {
    threads.emplace_back([this, i] { run_group(groups_[i], static_cast<int>(i)); });
  }
  for (auto& t : threads) t.join();
}

void RealtimeExecutor::run_group(Group& g, int index) noexcept {
  apply_thread_policy(options_, index, g.runners.front()->name());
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
  slots_.push_back(Slot{&runner, clock_.now_ns()});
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
