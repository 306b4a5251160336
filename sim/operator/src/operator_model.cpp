#include "sa/operator/operator_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sa::operator_model {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kHover = 0.008;          // m above the mouth to line up before descending
constexpr double kDescendSpeed = 0.010;   // m/s
constexpr double kContactFelt = 1.5;      // N pressing that counts as "I touched something"
constexpr double kProgress = 0.3e-3;      // m of seen depth gain that counts as progress
constexpr double kSearchTime = 2.5;       // s of circling
constexpr double kRealignTime = 0.6;      // s of backing off and straightening
constexpr double kWiggleTime = 2.0;       // s of rocking

Eigen::Vector3d rotation_vector(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

}  // namespace

const char* to_string(Activity a) {
  switch (a) {
    case Activity::approach: return "approach";
    case Activity::descend: return "descend";
    case Activity::press: return "press";
    case Activity::search: return "search";
    case Activity::realign: return "realign";
    case Activity::wiggle: return "wiggle";
    case Activity::harder: return "push_harder";
  }
  return "?";
}

OperatorModel::OperatorModel(const Participant& p, uint64_t seed) : p_(p), rng_(seed) {}

void OperatorModel::reset(const Eigen::Isometry3d& H_T_L) {
  x_h_ = H_T_L.translation();
  orient_err_ = Eigen::Vector2d(p_.orientation_error_rad * n01_(rng_), p_.orientation_error_rad * n01_(rng_));
  orient_fix_.setZero();
  force_noise_ = 0.0;
  push_gain_ = 1.0;
  reactions_ = 0;
  best_depth_ = -1.0;
  for (auto& ph : tremor_phase_) ph = 2 * kPi * std::uniform_real_distribution<double>(0, 1)(rng_);
  enter(Activity::approach, 0.0);
}

void OperatorModel::enter(Activity a, double t) noexcept {
  activity_ = a;
  entered_at_ = t;
  last_progress_t_ = t;
  stall_height_ = 1e9;
  stall_since_ = t;
}

void OperatorModel::step(const OperatorInput& in, double dt, OperatorOutput& out) noexcept {
  const double t = in.t;
  const Eigen::Vector3d x_L = in.H_T_L.translation();
  const double seen_depth = in.seen.valid ? -seen_height(in) : -1.0;

  // Slow motor noise: orientation holding error and force regulation error (OU processes).
  const double a_or = std::exp(-dt / p_.orientation_tau_s);
  orient_err_ = a_or * orient_err_ + p_.orientation_error_rad * std::sqrt(1 - a_or * a_or) *
                                         Eigen::Vector2d(n01_(rng_), n01_(rng_));
  const double a_f = std::exp(-dt / 0.5);
  force_noise_ = a_f * force_noise_ + p_.push_force_cv * std::sqrt(1 - a_f * a_f) * n01_(rng_);

  // The felt force: what the hand has to exert to hold its intended position.
  const Eigen::Vector3d f_hand = p_.hand_stiffness * (x_h_ - x_L) - p_.hand_damping * in.v_L.head<3>();
  const double felt_push = -f_hand.z();  // pressing down, N

  auto servo_lateral = [&](const Eigen::Vector2d& goal_xy, double gain_scale) {
    if (!in.seen.valid) return;
    Eigen::Vector2d v = p_.visual_gain * gain_scale * (goal_xy - in.seen.offset_H.head<2>());
    const double n = v.norm();
    if (n > p_.move_speed) v *= p_.move_speed / n;
    x_h_.head<2>() += v * dt;
  };
  auto press = [&](double force) {
    if (in.feels_force) {
      // Regulate the felt force: the hand goes as far below the grip as that force needs.
      const double target = x_L.z() - force / p_.hand_stiffness;
      x_h_.z() += std::clamp(target - x_h_.z(), -kDescendSpeed * dt, kDescendSpeed * dt);
    } else {
      // No feel: push the hand to a position past where the contact was seen, scaled
      // with the intended force (pushing harder = going further).
      const double target = contact_grip_z_ - p_.unilateral_press_m * force / p_.push_force_n;
      x_h_.z() += std::clamp(target - x_h_.z(), -kDescendSpeed * dt, kDescendSpeed * dt);
    }
  };
  const double force = p_.push_force_n * push_gain_ * std::max(0.2, 1.0 + force_noise_);

  if (seen_depth > best_depth_ + kProgress) {
    best_depth_ = seen_depth;
    last_progress_t_ = t;
  }

  Vector6 extra = Vector6::Zero();
  switch (activity_) {
    case Activity::approach: {
      if (!in.seen.valid) break;
      const Eigen::Vector3d goal(0, 0, kHover);
      Eigen::Vector3d v = p_.visual_gain * (goal - in.seen.offset_H);
      const double n = v.norm();
      if (n > p_.move_speed) v *= p_.move_speed / n;
      x_h_ += v * dt;
      if ((goal - in.seen.offset_H).head<2>().norm() < 1.0e-3 && std::abs(goal.z() - seen_height(in)) < 2.0e-3) {
        enter(Activity::descend, t);
      }
      break;
    }
    case Activity::descend: {
      servo_lateral(Eigen::Vector2d::Zero(), 1.0);
      x_h_.z() -= kDescendSpeed * dt;
      const bool felt = in.feels_force && felt_push > kContactFelt;
      // Without feel: the peg is seen at the surface, or seen to stop going down while the
      // hand keeps descending (the depth estimate may be biased).
      if (in.seen.valid && seen_height(in) < stall_height_ - 0.5e-3) {
        stall_height_ = seen_height(in);
        stall_since_ = t;
      }
      const bool stalled = t - stall_since_ > 0.4 && t - entered_at_ > 0.6;
      const bool seen_contact = !in.feels_force && in.seen.valid && (seen_height(in) < 0.3e-3 || stalled);
      if (felt || seen_contact) {
        contact_grip_z_ = x_L.z();
        best_depth_ = seen_depth;
        enter(Activity::press, t);
      }
      break;
    }
    case Activity::press:
    case Activity::harder: {
      servo_lateral(Eigen::Vector2d::Zero(), 0.3);
      press(force);
      if (t - last_progress_t_ > p_.patience_s) {
        ++reactions_;
        if (seen_depth < 1.0e-3) {
          search_center_ = x_h_.head<2>();
          enter(Activity::search, t);
        } else if (reactions_ % 3 == 1) {
          enter(Activity::realign, t);
        } else if (reactions_ % 3 == 2) {
          enter(Activity::wiggle, t);
        } else {
          push_gain_ = std::min(push_gain_ + 0.3, 2.0);
          enter(Activity::harder, t);
        }
      }
      break;
    }
    case Activity::search: {
      // Circle around where the hand was, pressing lightly, radius growing to the
      // operator's uncertainty.
      const double s = t - entered_at_;
      const double r = p_.search_radius_m * std::min(1.0, s / kSearchTime);
      const double w = 2 * kPi * 0.8;
      const Eigen::Vector2d goal = search_center_ + r * Eigen::Vector2d(std::cos(w * s), std::sin(w * s));
      x_h_.head<2>() += (goal - x_h_.head<2>()) * std::min(1.0, 10.0 * dt);
      press(0.5 * force);
      if (seen_depth > 1.0e-3) enter(Activity::press, t);
      else if (s > kSearchTime) enter(Activity::press, t);
      break;
    }
    case Activity::realign: {
      const double s = t - entered_at_;
      if (s < dt * 1.5) {
        // Straighten by what is seen of the tilt, and settle the hand's own error.
        orient_fix_ -= p_.realign_gain * in.seen.tilt;
        orient_err_ *= (1.0 - p_.realign_gain);
      }
      press(0.3 * force);
      if (s > kRealignTime) enter(Activity::press, t);
      break;
    }
    case Activity::wiggle: {
      const double s = t - entered_at_;
      const double w = 2 * kPi * 1.5;
      extra[3] = p_.hand_wiggle_nm * std::sin(w * s);
      extra[4] = p_.hand_wiggle_nm * std::sin(1.3 * w * s + 1.0);
      press(force);
      if (s > kWiggleTime) enter(Activity::press, t);
      break;
    }
  }

  // Tremor: band-limited around the participant's frequency, per axis.
  Eigen::Vector3d tremor = Eigen::Vector3d::Zero();
  for (int axis = 0; axis < 3; ++axis) {
    for (int k = 0; k < 3; ++k) {
      const double f = p_.tremor_freq_hz + (k - 1) * 0.8;
      tremor[axis] += p_.tremor_amplitude_m / std::sqrt(1.5) * std::sin(2 * kPi * f * t + tremor_phase_[axis * 3 + k]);
    }
  }

  // Hand impedance about the intended pose.
  const Eigen::Vector3d f = p_.hand_stiffness * (x_h_ + tremor - x_L) - p_.hand_damping * in.v_L.head<3>();
  const Eigen::Vector2d tilt = orient_err_ + orient_fix_;
  const Eigen::Matrix3d R_h = (Eigen::AngleAxisd(tilt.x(), Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(tilt.y(), Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
  // Only the tilt is held by the hand; rotation about the tool axis is left alone.
  Eigen::Vector3d e = rotation_vector(R_h * in.H_T_L.linear().transpose());
  e.z() = 0.0;
  const Eigen::Vector3d m = p_.hand_rot_stiffness * e - p_.hand_rot_damping * in.v_L.tail<3>();
  out.wrench_H << f, m;
  out.wrench_H += extra;
  out.hand_target_H = x_h_;
  out.felt_force_H = f;
  out.activity = activity_;
}

}  // namespace sa::operator_model
