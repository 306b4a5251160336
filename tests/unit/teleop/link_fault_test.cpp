#include "sa/teleop/link_fault.hpp"

#include <gtest/gtest.h>

namespace {

using sa::teleop::DelayLine;
using sa::teleop::LinkFaultConfig;

TEST(LinkFault, DelaysEverySampleByTheConfiguredTime) {
  DelayLine<int> line(LinkFaultConfig{0.010, 0.0, 0.0, 1});
  int out = -1;
  for (int k = 0; k < 100; ++k) {
    line.push(k, k * 1'000'000LL);
    const bool due = line.pop_due(k * 1'000'000LL, out);
    if (k < 10) {
      EXPECT_FALSE(due) << k;
    } else {
      ASSERT_TRUE(due);
      EXPECT_EQ(out, k - 10);
    }
  }
}

TEST(LinkFault, LossRateMatchesTheProbability) {
  DelayLine<int> line(LinkFaultConfig{0.0, 0.0, 0.2, 42});
  int delivered = 0, out;
  for (int k = 0; k < 20000; ++k) {
    line.push(k, k);
    if (line.pop_due(k, out)) ++delivered;
  }
  // Binomial(20000, 0.8): sd 57; 5 sd.
  EXPECT_NEAR(delivered, 16000, 290);
  EXPECT_EQ(line.dropped(), 20000u - static_cast<unsigned>(delivered));
}

TEST(LinkFault, JitterNeverReordersAndStaysWithinBounds) {
  DelayLine<int> line(LinkFaultConfig{0.005, 0.004, 0.0, 3});
  int out = -1, last = -1;
  for (int k = 0; k < 5000; ++k) {
    line.push(k, k * 1'000'000LL);
    if (line.pop_due(k * 1'000'000LL, out)) {
      EXPECT_GT(out, last);
      EXPECT_GE(k - out, 5);
      EXPECT_LE(k - out, 9 + 1);
      last = out;
    }
  }
}

TEST(LinkFault, SameSeedSameDrops) {
  auto run = [] {
    DelayLine<int> line(LinkFaultConfig{0.001, 0.002, 0.3, 9});
    std::vector<int> got;
    int out;
    for (int k = 0; k < 1000; ++k) {
      line.push(k, k * 1'000'000LL);
      if (line.pop_due(k * 1'000'000LL, out)) got.push_back(out);
    }
    return got;
  };
  EXPECT_EQ(run(), run());
}

}  // namespace
