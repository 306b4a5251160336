// Windowed statistics of sa topic hz/bw/delay against hand-computed values.
#include <gtest/gtest.h>

#include <cmath>

#include "sa/inspector/stats.hpp"

namespace {

using sa::inspector::ArrivalWindow;
using sa::inspector::DelayWindow;

TEST(ArrivalWindow, UniformArrivalsGiveTheExactRate) {
  ArrivalWindow w(1000);
  for (int i = 0; i < 500; ++i) w.add(int64_t{1'000'000} * i, 100);  // 1 ms apart
  const auto r = w.rate();
  EXPECT_EQ(r.samples, 500u);
  EXPECT_DOUBLE_EQ(r.rate_hz, 1000.0);
  EXPECT_DOUBLE_EQ(r.period_mean_s, 1e-3);
  EXPECT_DOUBLE_EQ(r.period_min_s, 1e-3);
  EXPECT_DOUBLE_EQ(r.period_max_s, 1e-3);
  EXPECT_NEAR(r.period_std_s, 0.0, 1e-15);
}

TEST(ArrivalWindow, AlternatingPeriods) {
  // Periods 0.5 ms, 1.5 ms, 0.5 ms, ...: mean 1 ms; sample std of n values +-0.5 ms is
  // 0.5 ms * sqrt(n / (n - 1)).
  ArrivalWindow w(100000);
  int64_t t = 0;
  const int n = 1000;  // periods
  w.add(t, 1);
  for (int i = 0; i < n; ++i) {
    t += i % 2 == 0 ? 500'000 : 1'500'000;
    w.add(t, 1);
  }
  const auto r = w.rate();
  EXPECT_NEAR(r.period_mean_s, 1e-3, 1e-15);
  EXPECT_NEAR(r.rate_hz, 1000.0, 1e-9);
  EXPECT_DOUBLE_EQ(r.period_min_s, 0.5e-3);
  EXPECT_DOUBLE_EQ(r.period_max_s, 1.5e-3);
  EXPECT_NEAR(r.period_std_s, 0.5e-3 * std::sqrt(n / (n - 1.0)), 1e-12);
}

TEST(ArrivalWindow, WindowKeepsTheLastSamplesOnly) {
  ArrivalWindow w(10);
  for (int i = 0; i < 100; ++i) w.add(int64_t{10'000'000} * i, 1);  // 100 Hz
  for (int i = 0; i < 10; ++i) w.add(int64_t{1'000'000'000} + int64_t{1'000'000} * i, 1);  // then 1 kHz
  EXPECT_EQ(w.size(), 10u);
  EXPECT_EQ(w.total(), 110u);
  EXPECT_NEAR(w.rate().rate_hz, 1000.0, 1e-9) << "only the last 10 arrivals count";
}

TEST(ArrivalWindow, Bandwidth) {
  ArrivalWindow w(1000);
  // 11 samples 0.1 s apart (1 s span); sizes 100, 200, ..., 1100 bytes.
  for (int i = 0; i <= 10; ++i) w.add(int64_t{100'000'000} * i, static_cast<size_t>(100 * (i + 1)));
  const auto b = w.bandwidth();
  EXPECT_EQ(b.samples, 11u);
  EXPECT_DOUBLE_EQ(b.mean_bytes, 600.0);
  EXPECT_EQ(b.min_bytes, 100u);
  EXPECT_EQ(b.max_bytes, 1100u);
  // Bytes arriving within the 1 s span: all but the first sample, 6600 - 100.
  EXPECT_DOUBLE_EQ(b.bytes_per_s, 6500.0);
}

TEST(ArrivalWindow, TooFewSamples) {
  ArrivalWindow w(10);
  EXPECT_EQ(w.rate().rate_hz, 0.0);
  w.add(5, 10);
  EXPECT_EQ(w.rate().samples, 1u);
  EXPECT_EQ(w.rate().rate_hz, 0.0);
  EXPECT_EQ(w.bandwidth().bytes_per_s, 0.0);
}

TEST(DelayWindow, PercentilesByNearestRank) {
  DelayWindow d(1000);
  for (int i = 100; i >= 1; --i) d.add(i * 1e-3);  // 1..100 ms, unsorted input
  const auto s = d.stats();
  EXPECT_EQ(s.samples, 100u);
  EXPECT_NEAR(s.mean_s, 50.5e-3, 1e-12);
  EXPECT_NEAR(s.p50_s, 50e-3, 1e-12) << "ceil(0.5 * 100) = 50th value";
  EXPECT_NEAR(s.p99_s, 99e-3, 1e-12);
  EXPECT_NEAR(s.min_s, 1e-3, 1e-12);
  EXPECT_NEAR(s.max_s, 100e-3, 1e-12);
  EXPECT_EQ(sa::inspector::nearest_rank({}, 0.5), 0.0);
  EXPECT_EQ(sa::inspector::nearest_rank({3.0}, 0.99), 3.0);
}

}  // namespace
