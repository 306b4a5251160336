#pragma once
// Receiving-side statistics for one camera stream: frames received, late frames, frames
// missed (gaps in the frame-info sequence numbers), frame rate and capture-to-receive
// latency percentiles. Allocation-free after construction.
//
// Latency = receive time - capture stamp, both on the deployment clock. Across hosts the
// clocks must be synchronised (PTP/chrony) for the figure to mean anything.
#include <array>
#include <cstdint>

#include "sa/common/stats.hpp"

namespace sa::camera_relay {

class FrameMonitor {
 public:
  // A frame whose latency exceeds late_s counts as late.
  explicit FrameMonitor(double late_s = 0.1);

  void on_image(int64_t capture_ns, int64_t receive_ns, size_t bytes) noexcept;
  // Frame-info samples carry the publisher's frame sequence number (1, 2, ...).
  void on_info(uint64_t seq, int64_t receive_ns) noexcept;

  uint64_t received() const { return received_; }
  uint64_t late() const { return late_; }
  uint64_t missed() const { return missed_; }
  uint64_t infos() const { return infos_; }
  uint64_t bytes() const { return bytes_; }
  // Frames per second over the last kRateWindow frames; 0 if the newest is older than 1 s.
  double fps(int64_t now_ns) const noexcept;
  // The publisher's frame rate from the span of frame-info sequence numbers seen since the
  // last reset: what it sent, independent of what this subscriber lost. 0 until two infos.
  double publisher_fps() const noexcept;
  double latency_ms_p50() const { return latency_.percentile(0.5); }
  double latency_ms_p99() const { return latency_.percentile(0.99); }
  double latency_ms_max() const { return latency_.max_seen(); }
  double latency_ms_last() const { return last_latency_ms_; }
  int64_t last_receive_ns() const { return last_receive_ns_; }
  double late_threshold_s() const { return late_s_; }
  void reset() noexcept;

  static constexpr int kRateWindow = 61;

 private:
  double late_s_;
  Histogram latency_{1000.0, 10000};  // ms, 0.1 ms bins
  std::array<int64_t, kRateWindow> times_{};
  int n_times_ = 0;
  int head_ = 0;
  uint64_t received_ = 0, late_ = 0, missed_ = 0, infos_ = 0, bytes_ = 0;
  uint64_t last_seq_ = 0;
  uint64_t first_seq_ = 0;
  int64_t first_info_ns_ = 0, last_info_ns_ = 0;
  double last_latency_ms_ = 0.0;
  int64_t last_receive_ns_ = 0;
};

}  // namespace sa::camera_relay
