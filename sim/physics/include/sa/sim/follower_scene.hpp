#pragma once
// The follower world: the arm (ArmSim) holding the task's peg at its tool frame, the hole
// fixture on the table, contacts, and the true quantities a torque-sensing arm's estimator
// approximates (tau_ext, EE wrench), plus ground truth. One call = one 1 ms control tick in
// stepper.substeps physics substeps with the joint torques held (zero-order hold, as a
// 1 kHz torque interface does).
//
// Conventions: tau_ext and F_ext are what the environment exerts ON the robot,
//   M(q) ddq + c + g = tau + tau_ext,   tau_ext = J_O^T F_ext_O,
// F_ext_O = (force; moment about the EE origin) in the base frame O, F_ext_EE the same
// wrench in the EE frame (libfranka's K frame = EE here). Contact forces come from ODE's
// contact-joint feedback at the contact points, averaged over the tick.
#include <memory>

#include "sa/robot_model/robot_model.hpp"
#include "sa/sim/arm_sim.hpp"
#include "sa/sim/ground_truth.hpp"
#include "sa/sim/scene_world.hpp"
#include "sa/sim/sensing.hpp"

namespace sa::sim {

using robot_model::Vector6;

struct FollowerSceneConfig {
  StepperConfig stepper{};
  ContactModel contact{};        // contact.friction < 0: the task's coefficient
  JointFriction joint_friction{};
  bool with_hand = true;         // the vendor hand is part of the payload
  FollowerSceneConfig() { contact.friction = -1.0; }
};

// True robot-side quantities after a tick (what sensing starts from).
struct RobotTruth {
  Vector7 q = Vector7::Zero();        // rad
  Vector7 dq = Vector7::Zero();       // rad/s
  Vector7 tau_J = Vector7::Zero();    // Nm, joint torques applied during the tick
  Vector7 tau_ext = Vector7::Zero();  // Nm, true external joint torques
  Vector6 F_ext_O = Vector6::Zero();  // true external wrench at the EE, base frame (N, Nm)
  Vector6 F_ext_EE = Vector6::Zero(); // same, EE frame
  Eigen::Isometry3d O_T_EE = Eigen::Isometry3d::Identity();
  robot_model::Jacobian J_O = robot_model::Jacobian::Zero();   // EE geometric Jacobian, base frame
  robot_model::Jacobian J_EE = robot_model::Jacobian::Zero();  // same, EE frame
};

// What the sensing model starts from (SensingModel::update), from the true robot state.
inline SensingInput sensing_input(const RobotTruth& r) { return SensingInput{r.q, r.dq, r.tau_J, r.tau_ext, r.J_EE}; }

class FollowerScene {
 public:
  // description: the bare arm (e.g. panda_description()); its tool and payload are replaced by
  // the task's peg tool (Task::peg_tool). Throws sa::ConfigError for invalid configurations.
  FollowerScene(const Task& task, const robot_model::RobotDescription& arm, const FollowerSceneConfig& config = {});
  explicit FollowerScene(const Task& task, const FollowerSceneConfig& config = {});

  // The description as simulated (with the peg tool): what the follower's model must use.
  const robot_model::RobotDescription& description() const { return arm_->description(); }

  void set_q(const Vector7& q, const Vector7& dq = Vector7::Zero());
  // Joint configuration placing the peg frame (= EE) at H_T_P in the hole frame, by the
  // robot model's inverse kinematics from `seed`. Returns false if it did not converge.
  bool solve_ik(const Eigen::Isometry3d& H_T_P, const Vector7& seed, Vector7& q);

  // One control tick with joint torques tau (Nm). noexcept, allocation-free.
  void tick(const Vector7& tau) noexcept;

  const RobotTruth& robot() const { return robot_; }
  const GroundTruth& ground_truth() const { return truth_; }
  const ArmSim& arm() const { return *arm_; }
  ArmSim& arm() { return *arm_; }
  const SceneWorld& world() const { return world_; }
  const Task& task() const { return world_.task(); }
  double time() const { return time_; }

 private:
  void update_outputs() noexcept;

  SceneWorld world_;
  std::unique_ptr<ArmSim> arm_;
  std::unique_ptr<ArmPegDynamics> arm_dynamics_;
  robot_model::RobotModel model_;
  robot_model::ModelData model_data_;
  Profile bore_;
  RobotTruth robot_{};
  GroundTruth truth_{};
  double time_ = 0.0;
};

}  // namespace sa::sim
