#pragma once
// The leader arm in ODE: the same Panda-class arm (bodies and hinges from the same
// description as the controllers' model), no contacts, driven by joint torques and by
// the operator's hand wrench applied at the EE (base frame, force at the EE origin and
// moment), physics substeps of dWorldStep.
#include <memory>

#include "sa/sim/arm_sim.hpp"

namespace sa::leader_sim {

using robot_model::Vector6;
using robot_model::Vector7;

class LeaderArmScene {
 public:
  LeaderArmScene(const robot_model::RobotDescription& description, int substeps, double control_period,
                 const sim::JointFriction& friction = {});
  void set_q(const Vector7& q, const Vector7& dq = Vector7::Zero()) { arm_->set_q(q, dq); }
  // One control tick: torques and the hand wrench (f; m at the EE, base frame) held over it.
  void tick(const Vector7& tau, const Vector6& hand_wrench_O) noexcept;
  void state(Vector7& q, Vector7& dq) const noexcept { arm_->state(q, dq); }
  Eigen::Isometry3d ee_pose() const { return arm_->ee_pose(); }
  const sim::ArmSim& arm() const { return *arm_; }

 private:
  sim::WorldHandle world_;  // declared first: destroyed last
  std::unique_ptr<sim::ArmSim> arm_;
  int substeps_;
  double h_;
};

}  // namespace sa::leader_sim
