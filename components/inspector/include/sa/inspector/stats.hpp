#pragma once
// Sliding-window statistics for `sa topic hz|bw|delay` (no DDS, no clock: callers pass
// the times). Windows hold the last N samples; all times in seconds unless named _ns.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <vector>

namespace sa::inspector {

struct RateStats {
  size_t samples = 0;        // arrivals in the window
  double rate_hz = 0;        // (samples - 1) / (t_last - t_first)
  double period_mean_s = 0;  // inter-arrival period over the window
  double period_min_s = 0;
  double period_max_s = 0;
  double period_std_s = 0;   // sample standard deviation
};

struct BandwidthStats {
  size_t samples = 0;
  double bytes_per_s = 0;    // bytes of all but the first sample / (t_last - t_first)
  double mean_bytes = 0;
  size_t min_bytes = 0;
  size_t max_bytes = 0;
};

// The last `window` arrivals (time, size).
class ArrivalWindow {
 public:
  explicit ArrivalWindow(size_t window);
  void add(int64_t t_ns, size_t bytes);
  RateStats rate() const;
  BandwidthStats bandwidth() const;
  uint64_t total() const noexcept { return total_; }
  size_t size() const noexcept { return t_ns_.size(); }

 private:
  size_t window_;
  std::deque<int64_t> t_ns_;
  std::deque<size_t> bytes_;
  uint64_t total_ = 0;
};

struct DelayStats {
  size_t samples = 0;
  double mean_s = 0, p50_s = 0, p99_s = 0, min_s = 0, max_s = 0;
};

// The last `window` delays; percentiles are exact (nearest rank on a sorted copy).
class DelayWindow {
 public:
  explicit DelayWindow(size_t window);
  void add(double delay_s);
  DelayStats stats() const;
  uint64_t total() const noexcept { return total_; }

 private:
  size_t window_;
  std::deque<double> d_;
  uint64_t total_ = 0;
};

// Nearest-rank percentile (p in [0, 1]) of unsorted values; 0 for an empty set.
double nearest_rank(std::vector<double> values, double p);

}  // namespace sa::inspector
