#include "sa/teleop/tdpa.hpp"

#include <algorithm>
#include <cmath>

namespace sa::teleop {

Vector7 LeaderPassivity::step(const Vector7& tau_fb, const Vector7& dq_l, const Vector7& E_in_remote,
                              double T) noexcept {
  Vector7 tau = tau_fb;
  for (int j = 0; j < 7; ++j) {
    double alpha = 0.0;
    const double v = dq_l[j];
    const double p_out = tau[j] * v;  // power the channel delivers to the leader
    if (c_.enabled && p_out > 0.0) {
      const double available = E_in_remote[j] - s_.E_out[j];
      if (T * p_out > available && std::abs(v) > c_.velocity_epsilon) {
        alpha = std::clamp((T * p_out - std::max(available, 0.0)) / (T * v * v), 0.0, c_.max_alpha);
        tau[j] -= alpha * v;
        s_.dissipated[j] += T * alpha * v * v;
      }
    }
    const double P = -tau[j] * v;  // into the channel
    if (P > 0) {
      s_.E_in[j] += T * P;
    } else {
      s_.E_out[j] += -T * P;
    }
    s_.W[j] = E_in_remote[j] - s_.E_out[j];
    s_.correction[j] = alpha;
  }
  return tau;
}

Vector7 FollowerPassivity::step(const Vector7& dq_d, const Vector7& tau_f, const Vector7& E_in_remote,
                                double T) noexcept {
  Vector7 v = dq_d;
  for (int j = 0; j < 7; ++j) {
    // Bleed the admittance offset back toward the leader's position; the passivity
    // check below covers the bleed too, so it only happens with energy to spare.
    if (c_.enabled) v[j] -= c_.drift_bleed_rate * offset_[j];
    double beta = 0.0;
    const double f = tau_f[j];
    const double p_out = -f * v[j];  // power the channel delivers to the follower side
    const double available = E_in_remote[j] - s_.E_out[j];
    if (c_.enabled && p_out > 0.0 && T * p_out > available && std::abs(f) > c_.force_epsilon) {
      beta = std::clamp((T * p_out - std::max(available, 0.0)) / (T * f * f), 0.0, c_.max_beta);
      v[j] += beta * f;
      s_.dissipated[j] += T * beta * f * f;
    }
    offset_[j] += (v[j] - dq_d[j]) * T;
    const double P = f * v[j];
    if (P > 0) {
      s_.E_in[j] += T * P;
    } else {
      s_.E_out[j] += -T * P;
    }
    s_.W[j] = E_in_remote[j] - s_.E_out[j];
    s_.correction[j] = beta;
  }
  return v;
}

}  // namespace sa::teleop
