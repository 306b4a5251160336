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
//             (lined up within a pixel, turned to the hole's orientation, the seen peg still)
//   descend   down (10 mm/s, 3 mm/s over the last 3 mm), correcting lateral offsets larger
//             than a pixel, until contact is felt or seen
//   press     a regulated force once contact has been felt, a margin below the seen peg
//             while nothing is felt (unilateral: the aim follows the peg down); steer
//             laterally until the peg is seen in the bore, then relax the grip sideways
//   search    on the surface and not entering: a light-contact spiral around the believed
//             hole centre, out to 2.5 sd of one's visual bias
//   slide     the next time: tilt the peg toward the believed centre and slide across it
//             in light contact until the low edge drops in, then straighten
//             (a felt catch or a seen drop during either relocalises the believed centre)
//   realign   inside but stuck: back off 1.5 mm, then straighten by the tilt seen once
//             lifted, go in again with less force
//   wiggle    inside but stuck again: rock the tool by hand while pushing
//   harder    push harder (bounded; the hand's force saturates at its maximum)
// A reflex (50-100 ms) eases the push off on a felt force spike or a sudden give.
// The model is not told the method: whether contact is felt (bilateral, shared) or only
// seen (unilateral) it learns from what its hand feels.
// Progress is judged on the seen depth smoothed over 0.3 s.
// The trial runner ends the trial (success, 60 s timeout, safety).
#include <array>
#include <random>

#include <Eigen/Geometry>

#include "sa/operator/levels.hpp"
#include "sa/operator/perception.hpp"

namespace sa::operator_model {

using Vector6 = Eigen::Matrix<double, 6, 1>;

enum class Activity { approach, descend, press, search, slide, realign, wiggle, harder };
const char* to_string(Activity a);

struct OperatorInput {
  double t = 0.0;  // s since the trial started
  Eigen::Isometry3d H_T_L = Eigen::Isometry3d::Identity();  // leader EE (the grip) in H
  Vector6 v_L = Vector6::Zero();                             // its velocity (v; w) in H
  Percept seen;
};

struct OperatorOutput {
  Vector6 wrench_H = Vector6::Zero();  // on the leader EE, in H
  Eigen::Vector3d hand_target_H = Eigen::Vector3d::Zero();
  Eigen::Vector3d felt_force_H = Eigen::Vector3d::Zero();
  Activity activity = Activity::approach;
  bool presses_by_feel = false;  // contact has been felt through the leader
};

class OperatorModel {
 public:
  // `peg_corner_radius_m`: how far the peg's outline reaches from its axis (a rotation about
  // the axis is seen as the corners' motion).
  OperatorModel(const Participant& p, uint64_t seed, double peg_corner_radius_m = 0.02);
  // Starts a trial from the current grip pose.
  void reset(const Eigen::Isometry3d& H_T_L);
  void step(const OperatorInput& in, double dt, OperatorOutput& out) noexcept;
  Activity activity() const { return activity_; }
  const Participant& participant() const { return p_; }
  int reflexes() const { return reflexes_; }

 private:
  struct Tick;
  void enter(Activity a, double t) noexcept;
  void update_motor_noise(double dt) noexcept;
  void update_seen(const OperatorInput& in, double dt, double seen_depth) noexcept;
  void servo_lateral(const Tick& k, const Eigen::Vector2d& goal_xy, double gain_scale) noexcept;
  void move_z(const Tick& k, double target) noexcept;
  void press_with(const Tick& k, double force) noexcept;
  void relax_lateral(const Tick& k) noexcept;
  void relax_yaw(const Tick& k) noexcept;
  void step_approach(const Tick& k) noexcept;
  void step_descend(const Tick& k) noexcept;
  void step_press(const Tick& k) noexcept;
  void steer_yaw(const Tick& k) noexcept;
  void begin_search(const Tick& k) noexcept;
  bool caught(const Tick& k) const noexcept;
  void relocalise(const Tick& k) noexcept;
  void steer_grip(const Tick& k, const Eigen::Vector2d& goal) noexcept;
  void step_search(const Tick& k) noexcept;
  void step_slide(const Tick& k) noexcept;
  void reflex(const Tick& k) noexcept;
  void step_realign(const Tick& k) noexcept;
  void step_wiggle(const Tick& k, Vector6& extra) noexcept;
  void hand_wrench(const Tick& k, const Vector6& extra, OperatorOutput& out) const noexcept;
  Eigen::Matrix3d intended_rotation() const noexcept;
  Eigen::Vector3d hand_force(const OperatorInput& in, const Eigen::Vector3d& tremor) const noexcept;
  double seen_height(const OperatorInput& in) const noexcept { return in.seen.offset_H.z(); }
  static double grip_yaw(const Eigen::Isometry3d& H_T_L) noexcept;

  Participant p_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> n01_{0.0, 1.0};
  Activity activity_ = Activity::approach;
  double entered_at_ = 0.0;
  Eigen::Vector3d x_h_ = Eigen::Vector3d::Zero();   // intended hand position (H)
  Eigen::Vector2d orient_err_ = Eigen::Vector2d::Zero();  // OU orientation-holding error (rx, ry)
  Eigen::Vector2d orient_fix_ = Eigen::Vector2d::Zero();  // corrections from realigning
  Eigen::Vector2d slide_tilt_ = Eigen::Vector2d::Zero();  // tilt held for tilt-and-slide
  double yaw_h_ = 0.0;                              // intended grip yaw about z_H
  double yaw_deadband_ = 0.03;                      // rad: a pixel's motion of the corners
  bool feels_contact_ = false;                      // contact has been felt (force is rendered)
  double resisted_since_ = -1.0;                    // a light push has held the grip still since
  double force_noise_ = 0.0;                        // OU force-regulation error (relative)
  double push_gain_ = 1.0;                          // grows when pushing harder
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
  double straightened_at_ = -1.0;                   // realigning: when the tilt was corrected
  bool sub_active_ = false;                         // reaching: a submovement under way
  double fine_since_ = -1.0;                        // since when the fine corrections run
  double sub_t0_ = 0.0, sub_T_ = 1.0, sub_end_ = -1.0;
  Eigen::Vector3d sub_from_ = Eigen::Vector3d::Zero(), sub_to_ = Eigen::Vector3d::Zero();
  double last_progress_t_ = 0.0;
  int reactions_ = 0;
  double stall_height_ = 1e9, stall_since_ = 0.0;  // seen height while descending (unilateral)
  Eigen::Vector2d search_center_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d aim_seen_xy_ = Eigen::Vector2d::Zero();  // where the hole is, in seen offsets
  Eigen::Vector2d slide_dir_ = Eigen::Vector2d::UnitX();
  double search_grip_z0_ = 0.0, search_depth0_ = 0.0;      // heights a catch is judged against
  double slide_t0_ = -1.0;                                 // the slide proper started; caught at
  double caught_at_ = -1.0;
  int searches_ = 0, reflexes_ = 0;
  struct Felt {
    double t = -1.0;
    double push = 0.0, vz = 0.0;  // N pressed down; m/s of the grip along z_H
  };
  static constexpr int kFeltHistory = 256;  // > the longest reflex latency at 1 kHz
  std::array<Felt, kFeltHistory> felt_hist_{};
  int felt_head_ = 0;
  std::array<double, 9> tremor_phase_{};
};

}  // namespace sa::operator_model
