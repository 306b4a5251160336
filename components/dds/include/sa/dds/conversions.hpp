#pragma once
// Eigen <-> IDL for the samples the nodes pack and unpack every tick: joint states, EE poses,
// wrenches, passivity states. Plain copies into the fixed-size arrays: noexcept, no
// allocation. The header (source, seq, stamp) is left to Writer::publish; members a function
// does not take stay zero (e.g. JointState::tdpa_E_in, EePose::tip_rot_stiffness).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sa/idl/msgs.hpp"

namespace sa::dds {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Vector7 = Eigen::Matrix<double, 7, 1>;

// q (rad), dq (rad/s), tau_ext (Nm).
sa_msg_JointState to_joint_state(const Vector7& q, const Vector7& dq, const Vector7& tau_ext) noexcept;

// O_T_EE and the EE's spatial velocity (v m/s, w rad/s) expressed in O; the quaternion as (x, y, z, w).
sa_msg_EePose to_ee_pose(const Eigen::Isometry3d& O_T_EE, const Vector6& velocity_O) noexcept;
Eigen::Vector3d position(const sa_msg_EePose& p) noexcept;
Eigen::Quaterniond orientation(const sa_msg_EePose& p) noexcept;
Vector6 velocity(const sa_msg_EePose& p) noexcept;

// (force N, torque Nm) in the topic's frame.
sa_msg_Wrench to_wrench(const Vector6& w) noexcept;
Vector6 from_wrench(const sa_msg_Wrench& w) noexcept;

// Per joint: observed energy W (J), injected damping alpha (Nm s/rad), dissipated energy (J).
sa_msg_PassivityState to_passivity_state(const Vector7& energy, const Vector7& alpha, const Vector7& dissipated,
                                         bool enabled) noexcept;

}  // namespace sa::dds
