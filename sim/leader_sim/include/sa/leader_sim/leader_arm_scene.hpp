#pragma once
// The leader arm: the same Panda-class arm as the follower (the controllers' description),
// no contacts, driven by joint torques and by the operator's hand wrench at the EE.
//
// Integrated in reduced (joint) coordinates, M(q) ddq + c(q, dq) + g(q) = tau + J_O^T w_hand
// (CRBA and RNEA of the robot model), with semi-implicit Euler per substep: exact for a
// serial chain without contacts, no joint-constraint drift, and about a fifth of the cost of
// the same arm as 7 ODE bodies and hinges (the ODE arm is kept for the follower, where the peg
// has to collide with the fixture). tests/unit/leader_sim checks it against the ODE arm.
//
// Optional joint friction, as on the ODE arm (sa/sim/arm_sim.hpp): viscous -b dq (explicit)
// and Coulomb |tau| <= f_c (implicit: a box-constrained impulse per substep, so a slow joint
// sticks exactly).
#include "sa/robot_model/robot_model.hpp"
#include "sa/sim/arm_sim.hpp"

namespace sa::leader_sim {

using robot_model::Vector6;
using robot_model::Vector7;

class LeaderArmScene {
 public:
  // Throws sa::ConfigError for substeps < 1 or a non-positive period.
  LeaderArmScene(const robot_model::RobotDescription& description, int substeps, double control_period,
                 const sim::JointFriction& friction = {});
  void set_q(const Vector7& q, const Vector7& dq = Vector7::Zero()) noexcept;
  // One control tick: torques and the hand wrench (f; m at the EE, base frame) held over it.
  void tick(const Vector7& tau, const Vector6& hand_wrench_O) noexcept;
  void state(Vector7& q, Vector7& dq) const noexcept {
    q = q_;
    dq = dq_;
  }
  // Link frames, EE pose and Jacobians (J_O, J_EE) at the current configuration.
  const robot_model::ModelData& kinematics() const { return data_; }
  const Eigen::Isometry3d& ee_pose() const { return data_.O_T[robot_model::kDof + 1]; }
  // Kinetic and potential energy of the arm (J), from the model.
  double kinetic_energy() const noexcept { return model_.kinetic_energy(q_, dq_, data_); }
  double potential_energy() const noexcept { return model_.potential_energy(q_, data_); }

 private:
  void substep(const Vector7& tau, const Vector6& hand_wrench_O) noexcept;
  // The Coulomb impulse of one substep: the box-constrained minimiser, by projected
  // Gauss-Seidel on A = h M^-1 (symmetric positive definite), applied to dq_.
  void apply_coulomb(const robot_model::Matrix7& M) noexcept;

  robot_model::RobotModel model_;
  mutable robot_model::ModelData data_;  // FK and Jacobians valid at q_ between calls
  sim::JointFriction friction_;
  int substeps_;
  double h_;
  Vector7 q_ = Vector7::Zero(), dq_ = Vector7::Zero();
};

}  // namespace sa::leader_sim
