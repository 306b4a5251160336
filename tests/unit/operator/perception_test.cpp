// The operator's perception model: statistics of the error against its configuration.
#include "sa/operator/perception.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using namespace sa::operator_model;

TEST(Perception, BiasAcrossTrialsAndNoiseAcrossFramesHaveTheConfiguredSpread) {
  Participant p;
  p.lateral_bias_m = 0.3e-3;
  p.depth_bias_m = 0.9e-3;
  p.lateral_noise_m = 0.1e-3;
  p.depth_noise_m = 0.4e-3;
  p.reaction_delay_s = 0.0;
  Perception per(p, 7);
  const Eigen::Vector3d truth(0.001, -0.002, 0.01);
  double sb_lat = 0, sb_depth = 0, sn_lat = 0, sn_depth = 0;
  const int trials = 2000, frames = 50;
  for (int k = 0; k < trials; ++k) {
    per.reset();
    const Eigen::Vector3d b = per.bias();
    sb_lat += b.x() * b.x() + b.y() * b.y();
    sb_depth += b.z() * b.z();
    for (int f = 0; f < frames; ++f) {
      const double t = f / 30.0 + 1e-6;
      const Percept& s = per.update(t, truth, Eigen::Vector2d::Zero());
      ASSERT_TRUE(s.valid);
      const Eigen::Vector3d e = s.offset_H - truth - b;
      sn_lat += e.x() * e.x() + e.y() * e.y();
      sn_depth += e.z() * e.z();
    }
  }
  const double bias_lat = std::sqrt(sb_lat / (2.0 * trials)), bias_depth = std::sqrt(sb_depth / trials);
  const double noise_lat = std::sqrt(sn_lat / (2.0 * trials * frames)), noise_depth = std::sqrt(sn_depth / (1.0 * trials * frames));
  // Sample sd of N(0, s) over n draws has a relative sd of about 1/sqrt(2n): 5 sd bounds.
  EXPECT_NEAR(bias_lat, 0.3e-3, 0.3e-3 * 5 / std::sqrt(2.0 * 2 * trials));
  EXPECT_NEAR(bias_depth, 0.9e-3, 0.9e-3 * 5 / std::sqrt(2.0 * trials));
  EXPECT_NEAR(noise_lat, 0.1e-3, 0.1e-3 * 0.05);
  EXPECT_NEAR(noise_depth, 0.4e-3, 0.4e-3 * 0.05);
  EXPECT_GT(bias_depth, 2 * bias_lat) << "depth is seen worse than lateral position";
}

// A rotation about the tool axis is seen as the corners' motion: bias and noise in angle are
// the lateral ones over the corner radius; a round part shows none.
TEST(Perception, ARotationIsSeenAsItsCornersWithTheLateralErrorThere) {
  Participant p;
  p.lateral_bias_m = 0.3e-3;
  p.lateral_noise_m = 0.1e-3;
  p.reaction_delay_s = 0.0;
  const double radius = 0.02;
  Perception per(p, 11, radius);
  double sb = 0, sn = 0;
  const int trials = 2000, frames = 20;
  for (int k = 0; k < trials; ++k) {
    per.reset();
    double first = 0;
    for (int f = 0; f < frames; ++f) {
      const Percept& s = per.update(f / 30.0 + 1e-6, Eigen::Vector3d::Zero(), Eigen::Vector2d::Zero(), 0.05);
      if (f == 0) first = s.yaw - 0.05;
      sn += (s.yaw - 0.05 - first) * (s.yaw - 0.05 - first);
    }
    sb += first * first;
  }
  // The first frame's error is bias + noise; frame-to-frame differences carry the noise twice.
  const double sd_first = std::sqrt(sb / trials), sd_diff = std::sqrt(sn / (trials * (frames - 1.0)));
  const double bias = 0.3e-3 / radius, noise = 0.1e-3 / radius;
  EXPECT_NEAR(sd_first, std::hypot(bias, noise), 0.1 * bias);
  EXPECT_NEAR(sd_diff, std::sqrt(2.0) * noise, 0.1 * noise);
  Perception round(p, 11);
  EXPECT_EQ(round.update(0.0, Eigen::Vector3d::Zero(), Eigen::Vector2d::Zero(), 0.05).yaw, 0.0);
}

TEST(Perception, SeesTheSceneAsItWasOneReactionDelayAgoAtTheCameraRate) {
  Participant p;
  p.lateral_bias_m = p.depth_bias_m = p.lateral_noise_m = p.depth_noise_m = 0.0;
  p.tilt_perception_rad = 0.0;
  p.reaction_delay_s = 0.25;
  p.camera_rate_hz = 30.0;
  Perception per(p, 1);
  // The peg moves at 10 mm/s along x.
  for (int k = 0; k <= 2000; ++k) {
    const double t = k * 1e-3;
    const Percept& s = per.update(t, Eigen::Vector3d(0.01 * t, 0, 0), Eigen::Vector2d::Zero());
    if (t < 0.25) {
      EXPECT_FALSE(s.valid) << t;
      continue;
    }
    ASSERT_TRUE(s.valid);
    const double age = t - s.captured_at;
    EXPECT_GE(age, 0.25 - 1e-9);
    EXPECT_LE(age, 0.25 + 1.0 / 30.0 + 1e-3);
    EXPECT_NEAR(s.offset_H.x(), 0.01 * s.captured_at, 1e-12);
  }
}

TEST(Levels, ParticipantsDifferAndExpertsSeeAndHoldBetterOnAverage) {
  double nov = 0, exp = 0, nov_tilt = 0, exp_tilt = 0;
  for (uint32_t i = 0; i < 200; ++i) {
    const auto a = sample_participant(Level::novice, i, 3), b = sample_participant(Level::expert, i, 3);
    nov += a.lateral_bias_m;
    exp += b.lateral_bias_m;
    nov_tilt += a.orientation_error_rad;
    exp_tilt += b.orientation_error_rad;
  }
  EXPECT_GT(nov, 1.5 * exp);
  EXPECT_GT(nov_tilt, 1.5 * exp_tilt);
  const auto p0 = sample_participant(Level::expert, 0, 3), p1 = sample_participant(Level::expert, 1, 3);
  EXPECT_NE(p0.lateral_bias_m, p1.lateral_bias_m) << "participants, not clones";
  EXPECT_EQ(p0.lateral_bias_m, sample_participant(Level::expert, 0, 3).lateral_bias_m) << "seeded";
}

}  // namespace
