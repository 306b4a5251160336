#pragma once
// Follower control law (SPEC §3), DDS-free. All modes:
//
//   tau_c,f = K_q (q_d - q_f) + D_q (dq_d - dq_f) + c_f + g_f
//           + eta J_b,f^T Lambda2 f_ff                          (shared only)
//
// with q_d, dq_d the leader's joint state (after TDPA and the hold/catch-up logic),
// f_ff the skill wrench in the EE frame and Lambda2 = diag(lambda2) in the EE frame.
// Feedback for the leader (joint space):
//   bilateral: tau_fb = s J_b^T f_ext                 shared: tau_fb = s J_b^T (I - Lambda2) f_ext
//   unilateral: tau_fb = 0
// with f_ext the (low-passed) external EE wrench in the EE frame and s the feedback scale.
//
// Safety (SPEC §8): no fresh leader input within stale_timeout -> hold the position the
// follower had when input went stale (zero velocity setpoint, same impedance);
// when input returns the setpoint moves to the leader at most catch_up_speed (no jump);
// while the arm stands on its brakes (its torque commands are not applied: a controller
// that has just (re)started and whose commands do not reach the arm yet, or a command
// stream that stopped) the setpoint stays at the measured position and no feedback goes
// out, so no spring K_q (q_d - q) winds up against the brakes to be released as a jump;
// once released the follower catches up from there;
// NaN/Inf or out-of-limit leader input is rejected and counted; torques are saturated
// to tau_max and dtau_max; contact force (low-passed at safety_cutoff_hz, so a 1 ms
// impact spike does not count) above force_limit latches a safety stop
// (hold in place, skill off) until reset().
// Input bounds (input_guard.hpp) act on every input before anything else: the skill wrench,
// eta and the leader's setpoint are bounded, and a joint or end-effector speed the robot's
// reflexes would stop the arm for makes a reflex_stop (hold with damping, skill off, no
// feedback) that releases once the arm has been at rest; the follower then rejoins the
// leader through its catch-up.
#include <cstdint>

#include "sa/follower_control/input_guard.hpp"
#include "sa/robot_model/robot_model.hpp"
#include "sa/teleop/limits.hpp"
#include "sa/teleop/mode.hpp"
#include "sa/teleop/tdpa.hpp"

namespace sa::follower_control {

using robot_model::Jacobian;
using robot_model::Vector6;
using robot_model::Vector7;

struct FollowerConfig {
  teleop::Mode mode = teleop::Mode::bilateral;
  // Stiffness of the vendor's joint impedance example. Damping D_i = 2 sqrt(K_i M_ii) with
  // M from the model at the ready pose with the peg (critical per joint), rounded. The
  // vendor's D (50,50,50,50,30,25,15) puts joint 7 past the stability limit of a 1 kHz
  // zero-order-hold velocity feedback on a rigid arm: D T / M_77 = 15e-3 / 0.0067 = 2.2 > 2.
  Vector7 k_q = (Vector7() << 600, 600, 600, 600, 250, 150, 50).finished();  // Nm/rad
  Vector7 d_q = (Vector7() << 40, 60, 50, 50, 8, 6, 1.5).finished();         // Nm s/rad
  Vector6 lambda2 = (Vector6() << 0, 0, 0, 1, 1, 0).finished();             // EE-frame skill selection
  double feedback_scale = 1.0;
  double feedback_cutoff_hz = 30.0;  // low-pass on f_ext before feedback; <= 0: none
  double stale_timeout_s = 0.020;
  double catch_up_speed = 0.5;       // rad/s, setpoint speed when rejoining the leader
  double force_limit_n = 80.0;       // |f_ext| (low-passed at safety_cutoff_hz) above this latches a safety stop
  // In contact (|f_ext| above contact_force_n) the setpoint may lead the arm along the
  // assembly axis only as far as the joint impedance pushes with contact_push_limit_n:
  //   lead_max = contact_push_limit_n c_z,  c_z = a^T J_v K_q^-1 J_v^T a   (axial compliance)
  // so a jam that releases springs the peg in by at most lead_max, with at most
  // 1/2 contact_push_limit_n lead_max of stored energy. Only the axial excess is removed
  // (lateral lead, orientation and null space follow the leader). 0: no bound.
  double contact_push_limit_n = 25.0;
  double contact_force_n = 3.0;      // N, |f_ext| above this: in contact
  Eigen::Vector3d assembly_axis{0.0, 0.0, -1.0};  // insertion direction in O (the task's -z_H)
  double safety_cutoff_hz = 10.0;    // impacts last ~1 ms; the limit is on sustained force
  teleop::TdpaConfig tdpa{};         // tdpa.enabled is forced off in unilateral mode
  InputGuardConfig guard{};

  // Throws ConfigError naming the field.
  void validate() const;
};

struct FollowerInput {
  // Follower arm state (from the robot interface).
  Vector7 q = Vector7::Zero(), dq = Vector7::Zero();
  Vector6 f_ext = Vector6::Zero();  // external wrench on the EE, EE frame (f, m)
  bool arm_braked = false;          // the arm reports its brakes closed (commands not applied)
  // Leader joint state; leader_new: a new sample arrived this tick. The controller
  // tracks the age of the last accepted sample itself (one dt per step).
  bool leader_new = false;
  Vector7 q_leader = Vector7::Zero(), dq_leader = Vector7::Zero(), leader_E_in = Vector7::Zero();
  // Time between this leader sample and the previous one by their stamps (s), 0 if unknown:
  // on a jittery link two ticks' worth of motion can arrive in one.
  double leader_sample_dt = 0.0;
  // Shared autonomy inputs (latest values).
  double eta = 0.0;
  Vector6 f_ff = Vector6::Zero();  // skill wrench, EE frame
  double dt = 0.001;
};

enum class FollowerState { waiting, tracking, holding, catching_up, braked, reflex_stop, safety_stop };

struct FollowerOutput {
  Vector7 tau = Vector7::Zero();          // joint torque command (limited)
  Vector7 tau_feedback = Vector7::Zero(); // for the leader
  Vector7 q_d = Vector7::Zero(), dq_d = Vector7::Zero();  // setpoint actually tracked
  Eigen::Isometry3d O_T_EE = Eigen::Isometry3d::Identity();
  Vector6 ee_velocity_O = Vector6::Zero();
  Vector6 f_ext_filtered = Vector6::Zero();
  Vector6 skill_wrench_applied = Vector6::Zero();  // eta Lambda2 f_ff, EE frame
  // Moment (m_x, m_y) per rocking angle (rx, ry) at the tip in free space, EE frame, Nm/rad:
  // the inverse of the rotational block of the tip compliance J_EE K_q^-1 J_EE^T. What a
  // skill that rocks by an angle turns its angle into.
  Eigen::Matrix2d tip_rot_stiffness = Eigen::Matrix2d::Zero();
  double axial_lead = 0.0;       // m, setpoint lead along the assembly axis (after the bound)
  bool lead_bounded = false;     // the contact push bound scaled the setpoint back this tick
  FollowerState state = FollowerState::waiting;
  bool saturated = false;
  bool input_rejected = false;
  bool safety_stop_now = false;  // the stop latched on this tick
  GuardReport guard;             // input bounds: what began on this tick
};

class FollowerController {
 public:
  FollowerController(const robot_model::RobotModel& model, FollowerConfig config);

  // One control period. noexcept, allocation-free.
  void step(const FollowerInput& raw, FollowerOutput& out) noexcept;
  // Clears a latched safety stop and restarts from holding.
  void reset() noexcept;
  // Times the contact push bound scaled the setpoint back (a jam's stored energy bounded).
  uint64_t lead_bounds() const { return lead_bounds_; }
  const FollowerConfig& config() const { return config_; }
  const teleop::FollowerPassivity& passivity() const { return tdpa_; }
  const GuardCounts& guard_counts() const { return guard_.counts(); }

  uint64_t rejected_inputs() const { return rejected_; }
  uint64_t stale_events() const { return stale_events_; }
  uint64_t saturations() const { return limiter_.saturations(); }
  FollowerState state() const { return state_; }

 private:
  const robot_model::RobotModel& model_;
  FollowerConfig config_;
  robot_model::ModelData data_;
  teleop::FollowerPassivity tdpa_;
  teleop::TorqueLimiter limiter_;
  InputGuard guard_;
  teleop::LowPass<6> f_ext_filter_;
  teleop::LowPass<3> safety_filter_;
  FollowerState state_ = FollowerState::waiting;
  Vector7 q_hold_ = Vector7::Zero();
  Vector7 q_setpoint_ = Vector7::Zero();  // used while catching up
  Vector7 last_q_leader_ = Vector7::Zero(), last_dq_leader_ = Vector7::Zero(), last_E_in_ = Vector7::Zero();
  bool have_leader_ = false;
  double leader_age_s_ = 1e9;
  Vector7 last_feedback_ = Vector7::Zero();  // torque sent back last step (TDPA port force)
  void accept_leader(const FollowerInput& in, FollowerOutput& out) noexcept;
  bool check_force_limit(const FollowerInput& in, FollowerOutput& out) noexcept;
  void select_setpoint(const FollowerInput& in, bool fresh, const FollowerOutput& out, Vector7& q_d,
                       Vector7& dq_d) noexcept;
  void bound_contact_lead(const FollowerInput& in, const Vector6& f_ext, Vector7& q_d, FollowerOutput& out) noexcept;
  void feedback(const Vector6& f_ext, FollowerOutput& out) noexcept;
  void tip_stiffness(FollowerOutput& out) const noexcept;

  uint64_t rejected_ = 0;
  uint64_t lead_bounds_ = 0;
  uint64_t stale_events_ = 0;
  bool first_ = true;
};

const char* to_string(FollowerState s);

}  // namespace sa::follower_control
