#include "sa/operator/perception.hpp"

namespace sa::operator_model {

Perception::Perception(const Participant& p, uint64_t seed, double corner_radius_m)
    : p_(p), rng_(seed), corner_radius_(corner_radius_m) {
  reset();
}

void Perception::reset() {
  bias_ = Eigen::Vector3d(p_.lateral_bias_m * n01_(rng_), p_.lateral_bias_m * n01_(rng_), p_.depth_bias_m * n01_(rng_));
  tilt_bias_ = Eigen::Vector2d(p_.tilt_perception_rad * n01_(rng_), p_.tilt_perception_rad * n01_(rng_));
  // Drawn only for a part with a yaw to see, so round parts keep their random streams.
  yaw_bias_ = corner_radius_ > 0 ? p_.lateral_bias_m / corner_radius_ * n01_(rng_) : 0.0;
  for (auto& f : frames_) f = Frame{};
  head_ = 0;
  next_frame_t_ = 0.0;
  seen_ = Percept{};
}

const Percept& Perception::update(double t, const Eigen::Vector3d& tip_H, const Eigen::Vector2d& tilt,
                                  double yaw) noexcept {
  if (t >= next_frame_t_) {
    // A camera frame: what the eye extracts from it, noise included.
    Frame& f = frames_[static_cast<size_t>(head_)];
    f.t = t;
    f.offset = tip_H + bias_ +
               Eigen::Vector3d(p_.lateral_noise_m * n01_(rng_), p_.lateral_noise_m * n01_(rng_), p_.depth_noise_m * n01_(rng_));
    f.tilt = tilt + tilt_bias_ + 0.3 * p_.tilt_perception_rad * Eigen::Vector2d(n01_(rng_), n01_(rng_));
    f.yaw = corner_radius_ > 0 ? yaw + yaw_bias_ + p_.lateral_noise_m / corner_radius_ * n01_(rng_) : 0.0;
    head_ = (head_ + 1) % kFrames;
    next_frame_t_ = t + 1.0 / p_.camera_rate_hz;
  }
  // The newest frame older than the reaction delay.
  const double horizon = t - p_.reaction_delay_s;
  for (int k = 1; k <= kFrames; ++k) {
    const Frame& f = frames_[static_cast<size_t>((head_ - k + kFrames) % kFrames)];
    if (f.t < 0) break;
    if (f.t <= horizon) {
      seen_.valid = true;
      seen_.offset_H = f.offset;
      seen_.tilt = f.tilt;
      seen_.yaw = f.yaw;
      seen_.captured_at = f.t;
      break;
    }
  }
  return seen_;
}

}  // namespace sa::operator_model
