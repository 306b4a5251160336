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
constexpr double kResistFelt = 0.3;       // N: or this much, with the grip held still ...
constexpr double kStillGrip = 1.0e-3;     // m/s: ... slower than this ...
constexpr double kResistFor = 0.3;        // s: ... for this long
constexpr double kProgress = 0.3e-3;      // m of (filtered) seen depth gain that counts as progress
constexpr double kDepthFilterS = 0.3;     // s, the eye's smoothing of the seen depth
constexpr double kSearchTime = 2.5;       // s of circling
constexpr double kSearchForce = 2.0;      // N, light contact while feeling for the edge (1-3 N)
constexpr double kSearchSigmas = 2.5;     // search radius in sd of the level's lateral bias
constexpr double kSearchGain = 10.0;      // 1/s: how fast the hand takes up the grip's lag on a search path
constexpr double kSearchLateral = 3.0;    // N: the most it pushes sideways while searching
constexpr double kBackOff = 1.5e-3;       // m, lift before straightening (1-2 mm)
constexpr double kLiftTime = 0.4;         // s of backing off before looking at the tilt
constexpr double kReinsertTime = 0.4;     // s of re-entering after straightening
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
constexpr double kSettled = 0.010;        // m/s: the seen peg has stopped moving (for judging a move) ...
constexpr double kSettleMax = 1.0;        // s: ... or waited this long after the move
// Finding the hole by feel and sight: a drop of the grip (felt) or of the seen peg of about a
// pixel during a search means the tip has found the edge; tilt and slide tilts the peg a few
// degrees toward the believed centre and slides across it slowly.
constexpr double kCatchDrop = 0.5e-3;     // m
constexpr double kSlideTilt = 0.05;       // rad (about 3 deg)
constexpr double kSlideSpeed = 0.002;     // m/s
constexpr double kTiltRamp = 0.4;         // s to tilt before sliding, and to straighten after
constexpr double kSlideReach = 1.0e-3;    // m: slide at least this far past the believed centre
// The reflex (long-latency stretch response, 50-100 ms): a felt push well above the intended
// one, or the grip giving way fast, eases the push off.
constexpr double kSpikeRatio = 2.0;       // felt push over intended that counts as a spike
constexpr double kSpikeMin = 6.0;         // N: and at least this much
constexpr double kGiveSpeed = 0.015;      // m/s of the grip dropping that counts as a give
constexpr double kGiveKeep = 0.25;        // of the intended push kept through a give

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
    case Activity::slide: return "tilt_slide";
    case Activity::realign: return "realign";
    case Activity::wiggle: return "wiggle";
    case Activity::harder: return "push_harder";
  }
  return "?";
}

OperatorModel::OperatorModel(const Participant& p, uint64_t seed, double peg_corner_radius_m)
    : p_(p), rng_(seed), yaw_deadband_(kPixel / std::max(peg_corner_radius_m, 1e-3)) {}

double OperatorModel::grip_yaw(const Eigen::Isometry3d& H_T_L) noexcept {
  const Eigen::Vector3d x = H_T_L.linear().col(0);
  return std::atan2(x.y(), x.x());
}

void OperatorModel::reset(const Eigen::Isometry3d& H_T_L) {
  x_h_ = H_T_L.translation();
  yaw_h_ = grip_yaw(H_T_L);
  orient_err_ = Eigen::Vector2d(p_.orientation_error_rad * n01_(rng_), p_.orientation_error_rad * n01_(rng_));
  orient_fix_.setZero();
  slide_tilt_.setZero();
  feels_contact_ = false;
  resisted_since_ = -1.0;
  aim_seen_xy_.setZero();
  searches_ = 0;
  reflexes_ = 0;
  caught_at_ = -1.0;
  slide_t0_ = -1.0;
  for (auto& f : felt_hist_) f = Felt{};
  felt_head_ = 0;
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

  // The felt force: what the hand has to exert to hold its intended position (it cannot
  // exert more than its maximum).
  const Eigen::Vector3d f_hand = hand_force(in, Eigen::Vector3d::Zero());
  const double felt_push = -f_hand.z();  // pressing down, N
  const double force = std::min(p_.push_force_n * push_gain_ * std::max(0.2, 1.0 + force_noise_), p_.max_hand_force_n);
  update_seen(in, dt, seen_depth);
  felt_hist_[felt_head_] = {t, felt_push, in.v_L.z()};
  felt_head_ = (felt_head_ + 1) % kFeltHistory;
  // Force feedback is learnt, not told: near the surface, feeling it push back (a felt push,
  // or a lighter one that holds the grip still: without force feedback the grip goes where
  // the hand aims and the push fades).
  // The lighter push must hold for kResistFor: a by-sight aim that jumps with each noisy frame
  // gives short pushes a free leader follows within tens of ms.
  if (felt_push > kResistFelt && in.v_L.head<3>().norm() < kStillGrip) {
    if (resisted_since_ < 0) resisted_since_ = t;
  } else {
    resisted_since_ = -1.0;
  }
  const bool resisted = felt_push > kContactFelt || (resisted_since_ >= 0 && t - resisted_since_ >= kResistFor);
  if (activity_ != Activity::approach && resisted && (!in.seen.valid || seen_height(in) < kSlowBelow)) {
    feels_contact_ = true;
  }
  // In the bore as far as the eye can tell: below the mouth and lined up with the hole (a peg
  // seen millimetres beside it is not in, whatever a biased depth says).
  const bool seen_in_bore = in.seen.valid && seen_depth > kSeenInBore &&
                            (in.seen.offset_H.head<2>() - aim_seen_xy_).norm() < kLinedUp;
  const Tick k{in, dt, t, x_L, seen_depth, felt_push, force, seen_in_bore};

  if (activity_ != Activity::approach && activity_ != Activity::descend) relax_yaw(k);
  Vector6 extra = Vector6::Zero();
  switch (activity_) {
    case Activity::approach: step_approach(k); break;
    case Activity::descend: step_descend(k); break;
    case Activity::press:
    case Activity::harder: step_press(k); break;
    case Activity::search: step_search(k); break;
    case Activity::slide: step_slide(k); break;
    case Activity::realign: step_realign(k); break;
    case Activity::wiggle: step_wiggle(k, extra); break;
  }
  reflex(k);
  hand_wrench(k, extra, out);
}

// The reflex acts on what was felt one latency ago, on the push the hand holds now.
void OperatorModel::reflex(const Tick& k) noexcept {
  if (activity_ == Activity::approach) return;
  const Felt* d = nullptr;
  for (int i = 1; i < kFeltHistory; ++i) {
    const Felt& f = felt_hist_[(felt_head_ - i + kFeltHistory) % kFeltHistory];
    if (f.t < 0) break;
    if (f.t <= k.t - p_.reflex_latency_s) {
      d = &f;
      break;
    }
  }
  if (d == nullptr) return;
  const bool light = activity_ == Activity::search || activity_ == Activity::slide;
  const double intended = activity_ == Activity::descend ? kContactFelt : light ? std::min(kSearchForce, k.force) : k.force;
  double keep = -1.0;  // the push to ease off to, N
  if (d->push > std::max(kSpikeRatio * intended, kSpikeMin)) keep = intended;
  if (d->vz < -kGiveSpeed && activity_ != Activity::descend) keep = kGiveKeep * intended;
  if (keep < 0) return;
  const double z_keep = k.x_L.z() - keep / p_.hand_stiffness;
  if (x_h_.z() < z_keep) {
    x_h_.z() = z_keep;
    ++reflexes_;
  }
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

// Pressing with an intended force: regulated by feel once the contact has been felt;
// while nothing is felt, by sight: the hand aims a margin below where the peg is seen, so the aim
// follows the peg down (the margin scales with the intended force).
void OperatorModel::press_with(const Tick& k, double force) noexcept {
  double target;
  if (feels_contact_) {
    target = k.x_L.z() - force / p_.hand_stiffness;
  } else {
    target = (k.in.seen.valid ? seen_height(k.in) : k.x_L.z()) - p_.unilateral_press_m * force / p_.push_force_n;
    // Pressing never lifts: a view biased upward would otherwise raise the aim, the peg with it,
    // and the seen peg again (a runaway seen in a shared trial before contact was felt).
    target = std::min(target, k.x_L.z());
  }
  move_z(k, target);
}

// Once the peg is seen in the bore the hand stops steering it sideways: the grip relaxes
// laterally and follows the leader (no preload from a biased view).
void OperatorModel::relax_lateral(const Tick& k) noexcept {
  x_h_.head<2>() += (k.x_L.head<2>() - x_h_.head<2>()) * std::min(1.0, 5.0 * k.dt);
}

// In contact the part is not twisted: the grip relaxes about the tool axis and follows the
// leader (what the follower's contact renders turns it; the rotation is corrected in free
// motion only, before the descent).
void OperatorModel::relax_yaw(const Tick& k) noexcept {
  yaw_h_ += std::remainder(grip_yaw(k.in.H_T_L) - yaw_h_, 2 * kPi) * std::min(1.0, 5.0 * k.dt);
}

// Turning the grip so that the seen peg lines up with the hole (a part that is not round):
// slow continuous corrections of a seen rotation larger than a pixel at the corners.
void OperatorModel::steer_yaw(const Tick& k) noexcept {
  if (!k.in.seen.valid || std::abs(k.in.seen.yaw) < yaw_deadband_) return;
  yaw_h_ -= 0.5 * p_.visual_gain * k.in.seen.yaw * k.dt;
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
  // Look: the view shows the end of the last move after the reaction delay; the next
  // correction is judged on a settled view (intermittent visual control: a correction waits
  // for the seen motion to end, or for kSettleMax), so a peg still swinging from the last
  // move is not chased.
  if (!in.seen.valid || in.seen.captured_at < sub_end_) return;
  const bool settled = seen_speed_ < kSettled || t - sub_end_ > kSettleMax;
  const Eigen::Vector3d err = Eigen::Vector3d(0, 0, kHover) - in.seen.offset_H;
  const bool lined_up = err.head<2>().norm() < kLinedUp && std::abs(err.z()) < kHoverBox;
  const bool turned = std::abs(in.seen.yaw) < 2.0 * yaw_deadband_;
  if (err.norm() > kFineReach) {
    if (!settled) return;
    // A reach: the next submovement moves the hand by the seen error (joint-mapped
    // teleoperation moves the peg as the hand).
    still_since_ = -1.0;
    const double d = err.norm();
    sub_T_ = std::max(kFittsA + kFittsB * std::log2(d / kHoverBox + 1.0), 1.875 * d / p_.move_speed);
    // From where the hand is (proprioception of the grip), not from where it meant to be: a
    // grip held back by the leader's resistance would otherwise wind the lag into every move.
    sub_from_ = x_h_;
    sub_to_ = k.x_L + err;
    sub_t0_ = t;
    sub_active_ = true;
    fine_since_ = -1.0;
    return;
  }
  // Close to the target: continuous slow corrections of what can be seen (the last
  // millimetres are homed in on, not jumped), then hover until the view is still.
  Eigen::Vector3d v = seen_speed_ < kSettled ? Eigen::Vector3d(0.5 * p_.visual_gain * err) : Eigen::Vector3d::Zero();
  if (err.head<2>().norm() < kPixel) v.head<2>().setZero();
  if (std::abs(err.z()) < 0.5 * kHoverBox) v.z() = 0.0;
  x_h_ += v * k.dt;
  steer_yaw(k);
  // Hover until the view is still; a person who cannot get it still (their own tilt and
  // tremor keep the peg moving) goes down anyway once lined up after kHoverMax.
  if (fine_since_ < 0) fine_since_ = t;
  if (lined_up && turned && seen_speed_ < kStillSpeed) {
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
  servo_lateral(k, aim_seen_xy_, 1.0);
  steer_yaw(k);
  x_h_.z() -= (in.seen.valid && seen_height(in) > kSlowBelow ? kDescendSpeed : kFinalSpeed) * k.dt;
  // Contact is felt (the leader pushes back) or seen: the peg at the surface, or seen to stop
  // going down while the hand keeps descending (the depth estimate may be biased).
  if (in.seen.valid && seen_height(in) < stall_height_ - 0.5e-3) {
    stall_height_ = seen_height(in);
    stall_since_ = t;
  }
  const bool stalled = t - stall_since_ > 0.4 && t - entered_at_ > 0.6;
  const bool seen_contact = in.seen.valid && (seen_height(in) < 0.3e-3 || stalled);
  if (feels_contact_ || seen_contact) {
    best_depth_ = k.seen_depth;
    enter(Activity::press, t);
  }
}

// press and harder: press on; without progress for patience_s, react.
void OperatorModel::step_press(const Tick& k) noexcept {
  if (k.seen_in_bore) {
    relax_lateral(k);
  } else {
    servo_lateral(k, aim_seen_xy_, 0.3);
  }
  press_with(k, k.force);
  if (!(k.t - last_progress_t_ > p_.patience_s)) return;
  ++reactions_;
  if (!k.seen_in_bore) {
    begin_search(k);
  } else if (reactions_ % 3 == 1) {
    enter(Activity::realign, k.t);
  } else if (reactions_ % 3 == 2) {
    enter(Activity::wiggle, k.t);
  } else {
    push_gain_ = std::min(push_gain_ + 0.3, 2.0);
    enter(Activity::harder, k.t);
  }
}

// Not in: search around where the hole is believed to be, in the hand's own coordinates
// (where the peg would be seen at the aim); spiral and tilt-and-slide take turns.
void OperatorModel::begin_search(const Tick& k) noexcept {
  search_center_ = k.x_L.head<2>();
  if (k.in.seen.valid) search_center_ -= k.in.seen.offset_H.head<2>() - aim_seen_xy_;
  search_grip_z0_ = k.x_L.z();
  search_depth0_ = filtered_depth_;
  caught_at_ = -1.0;
  slide_t0_ = -1.0;
  ++searches_;
  if (searches_ % 2 == 1) {
    enter(Activity::search, k.t);
    return;
  }
  // Tilt toward the believed centre and slide across it; from right over it, turn the
  // direction a quarter each time.
  const Eigen::Vector2d to_center = search_center_ - k.x_L.head<2>();
  slide_dir_ = to_center.norm() > kPixel ? Eigen::Vector2d(to_center.normalized())
                                         : Eigen::Vector2d(std::cos(0.5 * kPi * searches_), std::sin(0.5 * kPi * searches_));
  enter(Activity::slide, k.t);
}

// The tip found the edge: the grip drops under a regulated push (felt) or the peg is seen
// to drop (sight; smoothed depth, so one noisy frame does not count).
bool OperatorModel::caught(const Tick& k) const noexcept {
  const bool felt_drop = feels_contact_ && k.x_L.z() < search_grip_z0_ - kCatchDrop;
  const bool seen_drop = filtered_depth_ > search_depth0_ + kCatchDrop;
  return felt_drop || seen_drop;
}

// The hole is where the peg caught: aim there from now on (in seen offsets, so the eye's
// bias is what gets corrected).
void OperatorModel::relocalise(const Tick& k) noexcept {
  if (k.in.seen.valid) aim_seen_xy_ = k.in.seen.offset_H.head<2>();
}

// Moving the peg along a search path in light contact: the hand pushes the grip toward the
// path's point until it moves (integrating the grip's own lag, felt in the hand), so friction
// on the surface does not hold it while the intended position circles; the sideways push
// stays light (at most kSearchLateral).
void OperatorModel::steer_grip(const Tick& k, const Eigen::Vector2d& goal) noexcept {
  x_h_.head<2>() += kSearchGain * (goal - k.x_L.head<2>()) * k.dt;
  const Eigen::Vector2d lead = x_h_.head<2>() - k.x_L.head<2>();
  const double max_lead = kSearchLateral / p_.hand_stiffness;
  if (lead.norm() > max_lead) x_h_.head<2>() = k.x_L.head<2>() + lead * (max_lead / lead.norm());
}

// A spiral around the believed centre, out to a few sd of one's own visual bias,
// pressing lightly so the peg slides and drops into the edge when it passes it.
void OperatorModel::step_search(const Tick& k) noexcept {
  const double s = k.t - entered_at_;
  const double r = std::max(kPixel, kSearchSigmas * p_.lateral_bias_m) * std::min(1.0, s / kSearchTime);
  const double w = 2 * kPi * 0.8;
  const Eigen::Vector2d goal = search_center_ + r * Eigen::Vector2d(std::cos(w * s), std::sin(w * s));
  steer_grip(k, goal);
  press_with(k, std::min(kSearchForce, k.force));
  if (caught(k)) {
    relocalise(k);
    enter(Activity::press, k.t);
  } else if (k.seen_in_bore || s > kSearchTime) {
    enter(Activity::press, k.t);
  }
}

// Tilt and slide: tilt the peg so that its edge toward the believed centre is the low one,
// slide across the centre in light contact until that edge drops in (a catch), straighten,
// then press on from there.
void OperatorModel::step_slide(const Tick& k) noexcept {
  const double s = k.t - entered_at_;
  const Eigen::Vector2d tilt_full = kSlideTilt * Eigen::Vector2d(-slide_dir_.y(), slide_dir_.x());
  const double reach = std::max(kSlideReach, kSearchSigmas * p_.lateral_bias_m);
  press_with(k, std::min(kSearchForce, k.force));
  if (caught_at_ < 0 && s < kTiltRamp) {
    slide_tilt_ = tilt_full * (s / kTiltRamp);
    return;
  }
  if (caught_at_ < 0) {
    if (slide_t0_ < 0) {
      // Tilted: the heights a catch is judged against are the tilted peg's.
      slide_t0_ = k.t;
      search_grip_z0_ = k.x_L.z();
      search_depth0_ = filtered_depth_;
    }
    const Eigen::Vector2d from = search_center_ - reach * slide_dir_;
    const double travel = std::min(2.0 * reach, kSlideSpeed * (k.t - slide_t0_));
    const Eigen::Vector2d goal = from + travel * slide_dir_;
    steer_grip(k, goal);
    if (caught(k)) {
      relocalise(k);
      caught_at_ = k.t;
    } else if (travel >= 2.0 * reach) {
      caught_at_ = k.t;  // across without a catch: straighten all the same
    }
    return;
  }
  // Straighten while pressing lightly, the grip relaxed sideways.
  relax_lateral(k);
  const double u = std::clamp((k.t - caught_at_) / kTiltRamp, 0.0, 1.0);
  slide_tilt_ = tilt_full * (1.0 - u);
  if (u >= 1.0) {
    slide_tilt_.setZero();
    enter(Activity::press, k.t);
  }
}

// Back off 1-2 mm, straighten by what is seen of the tilt, then go in again with less force.
void OperatorModel::step_realign(const Tick& k) noexcept {
  const double s = k.t - entered_at_;
  if (s < k.dt * 1.5) {
    // Lift the peg 1-2 mm: by feel the grip is where the peg is; by sight the grip presses a
    // margin below the seen peg, so the lift is from the seen peg (else the peg stays pressed).
    const double from = feels_contact_ || !k.in.seen.valid ? k.x_L.z() : std::max(k.x_L.z(), seen_height(k.in));
    realign_z_ = from + kBackOff;
    straightened_at_ = -1.0;
    push_gain_ = std::max(0.5, push_gain_ * kReinsertGain);
  }
  relax_lateral(k);
  if (straightened_at_ < 0) {
    move_z(k, realign_z_);
    // Straighten by the tilt seen once lifted (a frame taken after the lift, one reaction
    // delay later): the peg then is out of the wedge and the grasp unloaded, so what is seen
    // is the tilt the hand holds, not the jam's.
    if (s > kLiftTime && k.in.seen.valid && k.in.seen.captured_at >= entered_at_ + kLiftTime) {
      orient_fix_ -= p_.realign_gain * k.in.seen.tilt;
      orient_err_ *= (1.0 - p_.realign_gain);
      straightened_at_ = k.t;
    }
    return;
  }
  press_with(k, k.force);
  if (k.t - straightened_at_ > kReinsertTime) enter(Activity::press, k.t);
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

// The intended orientation: the peg down, the held tilt (holding error, realign corrections,
// tilt-and-slide) and the intended yaw about the hole axis.
Eigen::Matrix3d OperatorModel::intended_rotation() const noexcept {
  const Eigen::Vector2d tilt = orient_err_ + orient_fix_ + slide_tilt_;
  return (Eigen::AngleAxisd(tilt.x(), Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(tilt.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(yaw_h_, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// The arm's translational impedance about the intended position, saturated at the
// participant's maximum force.
Eigen::Vector3d OperatorModel::hand_force(const OperatorInput& in, const Eigen::Vector3d& tremor) const noexcept {
  Eigen::Vector3d f = p_.hand_stiffness * (x_h_ + tremor - in.H_T_L.translation()) - p_.hand_damping * in.v_L.head<3>();
  if (f.norm() > p_.max_hand_force_n) f *= p_.max_hand_force_n / f.norm();
  return f;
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
  const Eigen::Vector3d f = hand_force(in, tremor);
  const Eigen::Vector3d e = rotation_vector(intended_rotation() * in.H_T_L.linear().transpose());
  const Eigen::Vector3d m = p_.hand_rot_stiffness * e - p_.hand_rot_damping * in.v_L.tail<3>();
  out.wrench_H << f, m;
  out.wrench_H += extra;
  out.hand_target_H = x_h_;
  out.felt_force_H = f;
  out.activity = activity_;
  out.presses_by_feel = feels_contact_;
}

}  // namespace sa::operator_model
