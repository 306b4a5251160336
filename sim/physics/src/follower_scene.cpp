#include "sa/sim/follower_scene.hpp"

namespace sa::sim {
namespace {

ContactModel with_task_friction(ContactModel m, const Task& t) {
  if (m.friction < 0.0) m.friction = t.friction;
  return m;
}

robot_model::RobotDescription with_tool(robot_model::RobotDescription d, const Task& task, bool with_hand) {
  const robot_model::Tool tool = task.peg_tool(with_hand);
  d.F_T_EE = tool.F_T_EE;
  d.payload = tool.payload;
  return d;
}

}  // namespace

FollowerScene::FollowerScene(const Task& task, const FollowerSceneConfig& config)
    : FollowerScene(task, robot_model::panda_description(), config) {}

FollowerScene::FollowerScene(const Task& task, const robot_model::RobotDescription& arm,
                             const FollowerSceneConfig& config)
    : world_(task, config.stepper, with_task_friction(config.contact, task)),
      model_(with_tool(arm, task, config.with_hand)),
      bore_(task.bore_profile()) {
  const robot_model::RobotDescription desc = with_tool(arm, task, config.with_hand);
  const Eigen::Vector3d g = desc.gravity_O;
  dWorldSetGravity(world_.world(), g.x(), g.y(), g.z());
  arm_ = std::make_unique<ArmSim>(world_.world(), desc, config.joint_friction);
  arm_dynamics_ = std::make_unique<ArmPegDynamics>(*arm_);
  // The reduced contact solver takes the joints' Coulomb friction into its own rows.
  arm_->set_coulomb_in_hinge_motors(world_.contact_solver() == ContactSolver::kOdeJoints);
  world_.attach_peg(arm_->link_body(kDof - 1), arm_->body7_T_EE(), arm_dynamics_.get());
  set_q(robot_model::panda_ready_q());
}

void FollowerScene::set_q(const Vector7& q, const Vector7& dq) {
  arm_->set_q(q, dq);
  world_.reset_history();
  world_.begin_tick();
  update_outputs();
}

bool FollowerScene::solve_ik(const Eigen::Isometry3d& H_T_P, const Vector7& seed, Vector7& q) {
  return model_.inverse_kinematics(task().O_T_H * H_T_P, seed, q, model_data_);
}

void FollowerScene::tick(const Vector7& tau) noexcept {
  arm_->apply_torques(tau);
  world_.begin_tick();
  for (int s = 0; s < world_.tick_substeps(); ++s) {
    arm_->pre_step();
    world_.step_physics();
    arm_->post_step();
  }
  time_ += world_.stepper().control_period;
  update_outputs();
}

void FollowerScene::update_outputs() noexcept {
  RobotTruth& r = robot_;
  arm_->state(r.q, r.dq);
  r.tau_J = arm_->applied_torques();
  r.O_T_EE = arm_->ee_pose();
  const Eigen::Vector3d p = r.O_T_EE.translation();
  arm_->jacobian(p, r.J_O);
  const Eigen::Matrix3d R = r.O_T_EE.linear();
  r.J_EE.topRows<3>() = R.transpose() * r.J_O.topRows<3>();
  r.J_EE.bottomRows<3>() = R.transpose() * r.J_O.bottomRows<3>();
  const PegHoleContacts& c = world_.contacts();
  const Eigen::Vector3d f = c.mean_force_O();
  const Eigen::Vector3d m = c.mean_moment_O() - p.cross(f);
  r.F_ext_O << f, m;
  r.F_ext_EE << R.transpose() * f, R.transpose() * m;
  r.tau_ext = r.J_O.transpose() * r.F_ext_O;
  compute_ground_truth(task(), bore_, r.O_T_EE, c, truth_);
}

}  // namespace sa::sim
