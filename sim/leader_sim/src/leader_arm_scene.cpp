#include "sa/leader_sim/leader_arm_scene.hpp"

#include "sa/common/error.hpp"

namespace sa::leader_sim {

LeaderArmScene::LeaderArmScene(const robot_model::RobotDescription& description, int substeps,
                               double control_period, const sim::JointFriction& friction)
    : substeps_(substeps), h_(control_period / substeps) {
  if (substeps < 1 || !(control_period > 0)) throw ConfigError("leader sim: substeps >= 1 and period > 0 required");
  sim::ensure_ode_initialized();
  world_.reset(dWorldCreate());
  dWorldSetGravity(world_.get(), 0.0, 0.0, -9.81);
  dWorldSetERP(world_.get(), 0.2);
  dWorldSetCFM(world_.get(), 1e-10);
  dWorldSetAutoDisableFlag(world_.get(), 0);
  arm_ = std::make_unique<sim::ArmSim>(world_.get(), description, friction);
}

void LeaderArmScene::tick(const Vector7& tau, const Vector6& hand_wrench_O) noexcept {
  arm_->apply_torques(tau);
  dBodyID b7 = arm_->link_body(6);
  for (int i = 0; i < substeps_; ++i) {
    arm_->pre_step();
    // The hand grips the EE: its force acts at the EE origin, its moment on link 7.
    const Eigen::Vector3d p = arm_->ee_pose().translation();
    dBodyAddForceAtPos(b7, hand_wrench_O[0], hand_wrench_O[1], hand_wrench_O[2], p.x(), p.y(), p.z());
    dBodyAddTorque(b7, hand_wrench_O[3], hand_wrench_O[4], hand_wrench_O[5]);
    dWorldStep(world_.get(), h_);
    arm_->post_step();
  }
}

}  // namespace sa::leader_sim
