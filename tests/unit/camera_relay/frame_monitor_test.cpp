// Receive statistics against hand-computed values.
#include <gtest/gtest.h>

#include "sa/camera_relay/frame_monitor.hpp"
#include "sa/common/time.hpp"

namespace {

using sa::camera_relay::FrameMonitor;
constexpr int64_t kMs = sa::kNsPerMs;

TEST(FrameMonitor, RateLatencyLateAndMissed) {
  FrameMonitor m(0.05);  // late above 50 ms
  // 30 fps for 2 s; latency 4 ms except every 10th frame at 80 ms (late).
  const int64_t period = sa::kNsPerSec / 30;
  int64_t t = 0;
  for (int i = 0; i < 60; ++i) {
    t = 1000 * sa::kNsPerSec + i * period;
    const int64_t lat = (i % 10 == 9) ? 80 * kMs : 4 * kMs;
    m.on_image(t, t + lat, 1000);
  }
  EXPECT_EQ(m.received(), 60u);
  EXPECT_EQ(m.late(), 6u);
  EXPECT_EQ(m.bytes(), 60000u);
  // The window holds all 60 frames: rate = 59 / (last receive - first receive); frame 0 came
  // 4 ms after capture, frame 59 (a late one) 80 ms after.
  const int64_t first_rx = 1000 * sa::kNsPerSec + 4 * kMs;
  const int64_t last_rx = 1000 * sa::kNsPerSec + 59 * period + 80 * kMs;
  EXPECT_NEAR(m.fps(last_rx), 59.0 / sa::ns_to_s(last_rx - first_rx), 1e-9);
  // Percentiles resolve to 0.1 ms bins (upper edge).
  EXPECT_NEAR(m.latency_ms_p50(), 4.0, 0.11);
  EXPECT_NEAR(m.latency_ms_p99(), 80.0, 0.11);
  EXPECT_DOUBLE_EQ(m.latency_ms_max(), 80.0);
  // No frames for more than a second: the rate reads 0.
  EXPECT_EQ(m.fps(last_rx + 2 * sa::kNsPerSec), 0.0);

  // Sequence numbers 1..10 with 4 and 7 lost; then a publisher restart at 1 (not a gap).
  int64_t rx = 0;
  for (uint64_t s : {1, 2, 3, 5, 6, 8, 9, 10}) m.on_info(s, rx += 100 * kMs);  // 10 Hz on the receive clock
  EXPECT_EQ(m.missed(), 2u);
  // The publisher sent 9 frames after the first in 7 receive intervals of 100 ms.
  EXPECT_NEAR(m.publisher_fps(), 9.0 / 0.7, 1e-9);
  for (uint64_t s : {1, 2}) m.on_info(s, rx += 100 * kMs);
  EXPECT_EQ(m.missed(), 2u);
  EXPECT_EQ(m.infos(), 10u);
  EXPECT_NEAR(m.publisher_fps(), 10.0, 1e-9);  // the new span: 1 frame in 100 ms
}

TEST(FrameMonitor, SteadyRateOverTheWindow) {
  FrameMonitor m;
  const int64_t period = sa::kNsPerSec / 25;
  for (int i = 0; i < 200; ++i) m.on_image(i * period, i * period + kMs, 1);
  EXPECT_NEAR(m.fps(199 * period + kMs), 25.0, 1e-6);
  m.reset();
  EXPECT_EQ(m.received(), 0u);
  EXPECT_EQ(m.fps(0), 0.0);
}

}  // namespace
