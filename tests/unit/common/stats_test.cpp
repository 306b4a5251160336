#include "sa/common/stats.hpp"

#include <random>

#include <gtest/gtest.h>

#include "sa/common/key_values.hpp"

TEST(Histogram, PercentilesMatchExactOnesWithinABin) {
  sa::Histogram h(1000.0, 1000);
  std::mt19937 rng(3);
  std::exponential_distribution<double> d(1.0 / 20.0);
  std::vector<double> xs;
  for (int i = 0; i < 20000; ++i) {
    const double x = d(rng);
    xs.push_back(x);
    h.add(x);
  }
  for (double p : {0.5, 0.9, 0.99}) {
    EXPECT_NEAR(h.percentile(p), sa::percentile(xs, p), 1.01) << p;
  }
  EXPECT_EQ(h.count(), 20000u);
}

TEST(Histogram, OverflowReportsTheMaximum) {
  sa::Histogram h(10.0, 10);
  for (int i = 0; i < 98; ++i) h.add(1.0);
  h.add(50.0);
  h.add(70.0);
  EXPECT_EQ(h.overflow(), 2u);
  EXPECT_DOUBLE_EQ(h.percentile(1.0), 70.0);
  EXPECT_LE(h.percentile(0.5), 2.0);
}

TEST(KeyValues, RoundTrip) {
  auto kv = sa::parse_key_values("eta=1 reason=manual  flag");
  EXPECT_EQ(kv.at("eta"), "1");
  EXPECT_EQ(kv.at("reason"), "manual");
  EXPECT_EQ(kv.at("flag"), "");
  EXPECT_EQ(*sa::kv_double(kv, "eta"), 1.0);
  EXPECT_FALSE(sa::kv_double(kv, "reason").has_value());
  EXPECT_EQ(sa::parse_key_values(sa::format_key_values(kv)), kv);
}
