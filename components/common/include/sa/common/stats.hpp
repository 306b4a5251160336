#pragma once
// Allocation-free statistics for the 1 kHz paths: a fixed-bin histogram for
// percentiles (period jitter, step time) and running mean/variance.
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace sa {

// Histogram over [0, max) in equal bins; values beyond land in the last bin and
// are counted as overflow. Percentiles resolve to the bin's upper edge.
class Histogram {
 public:
  Histogram(double max_value, int bins);
  void add(double x) noexcept;
  void reset() noexcept;
  double percentile(double p) const noexcept;  // p in [0, 1]
  uint64_t count() const noexcept { return count_; }
  uint64_t overflow() const noexcept { return overflow_; }
  double max_seen() const noexcept { return max_seen_; }

 private:
  double max_value_;
  double bin_width_;
  std::vector<uint64_t> bins_;
  uint64_t count_ = 0;
  uint64_t overflow_ = 0;
  double max_seen_ = 0.0;
};

class RunningStats {
 public:
  void add(double x) noexcept {
    ++n_;
    const double d = x - mean_;
    mean_ += d / static_cast<double>(n_);
    m2_ += d * (x - mean_);
    min_ = n_ == 1 ? x : std::fmin(min_, x);
    max_ = n_ == 1 ? x : std::fmax(max_, x);
  }
  uint64_t count() const noexcept { return n_; }
  double mean() const noexcept { return mean_; }
  double stddev() const noexcept { return n_ > 1 ? std::sqrt(m2_ / static_cast<double>(n_ - 1)) : 0.0; }
  double min() const noexcept { return min_; }
  double max() const noexcept { return max_; }

 private:
  uint64_t n_ = 0;
  double mean_ = 0.0, m2_ = 0.0, min_ = 0.0, max_ = 0.0;
};

// Exact percentile of a sample set (sorts a copy); for tools and benchmarks, not loops.
double percentile(std::vector<double> values, double p);

}  // namespace sa
