#pragma once
// Leader control law (SPEC §3), DDS-free.
//
//   unilateral: tau_c,l = g_l + c_l
//   bilateral:  tau_c,l = g_l + c_l + tau_d,f
//   shared:     tau_c,l = J_l^T Lambda1 [(0, K_r e_r) - D_c dp_l] + c_l + g_l + tau_d,f
//
// tau_d,f is the follower's feedback torque after the leader-side TDPA. The virtual
// fixture's target keeps the current position and rotates the current orientation by
// theta = arccos(z_l . z_axis) about a_r = z_l x z_axis (minimal rotation), so the pose
// error is (0, e_r), e_r = theta a_r, in O: the position error is zero by construction, so
// the fixture has a rotational stiffness K_r only (translation: damping D_c alone).
// Lambda1 = diag(lambda1) is expressed in a frame A whose z is the assembly axis; the
// default (0,0,0,1,1,0) keeps only the two rotations about axes orthogonal to the axis:
// translation and rotation about the axis stay with the operator. z_axis is the insertion
// direction in O (default (0, 0, -1): down).
//
// Non-round pegs (an extension beyond the paper): with yaw_symmetry n > 0 the fixture also
// turns the tool about the assembly axis onto the nearest of the n orientations the hole
// accepts, x_EE onto R_z(2 pi k / n) x_ref (x_ref: the hole's x axis). The yaw error is
//   psi = atan2(a . (x_p x r_p), x_p . r_p),  reduced to (-pi/n, pi/n]
// with x_p, r_p the EE x axis and x_ref projected onto the plane normal to the axis a, and
// the fixture adds m_z = k_yaw psi - d_yaw omega_z about a. The wiggle rocks about rx, ry
// only, so the follower's skills leave the yaw to the fixture.
//
// Cross-host safety: feedback older than feedback_timeout is dropped (zero torque) at
// once, so the operator never feels a stale force.
//
// Joint limits (all modes): a virtual wall in the last wall_zone before each joint limit,
//   tau_w,j = k_w,j p_j - d_w,j dq_j (the damping only while moving into the wall),
// p_j the depth into the zone, k_w,j = wall_fraction tau_max,j / wall_zone (at the limit the
// wall pushes back with wall_fraction of the joint's torque), d_w,j = 2 sqrt(k_w,j M_jj)
// (critical). The operator feels the limit before the arm reaches it, and the follower is
// never asked to go there.
#include <cstdint>

#include "sa/robot_model/robot_model.hpp"
#include "sa/teleop/limits.hpp"
#include "sa/teleop/mode.hpp"
#include "sa/teleop/tdpa.hpp"

namespace sa::leader_control {

using robot_model::Vector6;
using robot_model::Vector7;

struct LeaderConfig {
  teleop::Mode mode = teleop::Mode::bilateral;
  Eigen::Vector3d assembly_axis{0.0, 0.0, -1.0};                             // insertion direction in O
  // Fixture gains in the assembly frame: rotational stiffness about x, y, z (Nm/rad; the
  // vendor Cartesian impedance example's 10 Nm/rad) and damping (N s/m | Nm s/rad).
  Eigen::Vector3d k_rot{10.0, 10.0, 0.0};
  Vector6 d_c = (Vector6() << 0, 0, 0, 1.0, 1.0, 0).finished();
  Vector6 lambda1 = (Vector6() << 0, 0, 0, 1, 1, 0).finished();             // in the assembly frame
  double feedback_timeout_s = 0.05;
  teleop::TdpaConfig tdpa{};  // forced off in unilateral mode
  double wall_zone = 0.2;      // rad before each joint limit where the wall acts; 0: no wall
  double wall_fraction = 0.5;  // of tau_max, the wall's torque at the limit
  int yaw_symmetry = 0;        // n-fold symmetry of the peg about its axis; 0: round, yaw free
  Eigen::Vector3d yaw_reference{1.0, 0.0, 0.0};  // x_ref in O: the hole's x axis
  // Yaw gains (Nm/rad, Nm s/rad): the tilt's, the vendor example's 10 Nm/rad.
  double k_yaw = 10.0, d_yaw = 1.0;

  void validate() const;  // throws ConfigError
};

struct LeaderInput {
  Vector7 q = Vector7::Zero(), dq = Vector7::Zero();
  bool feedback_new = false;
  Vector7 tau_feedback = Vector7::Zero();  // from the follower
  Vector7 follower_E_in = Vector7::Zero();
  double dt = 0.001;
};

struct LeaderOutput {
  Vector7 tau = Vector7::Zero();
  Vector7 tau_feedback_applied = Vector7::Zero();  // after TDPA / timeout
  Vector6 fixture_wrench_O = Vector6::Zero();      // Lambda1-selected fixture wrench in O
  Vector7 tau_wall = Vector7::Zero();              // joint-limit walls
  bool in_wall = false;                            // some joint is inside its wall zone
  Eigen::Isometry3d O_T_EE = Eigen::Isometry3d::Identity();
  Vector6 ee_velocity_O = Vector6::Zero();
  double tilt_rad = 0.0;                           // angle between z_l and the assembly axis
  double yaw_error_rad = 0.0;                      // to the nearest symmetric yaw (yaw_symmetry > 0)
  bool feedback_fresh = false;
  bool saturated = false;
};

class LeaderController {
 public:
  LeaderController(const robot_model::RobotModel& model, LeaderConfig config);
  void step(const LeaderInput& in, LeaderOutput& out) noexcept;
  const teleop::LeaderPassivity& passivity() const { return tdpa_; }
  const LeaderConfig& config() const { return config_; }
  uint64_t feedback_losses() const { return feedback_losses_; }
  uint64_t rejected_feedback() const { return rejected_; }
  uint64_t wall_entries() const { return wall_entries_; }

 private:
  const robot_model::RobotModel& model_;
  LeaderConfig config_;
  Eigen::Matrix3d R_OA_;  // assembly frame A in O (z_A = assembly axis)
  robot_model::ModelData data_;
  teleop::LeaderPassivity tdpa_;
  teleop::TorqueLimiter limiter_;
  Vector7 last_feedback_ = Vector7::Zero(), last_E_in_ = Vector7::Zero();
  double feedback_age_s_ = 1e9;
  bool had_feedback_ = false;
  bool first_ = true;
  uint64_t feedback_losses_ = 0;
  uint64_t rejected_ = 0;
  uint64_t wall_entries_ = 0;
  bool was_in_wall_ = false;
};

// The joint-limit wall torques (see LeaderConfig), from q, dq and the mass matrix diagonal.
Vector7 joint_limit_wall(const robot_model::JointLimits& limits, const Vector7& q, const Vector7& dq,
                         const Vector7& m_diag, double zone, double fraction) noexcept;

// The virtual fixture's rotation error (axis-angle, O frame) taking z_l onto z_axis
// by the minimal rotation: theta a_r with a_r = z_l x z_axis / |z_l x z_axis|.
Eigen::Vector3d minimal_rotation_error(const Eigen::Vector3d& z_l, const Eigen::Vector3d& z_axis) noexcept;

// The yaw about `axis` that takes the x axis of R onto the nearest of the n orientations
// R_axis(2 pi k / n) x_ref, in (-pi/n, pi/n] (see LeaderConfig); 0 for n <= 0.
double symmetric_yaw_error(const Eigen::Matrix3d& R, const Eigen::Vector3d& axis, const Eigen::Vector3d& x_ref,
                           int n) noexcept;

// A rotation whose z column is `axis` (x chosen orthogonal, deterministic).
Eigen::Matrix3d frame_with_z(const Eigen::Vector3d& axis);

}  // namespace sa::leader_control
