#pragma once
// A scripted operator hand (DDS-free): a Cartesian spring-damper that pulls the leader
// EE along waypoints given in the hole frame H, plus an optional push along the
// insertion direction. Waypoints are interpolated linearly in time; after the last one
// the hand holds it.
//
//   f = K_p (p_target - p) - D_p v + push n_insert,      m = K_r e_R(R_target, R) - D_r w
//
// With rot_stiffness = 0 (default) the hand does not hold orientation, so a virtual
// fixture on the leader is free to align the tool axis.
#include <vector>

#include <Eigen/Geometry>

#include "sa/common/params.hpp"
#include "sa/robot_model/robot_description.hpp"

namespace sa::leader_sim {

struct HandWaypoint {
  double t = 0.0;                                 // s since the hand started
  Eigen::Vector3d offset_H = Eigen::Vector3d::Zero();  // EE target in H, m
  double push_n = 0.0;                            // extra force along the insertion direction, N
};

struct ScriptedHandConfig {
  Eigen::Vector3d stiffness{300.0, 300.0, 300.0};  // N/m
  Eigen::Vector3d damping{40.0, 40.0, 40.0};       // N s/m
  Eigen::Vector3d rot_stiffness = Eigen::Vector3d::Zero();  // Nm/rad (base frame axes)
  Eigen::Vector3d rot_damping = Eigen::Vector3d::Zero();    // Nm s/rad
  Eigen::Vector2d tilt{0.0, 0.0};                  // rad, target tilt about x_H, y_H
  double yaw = 0.0;                                // rad, target rotation about the hole axis
  double max_force = 40.0;                         // N, |f| clip (a hand does not push harder)
  std::vector<HandWaypoint> waypoints{{0.0, {0.0, 0.0, 0.05}, 0.0}};

  // `waypoints: [{t, offset_mm: [x,y,z], push_n}]`, stiffness, damping, rot_stiffness,
  // rot_damping, tilt_deg, yaw_deg, max_force_n. Throws ConfigError (time not increasing, ...).
  static ScriptedHandConfig from_params(Params& p);
};

class ScriptedHand {
 public:
  ScriptedHand(ScriptedHandConfig c, const Eigen::Isometry3d& O_T_H);
  // Hand wrench (f; m) in O at time t for the EE pose and velocity (v; w) in O.
  robot_model::Vector6 wrench(double t, const Eigen::Isometry3d& O_T_EE, const robot_model::Vector6& v_O) const noexcept;
  Eigen::Vector3d target_O(double t) const noexcept;
  double push(double t) const noexcept;
  const ScriptedHandConfig& config() const { return c_; }

 private:
  ScriptedHandConfig c_;
  Eigen::Isometry3d O_T_H_;
  Eigen::Matrix3d R_target_;
};

}  // namespace sa::leader_sim
