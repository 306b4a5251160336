#pragma once
// Constant description of a 7-DoF serial arm: modified-DH kinematics (Craig),
// link inertias, limits, tool transform and payload. Shared by the controllers'
// model (sa::robot_model::RobotModel) and the ODE simulator, so that both use
// exactly the same numbers.
//
// Frames: O = base; i = link frame i (i = 1..7), coinciding with the DH frames;
// F = flange (link 8); EE = tool frame (peg tip for the follower).
// Units: SI (m, kg, kg m^2, rad, rad/s, Nm).

#include <array>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace sa::robot_model {

inline constexpr int kDof = 7;

using Vector7 = Eigen::Matrix<double, kDof, 1>;
using Matrix7 = Eigen::Matrix<double, kDof, kDof>;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Jacobian = Eigen::Matrix<double, 6, kDof>;  // rows vx vy vz wx wy wz

// One row of the modified-DH table: T_{i-1,i} = RotX(alpha) TransX(a) RotZ(q_i) TransZ(d).
struct DhRow {
  double a = 0.0;      // a_{i-1}, m
  double d = 0.0;      // d_i, m
  double alpha = 0.0;  // alpha_{i-1}, rad
};

// Rigid-body inertia of one link, in that link's frame.
struct LinkInertia {
  double mass = 0.0;                                       // kg
  Eigen::Vector3d com = Eigen::Vector3d::Zero();           // centre of mass, m
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();       // about the COM, axes of the link frame, kg m^2
};

struct JointLimits {
  Vector7 q_min;     // rad
  Vector7 q_max;     // rad
  Vector7 dq_max;    // rad/s
  Vector7 tau_max;   // Nm (symmetric)
  Vector7 dtau_max;  // Nm/s (symmetric)
};

struct RobotDescription {
  std::string name;
  std::array<DhRow, kDof> dh{};
  double flange_d = 0.0;                                    // link 7 -> flange along z7, m
  std::array<LinkInertia, kDof> links{};
  JointLimits limits{};
  // Flange -> tool (EE) transform, F_T_EE. Identity means EE = flange.
  Eigen::Isometry3d F_T_EE = Eigen::Isometry3d::Identity();
  // Everything rigidly held at the flange (hand + peg), expressed in the flange frame F.
  LinkInertia payload{};
  Eigen::Vector3d gravity_O{0.0, 0.0, -9.81};               // m/s^2, base frame
};

// Franka Emika Panda from public data: kinematics and limits from the vendor
// documentation, link inertias identified by Gaz et al., "Dynamic Identification
// of the Franka Emika Panda Robot With Retrieval of Feasible Parameters Using
// Penalty-Based Optimization", IEEE RA-L 2019 (also in the vendor's description
// package). No tool, no payload.
RobotDescription panda_description();

// The vendor hand as an inertia in the flange frame (mounted -pi/4 about flange z).
LinkInertia panda_hand_inertia_in_flange();

// Combines two inertias expressed in the same frame (parallel-axis theorem).
LinkInertia combine(const LinkInertia& a, const LinkInertia& b);

// Re-expresses an inertia given in frame B in frame A, with A_T_B.
LinkInertia transform_inertia(const LinkInertia& in_B, const Eigen::Isometry3d& A_T_B);

// The "ready" configuration q = (0, -pi/4, 0, -3pi/4, 0, pi/2, pi/4).
Vector7 panda_ready_q();

}  // namespace sa::robot_model
