#include "sa/camera_relay/frame_monitor.hpp"

#include "sa/common/time.hpp"

namespace sa::camera_relay {

FrameMonitor::FrameMonitor(double late_s) : late_s_(late_s) {}

void FrameMonitor::on_image(int64_t capture_ns, int64_t receive_ns, size_t bytes) noexcept {
  ++received_;
  bytes_ += bytes;
  const double latency_ms = 1e-6 * static_cast<double>(receive_ns - capture_ns);
  last_latency_ms_ = latency_ms;
  latency_.add(latency_ms < 0.0 ? 0.0 : latency_ms);
  if (latency_ms > 1e3 * late_s_) ++late_;
  times_[static_cast<size_t>(head_)] = receive_ns;
  head_ = (head_ + 1) % kRateWindow;
  if (n_times_ < kRateWindow) ++n_times_;
  last_receive_ns_ = receive_ns;
}

void FrameMonitor::on_info(uint64_t seq, int64_t receive_ns) noexcept {
  ++infos_;
  // A restarted publisher starts again at 1: not a gap, a new span.
  if (last_seq_ != 0 && seq > last_seq_ + 1) missed_ += seq - last_seq_ - 1;
  if (first_seq_ == 0 || seq <= last_seq_) {
    first_seq_ = seq;
    first_info_ns_ = receive_ns;
  }
  last_seq_ = seq;
  last_info_ns_ = receive_ns;
}

double FrameMonitor::publisher_fps() const noexcept {
  if (first_seq_ == 0 || last_seq_ <= first_seq_ || last_info_ns_ <= first_info_ns_) return 0.0;
  return static_cast<double>(last_seq_ - first_seq_) / ns_to_s(last_info_ns_ - first_info_ns_);
}

double FrameMonitor::fps(int64_t now_ns) const noexcept {
  if (n_times_ < 2 || now_ns - last_receive_ns_ > kNsPerSec) return 0.0;
  const int newest = (head_ + kRateWindow - 1) % kRateWindow;
  const int oldest = n_times_ < kRateWindow ? 0 : head_;
  const int64_t span = times_[static_cast<size_t>(newest)] - times_[static_cast<size_t>(oldest)];
  return span > 0 ? (n_times_ - 1) / ns_to_s(span) : 0.0;
}

void FrameMonitor::reset() noexcept {
  latency_.reset();
  n_times_ = head_ = 0;
  received_ = late_ = missed_ = infos_ = bytes_ = 0;
  last_seq_ = first_seq_ = 0;
  first_info_ns_ = last_info_ns_ = 0;
  last_latency_ms_ = 0.0;
  last_receive_ns_ = 0;
}

}  // namespace sa::camera_relay
