#include "sa/common/stats.hpp"

#include <algorithm>

namespace sa {

Histogram::Histogram(double max_value, int bins)
    : max_value_(max_value), bin_width_(max_value / bins), bins_(static_cast<size_t>(bins), 0) {}

void Histogram::add(double x) noexcept {
  if (!(x >= 0.0)) x = 0.0;  // also maps NaN to 0
  size_t i = static_cast<size_t>(x / bin_width_);
  if (i >= bins_.size()) {
    i = bins_.size() - 1;
    ++overflow_;
  }
  ++bins_[i];
  ++count_;
  max_seen_ = std::max(max_seen_, x);
}

void Histogram::reset() noexcept {
  std::fill(bins_.begin(), bins_.end(), 0);
  count_ = overflow_ = 0;
  max_seen_ = 0.0;
}

double Histogram::percentile(double p) const noexcept {
  if (count_ == 0) return 0.0;
  const double target = p * static_cast<double>(count_);
  uint64_t acc = 0;
  for (size_t i = 0; i < bins_.size(); ++i) {
    acc += bins_[i];
    if (static_cast<double>(acc) >= target) {
      if (i + 1 == bins_.size() && overflow_ > 0) return max_seen_;
      return std::min(static_cast<double>(i + 1) * bin_width_, std::max(max_seen_, bin_width_));
    }
  }
  return max_value_;
}

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double pos = p * static_cast<double>(values.size() - 1);
  const size_t lo = static_cast<size_t>(pos);
  const size_t hi = std::min(lo + 1, values.size() - 1);
  const double f = pos - static_cast<double>(lo);
  return values[lo] * (1.0 - f) + values[hi] * f;
}

}  // namespace sa
