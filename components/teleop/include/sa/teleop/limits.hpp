#pragma once
// Command limiting and input validation shared by the controllers (SPEC §8).
#include <cstdint>

#include "sa/robot_model/robot_description.hpp"

namespace sa::teleop {

using robot_model::JointLimits;
using robot_model::Vector7;

// Saturates torques to +-tau_max and their change to dtau_max * dt per step.
class TorqueLimiter {
 public:
  explicit TorqueLimiter(const JointLimits& limits) : limits_(limits) {}
  void reset(const Vector7& tau_now) noexcept {
    last_ = tau_now;
    primed_ = true;
  }
  // Returns the limited command; `saturated` tells whether any joint was clipped.
  Vector7 apply(const Vector7& tau, double dt, bool& saturated) noexcept;
  uint64_t saturations() const noexcept { return saturations_; }

 private:
  JointLimits limits_;
  Vector7 last_ = Vector7::Zero();
  bool primed_ = false;
  uint64_t saturations_ = 0;
};

enum class InputVerdict { ok, not_finite, out_of_range };

// A joint-space setpoint is acceptable if finite, within [q_min - margin, q_max + margin]
// and |dq| <= dq_scale * dq_max.
InputVerdict check_joint_input(const Vector7& q, const Vector7& dq, const JointLimits& limits,
                               double q_margin = 0.05, double dq_scale = 1.5) noexcept;

bool all_finite(const double* v, int n) noexcept;

// First-order low-pass y += a (x - y), a = dt / (dt + 1 / (2 pi fc)); fc <= 0 passes through.
template <int N>
class LowPass {
 public:
  using Vec = Eigen::Matrix<double, N, 1>;
  void configure(double cutoff_hz) noexcept { fc_ = cutoff_hz; }
  void reset(const Vec& x) noexcept {
    y_ = x;
    primed_ = true;
  }
  const Vec& apply(const Vec& x, double dt) noexcept {
    if (!primed_ || fc_ <= 0.0) {
      y_ = x;
      primed_ = true;
      return y_;
    }
    const double a = dt / (dt + 1.0 / (2.0 * 3.14159265358979323846 * fc_));
    y_ += a * (x - y_);
    return y_;
  }
  const Vec& value() const noexcept { return y_; }

 private:
  double fc_ = 0.0;
  Vec y_ = Vec::Zero();
  bool primed_ = false;
};

}  // namespace sa::teleop
