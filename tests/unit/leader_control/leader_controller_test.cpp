// The leader control law against hand computations.
#include "sa/leader_control/leader_controller.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "sa/robot_model/tool.hpp"

namespace {

using namespace sa;
using leader_control::LeaderConfig;
using leader_control::LeaderController;
using leader_control::LeaderInput;
using leader_control::LeaderOutput;
using robot_model::Vector6;
using robot_model::Vector7;
constexpr double kDeg = std::numbers::pi / 180.0;

robot_model::RobotModel make_model() {
  robot_model::RobotModel m(robot_model::panda_description());
  m.set_tool(robot_model::default_peg_tool().F_T_EE);
  return m;
}

LeaderConfig base(teleop::Mode mode) {
  LeaderConfig c;
  c.mode = mode;
  c.tdpa.enabled = false;
  return c;
}

TEST(MinimalRotation, RotatesTheToolAxisOntoTheAssemblyAxisByTheAngleBetweenThem) {
  const Eigen::Vector3d axis(0, 0, -1);
  for (double tilt_deg : {0.5, 10.0, 45.0}) {
    const Eigen::Vector3d z_l = Eigen::AngleAxisd(tilt_deg * kDeg, Eigen::Vector3d(1, 1, 0).normalized()) * axis;
    const Eigen::Vector3d e = leader_control::minimal_rotation_error(z_l, axis);
    EXPECT_NEAR(e.norm(), tilt_deg * kDeg, 1e-12);
    EXPECT_NEAR(e.dot(z_l), 0.0, 1e-12) << "axis orthogonal to the tool axis";
    EXPECT_NEAR(e.dot(axis), 0.0, 1e-12) << "and to the assembly axis (minimal rotation)";
    const Eigen::Vector3d rotated = Eigen::AngleAxisd(e.norm(), e.normalized()) * z_l;
    EXPECT_NEAR((rotated - axis).norm(), 0.0, 1e-12);
  }
  EXPECT_EQ(leader_control::minimal_rotation_error(axis, axis).norm(), 0.0);
}

TEST(LeaderController, BilateralAddsTheFeedbackToGravityAndCoriolis) {
  const auto model = make_model();
  LeaderController c(model, base(teleop::Mode::bilateral));
  LeaderInput in;
  in.q = robot_model::panda_ready_q();
  in.dq << 0.1, -0.1, 0.05, 0.0, 0.1, -0.05, 0.02;
  in.feedback_new = true;
  in.tau_feedback << 0.5, -0.3, 0.2, 0.4, 0.1, -0.1, 0.05;
  LeaderOutput out;
  c.step(in, out);
  robot_model::ModelData d;
  model.update(in.q, in.dq, d);
  for (int j = 0; j < 7; ++j) EXPECT_NEAR(out.tau[j], d.g[j] + d.c[j] + in.tau_feedback[j], 1e-9);
}

TEST(LeaderController, UnilateralIgnoresFeedback) {
  const auto model = make_model();
  LeaderController c(model, base(teleop::Mode::unilateral));
  LeaderInput in;
  in.q = robot_model::panda_ready_q();
  in.feedback_new = true;
  in.tau_feedback.setConstant(3.0);
  LeaderOutput out;
  c.step(in, out);
  robot_model::ModelData d;
  model.update(in.q, in.dq, d);
  for (int j = 0; j < 7; ++j) EXPECT_NEAR(out.tau[j], d.g[j], 1e-9);
}

TEST(LeaderController, FixtureTorqueIsTheJacobianTransposeOfTheSelectedRotationalSpring) {
  const auto model = make_model();
  // A configuration whose tool axis is tilted: rotate the ready pose's joint 6.
  Vector7 q = robot_model::panda_ready_q();
  q[5] += 8 * kDeg;
  robot_model::ModelData d;
  model.update(q, Vector7::Zero(), d);
  const Eigen::Isometry3d T = d.O_T[robot_model::kDof + 1];
  const Eigen::Vector3d z_l = T.linear().col(2);
  auto cfg = base(teleop::Mode::shared);
  LeaderController c(model, cfg);
  LeaderInput in;
  in.q = q;
  LeaderOutput out;
  // A few periods: the torque rate limit (1 Nm per ms) spreads the first jump.
  for (int i = 0; i < 5; ++i) c.step(in, out);
  // Hand computation: vertical axis, so A = O up to a rotation about z; the error is
  // theta a_r, horizontal; k_rot = 10 Nm/rad on rx, ry; nothing else.
  const Eigen::Vector3d a = z_l.cross(Eigen::Vector3d(0, 0, -1));
  const double theta = std::acos(-z_l.z());
  Vector6 w = Vector6::Zero();
  w.tail<3>() = cfg.k_rot[0] * theta * a.normalized();
  EXPECT_NEAR(w.tail<3>().z(), 0.0, 1e-12);
  const Vector7 expected = d.g + d.c + d.J_O.transpose() * w;
  for (int j = 0; j < 7; ++j) EXPECT_NEAR(out.tau[j], expected[j], 1e-9) << j;
  EXPECT_NEAR(out.tilt_rad, theta, 1e-12);
}

TEST(LeaderController, FixtureSelectionFollowsANonVerticalAxis) {
  const auto model = make_model();
  auto cfg = base(teleop::Mode::shared);
  cfg.assembly_axis = Eigen::Vector3d(1, 0, -1).normalized();  // a 45 deg slanted hole
  LeaderController c(model, cfg);
  LeaderInput in;
  in.q = robot_model::panda_ready_q();
  // Spin about the assembly axis only: the fixture must not damp it (Lambda1 rz = 0 in A).
  robot_model::ModelData d;
  model.jacobians(in.q, d);
  Vector6 twist = Vector6::Zero();
  twist.tail<3>() = 0.3 * cfg.assembly_axis;
  in.dq = d.J_O.completeOrthogonalDecomposition().solve(twist);
  LeaderOutput out;
  c.step(in, out);
  // The fixture wrench never has a moment about the assembly axis or any force.
  EXPECT_NEAR(out.fixture_wrench_O.tail<3>().dot(cfg.assembly_axis), 0.0, 1e-9);
  EXPECT_NEAR(out.fixture_wrench_O.head<3>().norm(), 0.0, 1e-12);
}

TEST(LeaderController, StaleFeedbackIsDroppedAtOnce) {
  const auto model = make_model();
  auto cfg = base(teleop::Mode::bilateral);
  cfg.feedback_timeout_s = 0.005;
  LeaderController c(model, cfg);
  LeaderInput in;
  in.q = robot_model::panda_ready_q();
  in.feedback_new = true;
  in.tau_feedback.setConstant(1.0);
  LeaderOutput out;
  c.step(in, out);
  EXPECT_TRUE(out.feedback_fresh);
  in.feedback_new = false;
  int fresh_ticks = 0;
  for (int i = 0; i < 20; ++i) {
    c.step(in, out);
    if (out.feedback_fresh) {
      ++fresh_ticks;
      EXPECT_EQ(out.tau_feedback_applied, in.tau_feedback);
    } else {
      EXPECT_EQ(out.tau_feedback_applied, Vector7::Zero());
    }
  }
  EXPECT_EQ(fresh_ticks, 5) << "fresh for the timeout, zero from the next period on";
  EXPECT_EQ(c.feedback_losses(), 1u);
}

}  // namespace

namespace {

TEST(JointLimitWall, PushesBackInsideTheZoneOnlyAndDampsOnlyTowardTheLimit) {
  const auto& lim = robot_model::panda_description().limits;
  const Vector7 m = Vector7::Constant(0.01);
  const double zone = 0.2, frac = 0.5;
  Vector7 q = robot_model::panda_ready_q(), dq = Vector7::Zero();
  EXPECT_TRUE(leader_control::joint_limit_wall(lim, q, dq, m, zone, frac).isZero()) << "no wall away from the limits";
  // Joint 7 half-way into its lower zone, at rest: k p with k = 0.5 * 12 Nm / 0.2 rad.
  q[6] = lim.q_min[6] + 0.1;
  Vector7 tau = leader_control::joint_limit_wall(lim, q, dq, m, zone, frac);
  EXPECT_NEAR(tau[6], 30.0 * 0.1, 1e-12);
  EXPECT_EQ(tau.head<6>(), Vector7::Zero().head<6>());
  // Moving into the wall adds critical damping; moving out of it does not.
  dq[6] = -0.5;
  tau = leader_control::joint_limit_wall(lim, q, dq, m, zone, frac);
  EXPECT_NEAR(tau[6], 3.0 + 2.0 * std::sqrt(30.0 * 0.01) * 0.5, 1e-12);
  dq[6] = 0.5;
  EXPECT_NEAR(leader_control::joint_limit_wall(lim, q, dq, m, zone, frac)[6], 3.0, 1e-12);
  // At the limit the wall pushes with half the joint's torque; the upper wall pushes down.
  q = robot_model::panda_ready_q();
  dq.setZero();
  q[0] = lim.q_max[0];
  EXPECT_NEAR(leader_control::joint_limit_wall(lim, q, dq, m, zone, frac)[0], -0.5 * 87.0, 1e-9);
}

TEST(LeaderController, RendersTheJointLimitWallInEveryMode) {
  const auto model = make_model();
  for (auto mode : {teleop::Mode::unilateral, teleop::Mode::bilateral, teleop::Mode::shared}) {
    LeaderConfig no_wall = base(mode);
    no_wall.wall_zone = 0;
    LeaderController walled(model, base(mode)), plain(model, no_wall);
    LeaderInput in;
    in.q = robot_model::panda_ready_q();
    in.q[6] = model.limits().q_min[6] + 0.05;  // inside joint 7's zone
    LeaderOutput a, b;
    walled.step(in, a);
    plain.step(in, b);
    EXPECT_TRUE(a.in_wall);
    EXPECT_GT(a.tau[6] - b.tau[6], 0.1) << "pushes joint 7 away from its lower limit";
    EXPECT_EQ(walled.wall_entries(), 1u);
  }
}

}  // namespace

namespace {

// A rotation about the vertical by `yaw` of the tool-down orientation (EE z along -z_O).
Eigen::Matrix3d tool_down(double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

TEST(SymmetricYaw, TurnsOntoTheNearestOrientationTheHoleAccepts) {
  const Eigen::Vector3d axis(0, 0, -1), x_ref(1, 0, 0);
  // Rotating about the axis a = -z_O by psi is rotating about +z_O by -psi.
  // Rectangle (n = 2): the nearest of x_ref, -x_ref.
  for (double yaw_deg : {10.0, -35.0, 80.0, 100.0, 179.0, -170.0}) {
    // x_EE at +yaw about +z_O: the rotation about a = -z_O that undoes it is +yaw (-yaw
    // about +z_O), reduced to (-90, 90].
    const double expected = yaw_deg - 180.0 * std::round(yaw_deg / 180.0);
    EXPECT_NEAR(leader_control::symmetric_yaw_error(tool_down(yaw_deg * kDeg), axis, x_ref, 2) / kDeg, expected, 1e-9)
        << "yaw " << yaw_deg;
  }
  // Hexagon (n = 6): within +-30 deg.
  EXPECT_NEAR(leader_control::symmetric_yaw_error(tool_down(50 * kDeg), axis, x_ref, 6) / kDeg, -10.0, 1e-9);
  EXPECT_NEAR(leader_control::symmetric_yaw_error(tool_down(-25 * kDeg), axis, x_ref, 6) / kDeg, -25.0, 1e-9);
  // Round: no yaw.
  EXPECT_EQ(leader_control::symmetric_yaw_error(tool_down(0.7), axis, x_ref, 0), 0.0);
  // The error applied about the axis takes the tool's x onto an accepted orientation.
  for (int n : {2, 4, 6}) {
    const Eigen::Matrix3d R = tool_down(0.37);
    const double psi = leader_control::symmetric_yaw_error(R, axis, x_ref, n);
    const Eigen::Vector3d x = Eigen::AngleAxisd(psi, axis) * R.col(0);
    const double angle = std::atan2(x.y(), x.x());
    const double period = 2 * std::numbers::pi / n;
    EXPECT_NEAR(angle - period * std::round(angle / period), 0.0, 1e-9) << n;
  }
}

TEST(LeaderController, ANonRoundPegsFixtureAlsoTurnsTheYawAndARoundPegsLeavesIt) {
  const auto model = make_model();
  Vector7 q = robot_model::panda_ready_q();
  q[6] += 20 * kDeg;  // joint 7: yaw about the tool axis
  robot_model::ModelData d;
  model.update(q, Vector7::Zero(), d);
  auto cfg = base(teleop::Mode::shared);
  LeaderInput in;
  in.q = q;
  LeaderOutput out;
  LeaderController round(model, cfg);
  for (int i = 0; i < 5; ++i) round.step(in, out);
  EXPECT_NEAR(out.fixture_wrench_O.tail<3>().dot(cfg.assembly_axis), 0.0, 1e-9);
  EXPECT_EQ(out.yaw_error_rad, 0.0);

  cfg.yaw_symmetry = 2;
  cfg.yaw_reference = Eigen::Vector3d(1, 0, 0);
  LeaderController rect(model, cfg);
  for (int i = 0; i < 50; ++i) rect.step(in, out);  // past the torque rate limit
  const double psi = leader_control::symmetric_yaw_error(d.O_T[robot_model::kDof + 1].linear(), cfg.assembly_axis,
                                                         cfg.yaw_reference, 2);
  EXPECT_NEAR(out.yaw_error_rad, psi, 1e-12);
  EXPECT_GT(std::abs(psi), 1 * kDeg);
  // The moment about the axis is k_yaw psi (at rest) ...
  EXPECT_NEAR(out.fixture_wrench_O.tail<3>().dot(cfg.assembly_axis), cfg.k_yaw * psi, 1e-9);
  // ... and joint 7, moved the way its fixture torque pushes, reduces the yaw error.
  const Vector7 tau_fixture = d.J_O.transpose() * out.fixture_wrench_O;
  Vector7 q_next = q;
  q_next[6] += 0.5 * kDeg * (tau_fixture[6] > 0 ? 1.0 : -1.0);
  model.update(q_next, Vector7::Zero(), d);
  const double psi_next = leader_control::symmetric_yaw_error(d.O_T[robot_model::kDof + 1].linear(),
                                                              cfg.assembly_axis, cfg.yaw_reference, 2);
  EXPECT_LT(std::abs(psi_next), std::abs(psi) - 0.4 * kDeg);
}

}  // namespace
