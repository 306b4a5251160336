#pragma once
// What the simulated operator sees of the follower scene through the two cameras: the
// peg tip position, tilt and (for a part that is not round) its rotation about the hole
// axis relative to the hole, sampled at the camera rate, seen
// after the visual reaction delay, with a per-trial bias (calibration of one's eye to
// the views) and per-frame noise; the depth along the hole axis is worse than the
// lateral position (two oblique stereo views). The model only ever sees what passes
// through here.
#include <array>
#include <random>

#include <Eigen/Core>

#include "sa/operator/levels.hpp"

namespace sa::operator_model {

struct Percept {
  bool valid = false;
  Eigen::Vector3d offset_H = Eigen::Vector3d::Zero();  // peg tip in the hole frame, m (z > 0: above the mouth)
  Eigen::Vector2d tilt = Eigen::Vector2d::Zero();      // peg axis tilt about x_H, y_H, rad
  double yaw = 0.0;  // rad about z_H, to the nearest orientation the hole accepts (0: round part)
  double captured_at = 0.0;                            // s, when the seen frame was taken
};

class Perception {
 public:
  // `corner_radius_m` > 0: the peg is not round, so its rotation about the hole axis is seen,
  // as the motion of its corners at that radius, with the lateral bias and noise there.
  Perception(const Participant& p, uint64_t seed, double corner_radius_m = 0.0);
  // Draws this trial's biases.
  void reset();
  // Feed the truth at time t (every control tick); returns the current percept.
  const Percept& update(double t, const Eigen::Vector3d& tip_H, const Eigen::Vector2d& tilt, double yaw = 0.0) noexcept;
  const Percept& current() const noexcept { return seen_; }
  const Eigen::Vector3d& bias() const noexcept { return bias_; }

 private:
  static constexpr int kFrames = 128;  // > 4 s at 30 fps: longer than any reaction delay
  struct Frame {
    double t = -1.0;
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
    Eigen::Vector2d tilt = Eigen::Vector2d::Zero();
    double yaw = 0.0;
  };
  Participant p_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> n01_{0.0, 1.0};
  Eigen::Vector3d bias_ = Eigen::Vector3d::Zero();
  Eigen::Vector2d tilt_bias_ = Eigen::Vector2d::Zero();
  double corner_radius_ = 0.0;
  double yaw_bias_ = 0.0;
  std::array<Frame, kFrames> frames_{};
  int head_ = 0;
  double next_frame_t_ = 0.0;
  Percept seen_;
};

}  // namespace sa::operator_model
