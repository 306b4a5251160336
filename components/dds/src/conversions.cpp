#include "sa/dds/conversions.hpp"

namespace sa::dds {

sa_msg_JointState to_joint_state(const Vector7& q, const Vector7& dq, const Vector7& tau_ext) noexcept {
  sa_msg_JointState js{};
  Eigen::Map<Vector7>(js.q) = q;
  Eigen::Map<Vector7>(js.dq) = dq;
  Eigen::Map<Vector7>(js.tau_ext) = tau_ext;
  return js;
}

sa_msg_EePose to_ee_pose(const Eigen::Isometry3d& O_T_EE, const Vector6& velocity_O) noexcept {
  sa_msg_EePose pose{};
  Eigen::Map<Eigen::Vector3d>(pose.position) = O_T_EE.translation();
  const Eigen::Quaterniond qn(O_T_EE.linear());
  pose.quaternion[0] = qn.x();
  pose.quaternion[1] = qn.y();
  pose.quaternion[2] = qn.z();
  pose.quaternion[3] = qn.w();
  Eigen::Map<Vector6>(pose.velocity) = velocity_O;
  return pose;
}

Eigen::Vector3d position(const sa_msg_EePose& p) noexcept { return Eigen::Map<const Eigen::Vector3d>(p.position); }

Eigen::Quaterniond orientation(const sa_msg_EePose& p) noexcept {
  return Eigen::Quaterniond(p.quaternion[3], p.quaternion[0], p.quaternion[1], p.quaternion[2]);
}

Vector6 velocity(const sa_msg_EePose& p) noexcept { return Eigen::Map<const Vector6>(p.velocity); }

sa_msg_Wrench to_wrench(const Vector6& w) noexcept {
  sa_msg_Wrench m{};
  Eigen::Map<Eigen::Vector3d>(m.force) = w.head<3>();
  Eigen::Map<Eigen::Vector3d>(m.torque) = w.tail<3>();
  return m;
}

Vector6 from_wrench(const sa_msg_Wrench& w) noexcept {
  Vector6 v;
  v << w.force[0], w.force[1], w.force[2], w.torque[0], w.torque[1], w.torque[2];
  return v;
}

sa_msg_PassivityState to_passivity_state(const Vector7& energy, const Vector7& alpha, const Vector7& dissipated,
                                         bool enabled) noexcept {
  sa_msg_PassivityState ps{};
  Eigen::Map<Vector7>(ps.energy) = energy;
  Eigen::Map<Vector7>(ps.alpha) = alpha;
  Eigen::Map<Vector7>(ps.dissipated) = dissipated;
  ps.enabled = enabled;
  return ps;
}

}  // namespace sa::dds
