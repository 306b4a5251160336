#include "sa/runtime/runner.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdlib>

#include "sa/common/key_values.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/runtime/executor.hpp"

namespace sa::runtime {
namespace {

std::string local_hostname() {
  char buf[256] = {};
  if (gethostname(buf, sizeof(buf) - 1) != 0) return "unknown";
  return buf;
}

void fill_string_sequence(dds_sequence_string63& seq, const std::vector<std::string>& items) {
  const uint32_t n = static_cast<uint32_t>(std::min<size_t>(items.size(), 32));
  seq._buffer = static_cast<decltype(seq._buffer)>(dds_alloc(sizeof(*seq._buffer) * 32));
  seq._maximum = 32;
  seq._length = n;
  seq._release = true;
  for (uint32_t i = 0; i < n; ++i) copy_string(seq._buffer[i], items[i]);
}

}  // namespace

ComponentRunner::ComponentRunner(std::unique_ptr<Component> component, ContextInfo info, Params params,
                                 dds::Participant& participant, const Clock& clock, StopToken& stop)
    : component_(std::move(component)),
      ctx_(std::move(info), participant, clock, stop),
      params_(std::move(params)),
      hostname_(local_hostname()) {}

ComponentRunner::~ComponentRunner() {
  shutdown();
  dds_sample_free(&status_, &sa_msg_ComponentStatus_desc, DDS_FREE_CONTENTS);
}

void ComponentRunner::configure() {
  component_->configure(ctx_, params_);
  params_.finish();
  const double rate = ctx_.rate_hz();
  if (!(rate > 0.0)) throw ConfigError(ctx_.name() + ": rate_hz must be > 0");
  period_ns_ = static_cast<int64_t>(std::llround(1e9 / rate));
  status_writer_ = dds::Writer<sa_msg_ComponentStatus>(ctx_.participant(), dds::topics::status(), {}, ctx_.name());

  copy_string(status_.component, ctx_.name());
  copy_string(status_.type, ctx_.type());
  copy_string(status_.process, ctx_.process());
  copy_string(status_.host, ctx_.host().empty() ? hostname_ : ctx_.host());
  status_.pid = static_cast<int32_t>(getpid());
  status_.rate_configured_hz = rate;
  status_.counters._buffer =
      static_cast<sa_msg_Counter*>(dds_alloc(sizeof(sa_msg_Counter) * StatusReport::kMaxCounters));
  status_.counters._maximum = StatusReport::kMaxCounters;
  status_.counters._release = true;
  fill_string_sequence(status_.writes, ctx_.writes());
  std::vector<std::string> reads;
  for (const auto& r : ctx_.reads()) reads.push_back(r.topic);
  fill_string_sequence(status_.reads, reads);
  state_ = sa_msg_STATE_INACTIVE;
}

void ComponentRunner::activate() {
  component_->activate();
  state_ = sa_msg_STATE_ACTIVE;
  ticks_ = 0;
  window_ticks_ = 0;
  window_start_ns_ = ctx_.clock().now_ns();
}

void ComponentRunner::deactivate() noexcept {
  if (state_ != sa_msg_STATE_ACTIVE) return;
  component_->deactivate();
  state_ = sa_msg_STATE_INACTIVE;
  publish_status(ctx_.clock().now_ns());
}

void ComponentRunner::shutdown() noexcept {
  if (state_ == sa_msg_STATE_FINALIZED || state_ == sa_msg_STATE_UNCONFIGURED) return;
  deactivate();
  component_->shutdown();
  state_ = sa_msg_STATE_FINALIZED;
}

void ComponentRunner::step(int64_t now_ns) noexcept {
  const int64_t t0 = monotonic_now_ns();
  TickInfo tick{now_ns, ticks_, 1e-9 * static_cast<double>(period_ns_)};
  component_->step(tick);
  const double us = 1e-3 * static_cast<double>(monotonic_now_ns() - t0);
  step_window_.add(us);
  step_total_.add(us);
  ++ticks_;
  ++window_ticks_;
}

void ComponentRunner::record_period(int64_t period_ns) noexcept {
  const double jitter_us = 1e-3 * std::abs(static_cast<double>(period_ns - period_ns_));
  jitter_window_.add(jitter_us);
  jitter_total_.add(jitter_us);
}

void ComponentRunner::set_realtime(const RealtimeSetup& setup, double deadline_miss_budget) noexcept {
  rt_applied_ = true;
  rt_locked_ = setup.memory_locked;
  rt_locked_kib_ = setup.locked_kib;
  rt_priority_ = setup.fifo ? setup.priority : 0;
  rt_cpu_mask_ = static_cast<int64_t>(setup.cpu_mask);
  dl_budget_ppm_ = std::llround(1e6 * deadline_miss_budget);
}

void ComponentRunner::publish_status(int64_t now_ns) noexcept {
  const double window_s = 1e-9 * static_cast<double>(now_ns - window_start_ns_);
  status_.state = state_;
  status_.rate_measured_hz = window_s > 0 ? static_cast<double>(window_ticks_) / window_s : 0.0;
  status_.jitter_p50_us = jitter_window_.percentile(0.5);
  status_.jitter_p99_us = jitter_window_.percentile(0.99);
  status_.step_time_p99_us = step_window_.percentile(0.99);
  status_.ticks = ticks_;
  status_.overruns = overruns_;

  report_.clear();
  uint64_t deadline_total = 0;
  for (const auto& r : ctx_.reads()) {
    const uint64_t missed = dds::reader_deadline_missed(r.handle);
    deadline_total += missed;
    if (missed > 0) {
      // "dl:<topic without sa/>" so the counter says which input was late.
      std::string_view t = r.topic;
      if (t.substr(0, 3) == "sa/") t.remove_prefix(3);
      char name[32];
      copy_string(name, std::string("dl:").append(t));
      report_.counter(name, static_cast<int64_t>(missed));
    }
  }
  status_.deadline_misses = deadline_total;
  component_->report(report_);
  if (rt_applied_) {
    // After the component's own counters: what the real-time set-up got, and the
    // deadline-miss budget next to what the run has used of it (both per million ticks).
    report_.counter("rt_memory_locked", rt_locked_ ? 1 : 0);
    report_.counter("rt_locked_kib", rt_locked_kib_);
    report_.counter("rt_fifo_priority", rt_priority_);
    report_.counter("rt_cpu_mask", rt_cpu_mask_);
    report_.counter("dl_budget_ppm", dl_budget_ppm_);
    const uint64_t missed = overruns_ + deadline_total;
    report_.counter("dl_used_ppm", ticks_ > 0 ? static_cast<int64_t>(missed * 1'000'000 / ticks_) : 0);
  }
  status_.counters._length = static_cast<uint32_t>(report_.size());
  for (int i = 0; i < report_.size(); ++i) {
    copy_string(status_.counters._buffer[i].name, report_.name(i));
    status_.counters._buffer[i].value = report_.value(i);
  }
  copy_string(status_.detail, report_.detail());
  status_writer_.publish(status_, now_ns);

  jitter_window_.reset();
  step_window_.reset();
  window_ticks_ = 0;
  window_start_ns_ = now_ns;
}

}  // namespace sa::runtime
