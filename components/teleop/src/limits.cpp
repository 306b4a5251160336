#include "sa/teleop/limits.hpp"

#include <algorithm>
#include <cmath>

namespace sa::teleop {

Vector7 TorqueLimiter::apply(const Vector7& tau, double dt, bool& saturated) noexcept {
  saturated = false;
  Vector7 out;
  for (int j = 0; j < 7; ++j) {
    double t = std::clamp(tau[j], -limits_.tau_max[j], limits_.tau_max[j]);
    if (primed_) {
      const double step = limits_.dtau_max[j] * dt;
      t = std::clamp(t, last_[j] - step, last_[j] + step);
    }
    if (t != tau[j]) saturated = true;
    out[j] = t;
  }
  if (saturated) ++saturations_;
  last_ = out;
  primed_ = true;
  return out;
}

bool all_finite(const double* v, int n) noexcept {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

InputVerdict check_joint_input(const Vector7& q, const Vector7& dq, const JointLimits& limits, double q_margin,
                               double dq_scale) noexcept {
  if (!all_finite(q.data(), 7) || !all_finite(dq.data(), 7)) return InputVerdict::not_finite;
  for (int j = 0; j < 7; ++j) {
    if (q[j] < limits.q_min[j] - q_margin || q[j] > limits.q_max[j] + q_margin) return InputVerdict::out_of_range;
    if (std::abs(dq[j]) > dq_scale * limits.dq_max[j]) return InputVerdict::out_of_range;
  }
  return InputVerdict::ok;
}

}  // namespace sa::teleop

#include "sa/common/error.hpp"
#include "sa/teleop/link_fault.hpp"

namespace sa::teleop {

void LinkFaultConfig::validate() const {
  if (!(delay_s >= 0 && delay_s <= 1.0)) throw ConfigError("link delay must be in [0, 1000] ms");
  if (!(jitter_s >= 0 && jitter_s <= 1.0)) throw ConfigError("link jitter must be in [0, 1000] ms");
  if (!(loss >= 0 && loss <= 1)) throw ConfigError("link loss must be in [0, 1]");
}

}  // namespace sa::teleop
