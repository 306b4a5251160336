// The leader arm (joint-space dynamics of the robot model) against the ODE arm of the
// follower simulator (7 bodies and hinges, maximal coordinates, constraint solver): two
// independent integrations of the same description. Plus energy, the hand wrench's static
// balance and Coulomb friction.
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>

#include <gtest/gtest.h>

#include "sa/leader_sim/leader_arm_scene.hpp"
#include "sa/robot_model/robot_model.hpp"

namespace sa::leader_sim {
namespace {

namespace rm = robot_model;

rm::RobotDescription leader_description() {
  rm::RobotDescription d = rm::panda_description();
  d.F_T_EE.translation() << 0.0, 0.0, 0.15;  // a handle 15 cm beyond the flange
  return d;
}

struct OdeArm {
  sim::WorldHandle world;
  std::unique_ptr<sim::ArmSim> arm;
  explicit OdeArm(const rm::RobotDescription& d) {
    sim::ensure_ode_initialized();
    world.reset(dWorldCreate());
    dWorldSetGravity(world.get(), d.gravity_O.x(), d.gravity_O.y(), d.gravity_O.z());
    dWorldSetERP(world.get(), 0.2);
    dWorldSetCFM(world.get(), 1e-10);
    arm = std::make_unique<sim::ArmSim>(world.get(), d);
  }
  ~OdeArm() { arm.reset(); }
  void tick(const Vector7& tau, const Vector6& w, int substeps) {
    arm->apply_torques(tau);
    for (int s = 0; s < substeps; ++s) {
      arm->pre_step();
      const Eigen::Vector3d p = arm->ee_pose().translation();
      dBodyAddForceAtPos(arm->link_body(6), w[0], w[1], w[2], p.x(), p.y(), p.z());
      dBodyAddTorque(arm->link_body(6), w[3], w[4], w[5]);
      dWorldStep(world.get(), 1e-3 / substeps);
      arm->post_step();
    }
  }
};

// A 1 kHz controller (gravity compensation plus a joint spring toward a moving target) and a
// hand pushing at the EE: 0.5 s, about 0.4 rad of motion. Both integrators are first order;
// at 8 substeps each they agree to 1e-3 rad, and the ODE arm at 16 substeps is closer to the
// leader at 16 than at 1 (both converge to the same trajectory).
TEST(LeaderArmScene, FollowsTheSameTrajectoryAsTheOdeArm) {
  const rm::RobotDescription d = leader_description();
  rm::RobotModel model(d);
  rm::ModelData md;
  const Vector7 q0 = rm::panda_ready_q();
  Vector6 w;
  w << 4.0, -3.0, 5.0, 0.3, 0.0, -0.2;
  auto control = [&](const Vector7& q, const Vector7& dq, int k) {
    model.gravity(q, md);
    Vector7 target = q0;
    target[0] += 0.3 * std::sin(2.0 * M_PI * 1e-3 * k);
    target[3] += 0.2 * std::sin(2.0 * M_PI * 1e-3 * k);
    return Vector7(md.g + 60.0 * (target - q) - 4.0 * dq);
  };
  // 0.5 s from q0 at rest; tick(tau, w) advances 1 ms, state(q, dq) reads back.
  auto run = [&](auto&& tick, auto&& state) {
    Vector7 q = q0, dq = Vector7::Zero();
    double travel = 0.0;
    for (int k = 0; k < 500; ++k) {
      tick(control(q, dq, k), w);
      state(q, dq);
      travel = std::max(travel, (q - q0).cwiseAbs().maxCoeff());
    }
    EXPECT_GT(travel, 0.2);
    return q;
  };
  auto leader_at = [&](int substeps) {
    LeaderArmScene s(d, substeps, 1e-3);
    s.set_q(q0);
    return run([&](const Vector7& tau, const Vector6& ww) { s.tick(tau, ww); },
               [&](Vector7& q, Vector7& dq) { s.state(q, dq); });
  };
  auto ode_at = [&](int substeps) {
    OdeArm o(d);
    o.arm->set_q(q0);
    return run([&](const Vector7& tau, const Vector6& ww) { o.tick(tau, ww, substeps); },
               [&](Vector7& q, Vector7& dq) { o.arm->state(q, dq); });
  };
  const Vector7 l1 = leader_at(1), l8 = leader_at(8), l16 = leader_at(16);
  const Vector7 o1 = ode_at(1), o8 = ode_at(8), o16 = ode_at(16);
  std::printf("|leader - ODE| after 0.5 s: 1 substep %.2e, 8 %.2e, 16 %.2e rad\n", (l1 - o1).norm(), (l8 - o8).norm(),
              (l16 - o16).norm());
  std::printf("leader 1 vs 16 substeps: %.2e rad; ODE 1 vs 16: %.2e rad\n", (l1 - l16).norm(), (o1 - o16).norm());
  EXPECT_LT((l8 - o8).norm(), 1e-3);
  EXPECT_LT((l16 - o16).norm(), (l1 - o1).norm());
  EXPECT_LT((l1 - o16).norm(), 1e-2);  // the leader at its default 1 substep vs the fine ODE arm
}

// Unactuated free fall from a leaning pose for 0.5 s. Semi-implicit Euler in joint
// coordinates is first order in energy (M depends on q, so it is not symplectic): the drift
// at 1 ms stays below 4 % of the peak kinetic energy and falls about 4x at 0.25 ms.
TEST(LeaderArmScene, UnactuatedArmConservesEnergyOverAShortHorizon) {
  const rm::RobotDescription d = leader_description();
  double dev_1ms = 0.0;
  for (const int substeps : {1, 4}) {
    LeaderArmScene s(d, substeps, 1e-3);
    Vector7 q0 = rm::panda_ready_q();
    q0[1] = 0.3;
    s.set_q(q0);
    const double e0 = s.kinetic_energy() + s.potential_energy();
    double max_ke = 0.0, max_dev = 0.0;
    for (int k = 0; k < 500; ++k) {
      s.tick(Vector7::Zero(), Vector6::Zero());
      max_ke = std::max(max_ke, s.kinetic_energy());
      max_dev = std::max(max_dev, std::abs(s.kinetic_energy() + s.potential_energy() - e0));
    }
    std::printf("free fall, %d substeps: peak KE %.1f J, energy drift %.3f %%\n", substeps, max_ke,
                100.0 * max_dev / max_ke);
    EXPECT_GT(max_ke, 10.0);
    EXPECT_LT(max_dev / max_ke, 0.04);
    if (substeps == 1) {
      dev_1ms = max_dev;
    } else {
      EXPECT_GT(dev_1ms / max_dev, 3.0);
      EXPECT_LT(dev_1ms / max_dev, 5.0);
    }
  }
}

// tau = g(q) - J_O^T w balances a hand wrench w exactly: the arm stays where it is.
TEST(LeaderArmScene, GravityAndHandWrenchBalanceHoldsTheArmStill) {
  const rm::RobotDescription d = leader_description();
  rm::RobotModel model(d);
  rm::ModelData md;
  LeaderArmScene s(d, 1, 1e-3);
  const Vector7 q0 = rm::panda_ready_q();
  s.set_q(q0);
  Vector6 w;
  w << 0.0, 8.0, -10.0, 0.0, 0.5, 0.0;
  Vector7 q = q0, dq = Vector7::Zero();
  double drift = 0.0;
  for (int k = 0; k < 5000; ++k) {
    model.gravity(q, md);
    model.jacobians(q, md);
    s.tick(Vector7(md.g - md.J_O.transpose() * w), w);
    s.state(q, dq);
    drift = std::max(drift, (q - q0).cwiseAbs().maxCoeff());
  }
  std::printf("hand wrench balance: max drift over 5 s %.2e rad\n", drift);
  EXPECT_LT(drift, 1e-9);
  // Without the balancing torque the hand moves the arm.
  s.set_q(q0);
  for (int k = 0; k < 100; ++k) {
    model.gravity(q0, md);
    s.tick(md.g, w);
  }
  s.state(q, dq);
  EXPECT_GT((q - q0).cwiseAbs().maxCoeff(), 1e-3);
}

// Coulomb friction: a torque below f_c on one joint (gravity compensated) leaves the arm at
// rest; above it, the joint accelerates with the excess only.
TEST(LeaderArmScene, CoulombFrictionSticksBelowAndSlidesAboveItsLevel) {
  const rm::RobotDescription d = leader_description();
  rm::RobotModel model(d);
  rm::ModelData md;
  sim::JointFriction f;
  f.enabled = true;
  f.coulomb = Vector7::Constant(0.5);
  const Vector7 q0 = rm::panda_ready_q();
  for (const double push : {0.4, 1.5}) {
    LeaderArmScene s(d, 1, 1e-3, f);
    s.set_q(q0);
    Vector7 q = q0, dq = Vector7::Zero();
    for (int k = 0; k < 200; ++k) {
      model.gravity(q, md);
      Vector7 tau = md.g;
      tau[6] += push;
      s.tick(tau, Vector6::Zero());
      s.state(q, dq);
    }
    const double moved = (q - q0).cwiseAbs().maxCoeff();
    std::printf("Coulomb 0.5 Nm, push %.1f Nm on joint 7: moved %.3e rad\n", push, moved);
    if (push < 0.5) {
      EXPECT_LT(moved, 1e-9);
    } else {
      // Joint 7 alone: ddq ~ (push - f_c) / M_77 over 0.2 s, the others held by their friction.
      model.mass_matrix(q0, md);
      const double expected = 0.5 * (push - 0.5) / md.M(6, 6) * 0.2 * 0.2;
      EXPECT_NEAR(q[6] - q0[6], expected, 0.2 * expected);
    }
  }
}

}  // namespace
}  // namespace sa::leader_sim
