#include "sa/inspector/stats.hpp"

#include <algorithm>
#include <cmath>

namespace sa::inspector {

ArrivalWindow::ArrivalWindow(size_t window) : window_(std::max<size_t>(window, 2)) {}

void ArrivalWindow::add(int64_t t_ns, size_t bytes) {
  t_ns_.push_back(t_ns);
  bytes_.push_back(bytes);
  ++total_;
  while (t_ns_.size() > window_) {
    t_ns_.pop_front();
    bytes_.pop_front();
  }
}

RateStats ArrivalWindow::rate() const {
  RateStats s;
  s.samples = t_ns_.size();
  if (s.samples < 2) return s;
  double sum = 0, sum2 = 0;
  s.period_min_s = 1e300;
  s.period_max_s = 0;
  for (size_t i = 1; i < t_ns_.size(); ++i) {
    const double p = static_cast<double>(t_ns_[i] - t_ns_[i - 1]) * 1e-9;
    sum += p;
    s.period_min_s = std::min(s.period_min_s, p);
    s.period_max_s = std::max(s.period_max_s, p);
  }
  const double n = static_cast<double>(s.samples - 1);
  s.period_mean_s = sum / n;
  for (size_t i = 1; i < t_ns_.size(); ++i) {
    const double d = static_cast<double>(t_ns_[i] - t_ns_[i - 1]) * 1e-9 - s.period_mean_s;
    sum2 += d * d;
  }
  s.period_std_s = n > 1 ? std::sqrt(sum2 / (n - 1)) : 0.0;
  const double span = static_cast<double>(t_ns_.back() - t_ns_.front()) * 1e-9;
  s.rate_hz = span > 0 ? n / span : 0.0;
  return s;
}

BandwidthStats ArrivalWindow::bandwidth() const {
  BandwidthStats b;
  b.samples = bytes_.size();
  if (b.samples == 0) return b;
  size_t total = 0;
  b.min_bytes = bytes_.front();
  b.max_bytes = bytes_.front();
  for (size_t x : bytes_) {
    total += x;
    b.min_bytes = std::min(b.min_bytes, x);
    b.max_bytes = std::max(b.max_bytes, x);
  }
  b.mean_bytes = static_cast<double>(total) / static_cast<double>(b.samples);
  if (b.samples >= 2) {
    const double span = static_cast<double>(t_ns_.back() - t_ns_.front()) * 1e-9;
    // The first sample's bytes arrived at the start of the span, not within it.
    if (span > 0) b.bytes_per_s = static_cast<double>(total - bytes_.front()) / span;
  }
  return b;
}

DelayWindow::DelayWindow(size_t window) : window_(std::max<size_t>(window, 1)) {}

void DelayWindow::add(double delay_s) {
  d_.push_back(delay_s);
  ++total_;
  while (d_.size() > window_) d_.pop_front();
}

DelayStats DelayWindow::stats() const {
  DelayStats s;
  s.samples = d_.size();
  if (d_.empty()) return s;
  std::vector<double> v(d_.begin(), d_.end());
  double sum = 0;
  for (double x : v) sum += x;
  s.mean_s = sum / static_cast<double>(v.size());
  std::sort(v.begin(), v.end());
  s.min_s = v.front();
  s.max_s = v.back();
  s.p50_s = nearest_rank(v, 0.5);
  s.p99_s = nearest_rank(v, 0.99);
  return s;
}

double nearest_rank(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  p = std::clamp(p, 0.0, 1.0);
  const size_t rank = static_cast<size_t>(std::ceil(p * static_cast<double>(values.size())));
  return values[rank == 0 ? 0 : rank - 1];
}

}  // namespace sa::inspector
