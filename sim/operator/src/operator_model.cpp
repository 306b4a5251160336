#include "sa/operator/operator_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sa::operator_model {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kHover = 0.008;          // m above the mouth to line up before descending
constexpr double kDescendSpeed = 0.010;   // m/s, down to kSlowBelow above the surface
constexpr double kSlowBelow = 0.003;      // m: the final descent is slow from here
constexpr double kFinalSpeed = 0.003;     // m/s near contact (people: 2-5 mm/s, docs/operator_model.md)
// What a person can see in the views: one pixel at the hole is about 0.58 mm (f = 600 px at
// 0.35 m, the cameras of deployment/sim_trial.yaml); smaller seen offsets are not corrected.
constexpr double kPixel = 0.58e-3;
constexpr double kStillSpeed = 0.002;     // m/s: the seen peg counts as still below this ...
constexpr double kStillFor = 0.3;         // s: ... for this long before the descent starts
constexpr double kSpeedBaseline = 0.3;    // s between the frames the seen speed is taken from
constexpr double kSeenInBore = 1.0e-3;    // m of seen depth: the peg is in, stop steering it
constexpr double kContactFelt = 1.5;      // N pressing that counts as "I touched something"
constexpr double kProgress = 0.3e-3;      // m of (filtered) seen depth gain that counts as progress
constexpr double kDepthFilterS = 0.3;     // s, the eye's smoothing of the seen depth
constexpr double kSearchTime = 2.5;       // s of circling
constexpr double kSearchForce = 2.0;      // N, light contact while feeling for the edge (1-3 N)
constexpr double kSearchSigmas = 2.5;     // search radius in sd of the level's lateral bias
constexpr double kBackOff = 1.5e-3;       // m, lift before straightening (1-2 mm)
constexpr double kRealignTime = 0.8;      // s of backing off, straightening and re-entering
constexpr double kReinsertGain = 0.8;     // re-insert with less force after a realign
constexpr double kWiggleTime = 2.0;       // s of rocking
// Reaching: minimum-jerk submovements (Flash & Hogan 1985), each as long as Fitts' law says
// for its distance over the target's size, T = a + b log2(D / W + 1) (Shannon form,
// MacKenzie 1992; a, b of hand aiming), and no faster than the level's move speed allows
// (peak speed 1.875 D / T); after each, a look (the reaction delay) decides the next.
constexpr double kFittsA = 0.10;          // s
constexpr double kFittsB = 0.15;          // s/bit
constexpr double kHoverBox = 2.0e-3;      // m, W: the size of the point above the hole aimed at
constexpr double kFineReach = 5.0e-3;     // m: closer than this, corrections are continuous
constexpr double kHoverMax = 1.5;         // s of trying to get the view still
constexpr double kLinedUp = 1.0e-3;       // m, lateral: centred as far as two pixels of the views tell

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
  filtered_depth_ = -1.0;
  still_since_ = -1.0;
  sub_active_ = false;
  sub_end_ = -1.0;
  fine_since_ = -1.0;
  for (auto& f : seen_hist_) f = SeenFrame{};
  hist_head_ = 0;
  last_seen_at_ = -1.0;
  seen_speed_ = 1e9;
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

// What one step knows of this instant, shared by the strategy's steps.
struct OperatorModel::Tick {
  const OperatorInput& in;
  double dt, t;
  Eigen::Vector3d x_L;  // the grip (leader EE) position in H
  double seen_depth;    // -1 when nothing is seen
  double felt_push;     // N the hand presses down with to hold its intended position
  double force;         // N the hand intends to press with
  bool seen_in_bore;
};

void OperatorModel::step(const OperatorInput& in, double dt, OperatorOutput& out) noexcept {
  const double t = in.t;
  const Eigen::Vector3d x_L = in.H_T_L.translation();
  const double seen_depth = in.seen.valid ? -seen_height(in) : -1.0;
  update_motor_noise(dt);

  // The felt force: what the hand has to exert to hold its intended position.
  const Eigen::Vector3d f_hand = p_.hand_stiffness * (x_h_ - x_L) - p_.hand_damping * in.v_L.head<3>();
  const double felt_push = -f_hand.z();  // pressing down, N
  const double force = p_.push_force_n * push_gain_ * std::max(0.2, 1.0 + force_noise_);
  update_seen(in, dt, seen_depth);
  const bool seen_in_bore = in.seen.valid && seen_depth > kSeenInBore;
  const Tick k{in, dt, t, x_L, seen_depth, felt_push, force, seen_in_bore};

  Vector6 extra = Vector6::Zero();
  switch (activity_) {
    case Activity::approach: step_approach(k); break;
    case Activity::descend: step_descend(k); break;
    case Activity::press:
    case Activity::harder: step_press(k); break;
    case Activity::search: step_search(k); break;
    case Activity::realign: step_realign(k); break;
    case Activity::wiggle: step_wiggle(k, extra); break;
  }
  hand_wrench(k, extra, out);
}

// Slow motor noise: orientation holding error and force regulation error (OU processes).
void OperatorModel::update_motor_noise(double dt) noexcept {
  const double a_or = std::exp(-dt / p_.orientation_tau_s);
  orient_err_ = a_or * orient_err_ + p_.orientation_error_rad * std::sqrt(1 - a_or * a_or) *
                                         Eigen::Vector2d(n01_(rng_), n01_(rng_));
  const double a_f = std::exp(-dt / 0.5);
  force_noise_ = a_f * force_noise_ + p_.push_force_cv * std::sqrt(1 - a_f * a_f) * n01_(rng_);
}

// Progress is judged on the seen depth smoothed over a few frames, not on single frames.
void OperatorModel::update_seen(const OperatorInput& in, double dt, double seen_depth) noexcept {
  if (in.seen.valid) {
    const double a = std::min(1.0, dt / kDepthFilterS);
    filtered_depth_ = filtered_depth_ < -0.5 ? seen_depth : filtered_depth_ + a * (seen_depth - filtered_depth_);
    if (in.seen.captured_at > last_seen_at_) {
      // The seen peg's speed over the last kSpeedBaseline s of frames: over one frame the
      // per-frame noise alone would read as several mm/s.
      seen_hist_[hist_head_] = {in.seen.captured_at, in.seen.offset_H};
      hist_head_ = (hist_head_ + 1) % kSeenHistory;
      last_seen_at_ = in.seen.captured_at;
      seen_speed_ = 1e9;
      for (int k = 1; k < kSeenHistory; ++k) {
        const SeenFrame& old = seen_hist_[(hist_head_ - 1 - k + kSeenHistory) % kSeenHistory];
        if (old.t < 0) break;
        if (in.seen.captured_at - old.t >= kSpeedBaseline) {
          seen_speed_ = (in.seen.offset_H - old.offset).norm() / (in.seen.captured_at - old.t);
          break;
        }
      }
    }
  }
  if (filtered_depth_ > best_depth_ + kProgress) {
    best_depth_ = filtered_depth_;
    last_progress_t_ = in.t;
  }
}

// Lateral visual servo with a deadband of what can be seen (about a pixel).
void OperatorModel::servo_lateral(const Tick& k, const Eigen::Vector2d& goal_xy, double gain_scale) noexcept {
  if (!k.in.seen.valid) return;
  const Eigen::Vector2d err = goal_xy - k.in.seen.offset_H.head<2>();
  if (err.norm() < kPixel) return;
  Eigen::Vector2d v = p_.visual_gain * gain_scale * err;
  const double n = v.norm();
  if (n > p_.move_speed) v *= p_.move_speed / n;
  x_h_.head<2>() += v * k.dt;
}

// The hand's height goes toward a target no faster than the descent speed.
void OperatorModel::move_z(const Tick& k, double target) noexcept {
  x_h_.z() += std::clamp(target - x_h_.z(), -kDescendSpeed * k.dt, kDescendSpeed * k.dt);
}

// Pressing with an intended force: regulated by feel when the leader renders the contact;
// without feel, by sight: the hand aims a margin below where the peg is seen, so the aim
// follows the peg down (the margin scales with the intended force).
void OperatorModel::press_with(const Tick& k, double force) noexcept {
  double target;
  if (k.in.feels_force) {
    target = k.x_L.z() - force / p_.hand_stiffness;
  } else {
    target = (k.in.seen.valid ? seen_height(k.in) : k.x_L.z()) - p_.unilateral_press_m * force / p_.push_force_n;
  }
  move_z(k, target);
}

// Once the peg is seen in the bore the hand stops steering it sideways: the grip relaxes
// laterally and follows the leader (no preload from a biased view).
void OperatorModel::relax_lateral(const Tick& k) noexcept {
  x_h_.head<2>() += (k.x_L.head<2>() - x_h_.head<2>()) * std::min(1.0, 5.0 * k.dt);
}

void OperatorModel::step_approach(const Tick& k) noexcept {
  const OperatorInput& in = k.in;
  const double t = k.t;
  if (sub_active_) {
    // Follow the planned submovement; the eye only judges its end.
    const double tau = std::clamp((t - sub_t0_) / sub_T_, 0.0, 1.0);
    const double shape = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
    x_h_ = sub_from_ + shape * (sub_to_ - sub_from_);
    if (tau >= 1.0) {
      sub_active_ = false;
      sub_end_ = t;
    }
    return;
  }
  // Look: the view shows the end of the last move after the reaction delay.
  if (!in.seen.valid || in.seen.captured_at < sub_end_) return;
  const Eigen::Vector3d err = Eigen::Vector3d(0, 0, kHover) - in.seen.offset_H;
  const bool lined_up = err.head<2>().norm() < kLinedUp && std::abs(err.z()) < kHoverBox;
  if (err.norm() > kFineReach) {
    // A reach: the next submovement moves the hand by the seen error (joint-mapped
    // teleoperation moves the peg as the hand).
    still_since_ = -1.0;
    const double d = err.norm();
    sub_T_ = std::max(kFittsA + kFittsB * std::log2(d / kHoverBox + 1.0), 1.875 * d / p_.move_speed);
    sub_from_ = x_h_;
    sub_to_ = x_h_ + err;
    sub_t0_ = t;
    sub_active_ = true;
    fine_since_ = -1.0;
    return;
  }
  // Close to the target: continuous slow corrections of what can be seen (the last
  // millimetres are homed in on, not jumped), then hover until the view is still.
  Eigen::Vector3d v = 0.5 * p_.visual_gain * err;
  if (err.head<2>().norm() < kPixel) v.head<2>().setZero();
  if (std::abs(err.z()) < 0.5 * kHoverBox) v.z() = 0.0;
  x_h_ += v * k.dt;
  // Hover until the view is still; a person who cannot get it still (their own tilt and
  // tremor keep the peg moving) goes down anyway once lined up after kHoverMax.
  if (fine_since_ < 0) fine_since_ = t;
  if (lined_up && seen_speed_ < kStillSpeed) {
    if (still_since_ < 0) still_since_ = t;
    if (t - still_since_ >= kStillFor) enter(Activity::descend, t);
  } else {
    still_since_ = -1.0;
    if (lined_up && t - fine_since_ > kHoverMax) enter(Activity::descend, t);
  }
}

void OperatorModel::step_descend(const Tick& k) noexcept {
  const OperatorInput& in = k.in;
  const double t = k.t;
  servo_lateral(k, Eigen::Vector2d::Zero(), 1.0);
  x_h_.z() -= (in.seen.valid && seen_height(in) > kSlowBelow ? kDescendSpeed : kFinalSpeed) * k.dt;
  const bool felt = in.feels_force && k.felt_push > kContactFelt;
  // Without feel: the peg is seen at the surface, or seen to stop going down while the
  // hand keeps descending (the depth estimate may be biased).
  if (in.seen.valid && seen_height(in) < stall_height_ - 0.5e-3) {
    stall_height_ = seen_height(in);
    stall_since_ = t;
  }
  const bool stalled = t - stall_since_ > 0.4 && t - entered_at_ > 0.6;
  const bool seen_contact = !in.feels_force && in.seen.valid && (seen_height(in) < 0.3e-3 || stalled);
  if (felt || seen_contact) {
    contact_grip_z_ = k.x_L.z();
    best_depth_ = k.seen_depth;
    enter(Activity::press, t);
  }
}

// press and harder: press on; without progress for patience_s, react.
void OperatorModel::step_press(const Tick& k) noexcept {
  if (k.seen_in_bore) {
    relax_lateral(k);
  } else {
    servo_lateral(k, Eigen::Vector2d::Zero(), 0.3);
  }
  press_with(k, k.force);
  if (!(k.t - last_progress_t_ > p_.patience_s)) return;
  ++reactions_;
  if (!k.seen_in_bore) {
    // Not in: search around where the hole is believed to be, in the hand's own
    // coordinates (where the peg would be seen centred).
    search_center_ = k.x_L.head<2>();
    if (k.in.seen.valid) search_center_ -= k.in.seen.offset_H.head<2>();
    enter(Activity::search, k.t);
  } else if (reactions_ % 3 == 1) {
    enter(Activity::realign, k.t);
  } else if (reactions_ % 3 == 2) {
    enter(Activity::wiggle, k.t);
  } else {
    push_gain_ = std::min(push_gain_ + 0.3, 2.0);
    enter(Activity::harder, k.t);
  }
}

// A spiral around the believed centre, out to a few sd of one's own visual bias,
// pressing lightly so the peg slides and drops into the edge when it passes it.
void OperatorModel::step_search(const Tick& k) noexcept {
  const double s = k.t - entered_at_;
  const double r = std::max(kPixel, kSearchSigmas * p_.lateral_bias_m) * std::min(1.0, s / kSearchTime);
  const double w = 2 * kPi * 0.8;
  const Eigen::Vector2d goal = search_center_ + r * Eigen::Vector2d(std::cos(w * s), std::sin(w * s));
  x_h_.head<2>() += (goal - x_h_.head<2>()) * std::min(1.0, 10.0 * k.dt);
  press_with(k, std::min(kSearchForce, k.force));
  if (k.seen_in_bore || s > kSearchTime) enter(Activity::press, k.t);
}

// Back off 1-2 mm, straighten by what is seen of the tilt, then go in again with less force.
void OperatorModel::step_realign(const Tick& k) noexcept {
  const double s = k.t - entered_at_;
  if (s < k.dt * 1.5) {
    realign_z_ = k.x_L.z() + kBackOff;
    orient_fix_ -= p_.realign_gain * k.in.seen.tilt;
    orient_err_ *= (1.0 - p_.realign_gain);
    push_gain_ = std::max(0.5, push_gain_ * kReinsertGain);
  }
  relax_lateral(k);
  if (s < 0.5 * kRealignTime) {
    move_z(k, realign_z_);
  } else {
    press_with(k, k.force);
  }
  if (s > kRealignTime) enter(Activity::press, k.t);
}

void OperatorModel::step_wiggle(const Tick& k, Vector6& extra) noexcept {
  const double s = k.t - entered_at_;
  const double w = 2 * kPi * 1.5;
  extra[3] = p_.hand_wiggle_nm * std::sin(w * s);
  extra[4] = p_.hand_wiggle_nm * std::sin(1.3 * w * s + 1.0);
  relax_lateral(k);
  press_with(k, k.force);
  if (s > kWiggleTime) enter(Activity::press, k.t);
}

// Hand impedance about the intended pose, with tremor, plus `extra` (the wiggle).
void OperatorModel::hand_wrench(const Tick& k, const Vector6& extra, OperatorOutput& out) const noexcept {
  const OperatorInput& in = k.in;
  const double t = k.t;
  // Tremor: band-limited around the participant's frequency, per axis.
  Eigen::Vector3d tremor = Eigen::Vector3d::Zero();
  for (int axis = 0; axis < 3; ++axis) {
    for (int j = 0; j < 3; ++j) {
      const double f = p_.tremor_freq_hz + (j - 1) * 0.8;
      tremor[axis] += p_.tremor_amplitude_m / std::sqrt(1.5) * std::sin(2 * kPi * f * t + tremor_phase_[axis * 3 + j]);
    }
  }
  const Eigen::Vector3d f = p_.hand_stiffness * (x_h_ + tremor - k.x_L) - p_.hand_damping * in.v_L.head<3>();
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
