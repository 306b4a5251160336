#pragma once
// The simulated operator's hand and strategy (DDS-free).
//
// The operator grips the leader at its EE. Their arm is an impedance around an intended
// hand pose (x_h, R_h) that the strategy moves:
//   f = K_h (x_h + tremor - x_L) - D_h v_L,   m = K_hr e_R(R_h, R_L) - D_hr w_L + m_wiggle
// so the hand yields to whatever the leader renders. The felt force is the force the
// hand has to exert, f. Everything is expressed in the hole frame H (z_H up, out of the
// hole); the peg points down (-z_H) when aligned.
//
// Strategy (what a person does with the two camera views and the leader in hand):
//   approach  minimum-jerk submovements (Fitts' law durations) to a point above the seen
//             hole, each corrected by a look after it; hover until the view is still
//             (lined up within a pixel, the seen peg not moving)
//   descend   down (10 mm/s, 3 mm/s over the last 3 mm), correcting lateral offsets larger
//             than a pixel, until contact is felt (bilateral/shared) or seen (unilateral)
//   press     press: a regulated force when it can be felt, a margin below the seen peg
//             when it cannot (unilateral: the aim follows the peg down); steer laterally
//             until the peg is seen in the bore, then relax the grip sideways
//   search    on the surface and not entering: a light-contact spiral around the believed
//             hole centre, out to 2.5 sd of one's visual bias
//   realign   inside but stuck: back off 1.5 mm, straighten by what is seen of the tilt,
//             go in again with less force
//   wiggle    inside but stuck again: rock the tool by hand while pushing
//   harder    push harder (bounded)
// Progress is judged on the seen depth smoothed over 0.3 s.
// The trial runner ends the trial (success, 60 s timeout, safety).
#include <array>
#include <random>

#include <Eigen/Geometry>

#include "sa/operator/levels.hpp"
#include "sa/operator/perception.hpp"

namespace sa::operator_model {

using Vector6 = Eigen::Matrix<double, 6, 1>;

enum class Activity { approach, descend, press, search, realign, wiggle, harder };
const char* to_string(Activity a);

struct OperatorInput {
  double t = 0.0;  // s since the trial started
  Eigen::Isometry3d H_T_L = Eigen::Isometry3d::Identity();  // leader EE (the grip) in H
  Vector6 v_L = Vector6::Zero();                             // its velocity (v; w) in H
  Percept seen;
  bool feels_force = true;  // bilateral/shared: force feedback exists
};

struct OperatorOutput {
  Vector6 wrench_H = Vector6::Zero();  // on the leader EE, in H
  Eigen::Vector3d hand_target_H = Eigen::Vector3d::Zero();
  Eigen::Vector3d felt_force_H = Eigen::Vector3d::Zero();
  Activity activity = Activity::approach;
};

class OperatorModel {
 public:
  OperatorModel(const Participant& p, uint64_t seed);
  // Starts a trial from the current grip pose.
  void reset(const Eigen::Isometry3d& H_T_L);
  void step(const OperatorInput& in, double dt, OperatorOutput& out) noexcept;
  Activity activity() const { return activity_; }
  const Participant& participant() const { return p_; }

 private:
  struct Tick;
  void enter(Activity a, double t) noexcept;
  void update_motor_noise(double dt) noexcept;
  void update_seen(const OperatorInput& in, double dt, double seen_depth) noexcept;
  void servo_lateral(const Tick& k, const Eigen::Vector2d& goal_xy, double gain_scale) noexcept;
  void move_z(const Tick& k, double target) noexcept;
  void press_with(const Tick& k, double force) noexcept;
  void relax_lateral(const Tick& k) noexcept;
  void step_approach(const Tick& k) noexcept;
  void step_descend(const Tick& k) noexcept;
  void step_press(const Tick& k) noexcept;
  void step_search(const Tick& k) noexcept;
  void step_realign(const Tick& k) noexcept;
  void step_wiggle(const Tick& k, Vector6& extra) noexcept;
  void hand_wrench(const Tick& k, const Vector6& extra, OperatorOutput& out) const noexcept;
  double seen_height(const OperatorInput& in) const noexcept { return in.seen.offset_H.z(); }

  Participant p_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> n01_{0.0, 1.0};
  Activity activity_ = Activity::approach;
  double entered_at_ = 0.0;
  Eigen::Vector3d x_h_ = Eigen::Vector3d::Zero();   // intended hand position (H)
  Eigen::Vector2d orient_err_ = Eigen::Vector2d::Zero();  // OU orientation-holding error (rx, ry)
  Eigen::Vector2d orient_fix_ = Eigen::Vector2d::Zero();  // corrections from realigning
  double force_noise_ = 0.0;                        // OU force-regulation error (relative)
  double push_gain_ = 1.0;                          // grows when pushing harder
  double contact_grip_z_ = 0.0;                     // grip height when contact was seen/felt
  double best_depth_ = 0.0;                         // deepest filtered seen depth
  double filtered_depth_ = -1.0;                    // seen depth, smoothed
  double still_since_ = -1.0;                       // hovering: since when the view is still
  double last_seen_at_ = -1.0, seen_speed_ = 1e9;   // the seen peg's speed (over frames)
  struct SeenFrame {
    double t = -1.0;
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  };
  static constexpr int kSeenHistory = 16;  // > 0.3 s of frames at 30 fps
  std::array<SeenFrame, kSeenHistory> seen_hist_{};
  int hist_head_ = 0;
  double realign_z_ = 0.0;                          // grip height to back off to
  bool sub_active_ = false;                         // reaching: a submovement under way
  double fine_since_ = -1.0;                        // since when the fine corrections run
  double sub_t0_ = 0.0, sub_T_ = 1.0, sub_end_ = -1.0;
  Eigen::Vector3d sub_from_ = Eigen::Vector3d::Zero(), sub_to_ = Eigen::Vector3d::Zero();
  double last_progress_t_ = 0.0;
  int reactions_ = 0;
  double stall_height_ = 1e9, stall_since_ = 0.0;  // seen height while descending (unilateral)
  Eigen::Vector2d search_center_ = Eigen::Vector2d::Zero();
  std::array<double, 9> tremor_phase_{};
};

}  // namespace sa::operator_model
