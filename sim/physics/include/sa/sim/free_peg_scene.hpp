#pragma once
// A free peg body in front of the hole fixture, driven by a wrench at its tip: the contact
// physics of the follower without the arm (probe, per-task tests). The body is the peg plus
// a carrier mass at the peg's back face (standing in for the hand and the arm's effective
// mass at the tool); its weight is compensated (gravity off for the body), as a
// gravity-compensated arm would.
#include <memory>

#include "sa/sim/ground_truth.hpp"
#include "sa/sim/scene_world.hpp"

namespace sa::sim {

struct FreePegConfig {
  StepperConfig stepper{};
  ContactModel contact{};        // contact.friction < 0 means "the task's coefficient"
  // The carrier: mass at the peg's back face and rotational inertia about it (each axis),
  // of the order of a Panda's hand + distal links seen at the tool.
  double carrier_mass = 2.0;       // kg
  double carrier_inertia = 0.01;   // kg m^2
  FreePegConfig() { contact.friction = -1.0; }
};

class FreePegScene {
 public:
  explicit FreePegScene(const Task& task, const FreePegConfig& config = {});

  // Places the peg (frame P) at H_T_P with tip velocity v_H and angular velocity w_H (H frame).
  void set_pose(const Eigen::Isometry3d& H_T_P, const Eigen::Vector3d& v_H = Eigen::Vector3d::Zero(),
                const Eigen::Vector3d& w_H = Eigen::Vector3d::Zero());
  // One control tick: force and moment about the peg tip, H frame, held over the substeps
  // (the moment's reference point follows the tip).
  void tick(const Eigen::Vector3d& force_H, const Eigen::Vector3d& moment_H) noexcept;

  Eigen::Isometry3d H_T_P() const;
  Eigen::Vector3d tip_velocity_H() const;
  Eigen::Vector3d angular_velocity_H() const;
  const GroundTruth& ground_truth() const { return truth_; }
  const PegHoleContacts& contacts() const { return world_.contacts(); }
  const SceneWorld& world() const { return world_; }
  const Task& task() const { return world_.task(); }
  double time() const { return time_; }
  double mass() const { return mass_; }

 private:
  SceneWorld world_;
  BodyHandle body_;
  std::unique_ptr<FreeBodyDynamics> dynamics_;
  Eigen::Isometry3d body_T_P_ = Eigen::Isometry3d::Identity();
  Profile bore_;
  GroundTruth truth_{};
  double mass_ = 0.0;
  double time_ = 0.0;
};

}  // namespace sa::sim
