#pragma once
// Hosts one component: lifecycle state machine, step timing statistics and its
// periodic status sample on sa/status.
#include <cstdint>
#include <memory>
#include <string>

#include "sa/common/stats.hpp"
#include "sa/runtime/component.hpp"

namespace sa::runtime {

struct RealtimeSetup;  // executor.hpp

class ComponentRunner {
 public:
  ComponentRunner(std::unique_ptr<Component> component, ContextInfo info, Params params,
                  dds::Participant& participant, const Clock& clock, StopToken& stop);
  ~ComponentRunner();
  ComponentRunner(const ComponentRunner&) = delete;
  ComponentRunner& operator=(const ComponentRunner&) = delete;

  // Throws ConfigError (parameters) or RuntimeError (DDS set-up).
  void configure();
  void activate();
  void deactivate() noexcept;
  void shutdown() noexcept;

  // One step at deployment time now_ns; records the step's CPU duration.
  void step(int64_t now_ns) noexcept;
  // Real-time executors report the measured period of each tick (ns).
  void record_period(int64_t period_ns) noexcept;
  void record_overrun() noexcept { ++overruns_; }
  // What the real-time set-up got for this runner's thread, and its deadline-miss budget
  // (fraction of ticks); both go into the status counters (rt_*, dl_budget_ppm, dl_used_ppm).
  void set_realtime(const RealtimeSetup& setup, double deadline_miss_budget) noexcept;
  // Publishes the status sample; window_s is the status window on the deployment clock.
  void publish_status(int64_t now_ns) noexcept;

  const std::string& name() const { return ctx_.name(); }
  double rate_hz() const { return ctx_.rate_hz(); }
  int64_t period_ns() const { return period_ns_; }
  uint64_t ticks() const { return ticks_; }
  sa_msg_LifecycleState state() const { return state_; }
  Component& component() { return *component_; }
  ComponentContext& context() { return ctx_; }
  const Histogram& period_jitter_us() const { return jitter_total_; }
  const Histogram& step_time_us() const { return step_total_; }
  uint64_t overruns() const { return overruns_; }
  TickStage tick_stage() const { return component_->tick_stage(); }

 private:
  std::unique_ptr<Component> component_;
  ComponentContext ctx_;
  Params params_;
  sa_msg_LifecycleState state_ = sa_msg_STATE_UNCONFIGURED;
  int64_t period_ns_ = 0;
  uint64_t ticks_ = 0;
  uint64_t overruns_ = 0;
  // Window statistics (reset at each status sample) and totals since activation.
  Histogram jitter_window_{1000.0, 1000};
  Histogram step_window_{2000.0, 2000};
  Histogram jitter_total_{1000.0, 1000};
  Histogram step_total_{2000.0, 2000};
  uint64_t window_ticks_ = 0;
  int64_t window_start_ns_ = 0;
  StatusReport report_;
  // Real-time set-up of this runner's thread (valid when rt_applied_).
  bool rt_applied_ = false, rt_locked_ = false;
  int64_t rt_locked_kib_ = 0, rt_priority_ = 0, rt_cpu_mask_ = 0, dl_budget_ppm_ = 0;
  dds::Writer<sa_msg_ComponentStatus> status_writer_;
  sa_msg_ComponentStatus status_{};
  std::string hostname_;
};

}  // namespace sa::runtime
