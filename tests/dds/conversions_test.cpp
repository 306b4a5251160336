// Eigen <-> IDL packing of the per-tick samples: every member where the IDL comment says,
// the quaternion as (x, y, z, w), untouched members zero.
#include <gtest/gtest.h>

#include <numbers>

#include "sa/dds/conversions.hpp"

namespace {

using sa::dds::Vector6;
using sa::dds::Vector7;

TEST(Conversions, JointStateAndPassivityStateCopyEveryJoint) {
  const Vector7 q = Vector7::LinSpaced(0.1, 0.7), dq = -q, tau = 10 * q;
  const sa_msg_JointState js = sa::dds::to_joint_state(q, dq, tau);
  for (int j = 0; j < 7; ++j) {
    EXPECT_EQ(js.q[j], q[j]);
    EXPECT_EQ(js.dq[j], dq[j]);
    EXPECT_EQ(js.tau_ext[j], tau[j]);
    EXPECT_EQ(js.tdpa_E_in[j], 0.0);
  }
  const sa_msg_PassivityState ps = sa::dds::to_passivity_state(q, dq, tau, true);
  for (int j = 0; j < 7; ++j) {
    EXPECT_EQ(ps.energy[j], q[j]);
    EXPECT_EQ(ps.alpha[j], dq[j]);
    EXPECT_EQ(ps.dissipated[j], tau[j]);
  }
  EXPECT_TRUE(ps.enabled);
}

TEST(Conversions, EePoseRoundTripsWithTheQuaternionAsXyzw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.5, -0.1, 0.2);
  Vector6 v;
  v << 1, 2, 3, 4, 5, 6;
  const sa_msg_EePose p = sa::dds::to_ee_pose(T, v);
  EXPECT_NEAR(p.quaternion[0], 1.0, 1e-12);  // pi about x: (1, 0, 0, 0)
  EXPECT_NEAR(p.quaternion[3], 0.0, 1e-12);
  for (double k : p.tip_rot_stiffness) EXPECT_EQ(k, 0.0);
  EXPECT_EQ(sa::dds::position(p), T.translation());
  EXPECT_EQ(sa::dds::velocity(p), v);
  EXPECT_TRUE(sa::dds::orientation(p).toRotationMatrix().isApprox(T.linear(), 1e-12));
}

TEST(Conversions, WrenchIsForceThenTorque) {
  Vector6 w;
  w << 1, 2, 3, 4, 5, 6;
  const sa_msg_Wrench m = sa::dds::to_wrench(w);
  EXPECT_EQ(m.force[2], 3.0);
  EXPECT_EQ(m.torque[0], 4.0);
  EXPECT_EQ(sa::dds::from_wrench(m), w);
}

}  // namespace
