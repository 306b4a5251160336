// ArmSim (ODE bodies + hinges) against the project's robot model: kinematics, gravity,
// forward dynamics, energy. The model (RNEA/CRBA) and the simulator (maximal coordinates,
// constraint solver) are independent implementations built from the same description.
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "sa/robot_model/robot_model.hpp"
#include "sa/robot_model/tool.hpp"
#include "sa/sim/arm_sim.hpp"

namespace sa::sim {
namespace {

namespace rm = robot_model;

rm::RobotDescription description_with_peg() {
  rm::RobotDescription d = rm::panda_description();
  const rm::Tool tool = rm::default_peg_tool();
  d.F_T_EE = tool.F_T_EE;
  d.payload = tool.payload;
  return d;
}

Vector7 random_q(std::mt19937& rng, const rm::JointLimits& lim) {
  Vector7 q;
  for (int i = 0; i < 7; ++i) {
    std::uniform_real_distribution<double> u(lim.q_min[i] + 0.2, lim.q_max[i] - 0.2);
    q[i] = u(rng);
  }
  return q;
}

struct Bench {
  WorldHandle world;
  std::unique_ptr<ArmSim> arm;
  explicit Bench(const rm::RobotDescription& d) {
    ensure_ode_initialized();
    world.reset(dWorldCreate());
    dWorldSetGravity(world.get(), d.gravity_O.x(), d.gravity_O.y(), d.gravity_O.z());
    dWorldSetERP(world.get(), 0.2);
    dWorldSetCFM(world.get(), 1e-10);
    arm = std::make_unique<ArmSim>(world.get(), d);
  }
  ~Bench() { arm.reset(); }
  void step(double h) {
    arm->pre_step();
    dWorldStep(world.get(), h);
    arm->post_step();
  }
};

TEST(ArmSim, HingesReadBackTheConfigurationAndKinematicsMatchTheModel) {
  const rm::RobotDescription d = description_with_peg();
  Bench b(d);
  rm::RobotModel model(d);
  rm::ModelData md;
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Vector7 q = random_q(rng, d.limits);
    Vector7 dq;
    for (int i = 0; i < 7; ++i) dq[i] = std::uniform_real_distribution<double>(-1.0, 1.0)(rng);
    b.arm->set_q(q, dq);
    Vector7 q2, dq2;
    b.arm->state(q2, dq2);
    EXPECT_LT((q2 - q).cwiseAbs().maxCoeff(), 1e-9) << "trial " << trial;  // incl. joint 6 beyond pi
    EXPECT_LT((dq2 - dq).cwiseAbs().maxCoeff(), 1e-9);
    model.jacobians(q, md);
    const Eigen::Isometry3d T = b.arm->ee_pose();
    EXPECT_LT((T.translation() - md.O_T[8].translation()).norm(), 1e-9);
    EXPECT_LT((T.linear() - md.O_T[8].linear()).norm(), 1e-9);
    rm::Jacobian J;
    b.arm->jacobian(T.translation(), J);
    EXPECT_LT((J - md.J_O).cwiseAbs().maxCoeff(), 1e-9);
  }
}

// At rest, one tiny step gives ddq = M^-1 (tau - g) exactly (up to O(h)). In motion, ODE's
// velocity-level joint constraints miss the centripetal constraint terms within a single
// step (they come back through the joints' error correction over the next steps), so the
// moving case compares trajectories: ODE at 1 ms / N converges to the model's RK4 solution
// at first order.
TEST(ArmSim, AppliedTorqueAtRestProducesTheModelsAcceleration) {
  const rm::RobotDescription d = description_with_peg();
  Bench b(d);
  rm::RobotModel model(d);
  rm::ModelData md;
  std::mt19937 rng(11);
  double worst = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    const Vector7 q = random_q(rng, d.limits);
    Vector7 tau;
    for (int i = 0; i < 7; ++i) tau[i] = std::uniform_real_distribution<double>(-0.3, 0.3)(rng) * d.limits.tau_max[i];
    const Vector7 ddq_model = model.forward_dynamics(q, Vector7::Zero(), tau, md);
    const double h = 1e-5;
    b.arm->set_q(q);
    b.arm->apply_torques(tau);
    b.step(h);
    Vector7 qa, dqa;
    b.arm->state(qa, dqa);
    const Vector7 ddq_sim = dqa / h;
    const double err = (ddq_sim - ddq_model).norm() / ddq_model.norm();
    worst = std::max(worst, err);
    EXPECT_LT(err, 1e-3) << "trial " << trial << "\nsim   " << ddq_sim.transpose() << "\nmodel "
                         << ddq_model.transpose();
  }
  std::printf("forward dynamics at rest: worst relative error %.2e\n", worst);
}

TEST(ArmSim, MovingArmFollowsTheModelsTrajectoryWithFirstOrderConvergence) {
  const rm::RobotDescription d = description_with_peg();
  rm::RobotModel model(d);
  rm::ModelData md;
  std::mt19937 rng(5);
  const Vector7 q0 = rm::panda_ready_q();
  Vector7 dq0, tau_extra;
  for (int i = 0; i < 7; ++i) {
    dq0[i] = std::uniform_real_distribution<double>(-1.0, 1.0)(rng);
    tau_extra[i] = std::uniform_real_distribution<double>(-0.05, 0.05)(rng) * d.limits.tau_max[i];
  }
  // 1 kHz zero-order-hold controller: tau = g(q) + constant.
  auto control = [&](const Vector7& q) {
    model.gravity(q, md);
    return Vector7(md.g + tau_extra);
  };
  const double T = 0.2;
  // Reference: RK4 on the model with 10 us steps, same ZOH.
  Vector7 q = q0, dq = dq0, tau;
  const double hr = 1e-5;
  for (int k = 0; k < static_cast<int>(std::lround(T / hr)); ++k) {
    if (k % 100 == 0) tau = control(q);
    auto f = [&](const Vector7& qq, const Vector7& vv) { return model.forward_dynamics(qq, vv, tau, md); };
    const Vector7 a1 = f(q, dq), v1 = dq;
    const Vector7 a2 = f(q + 0.5 * hr * v1, dq + 0.5 * hr * a1), v2 = dq + 0.5 * hr * a1;
    const Vector7 a3 = f(q + 0.5 * hr * v2, dq + 0.5 * hr * a2), v3 = dq + 0.5 * hr * a2;
    const Vector7 a4 = f(q + hr * v3, dq + hr * a3), v4 = dq + hr * a3;
    q += hr / 6 * (v1 + 2 * v2 + 2 * v3 + v4);
    dq += hr / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
  }
  ASSERT_GT((q - q0).norm(), 0.5);  // a large motion (about 1 rad)
  std::vector<double> errors;
  for (int sub : {1, 2, 4, 8}) {
    Bench b(d);
    b.arm->set_q(q0, dq0);
    Vector7 qs = q0, dqs = dq0;
    for (int k = 0; k < static_cast<int>(std::lround(T / 1e-3)); ++k) {
      b.arm->apply_torques(control(qs));
      for (int s = 0; s < sub; ++s) b.step(1e-3 / sub);
      b.arm->state(qs, dqs);
    }
    errors.push_back((qs - q).norm());
    std::printf("substeps %d: |q - q_model| after %.1f s = %.3e rad\n", sub, T, errors.back());
  }
  EXPECT_LT(errors[0], 1e-2);
  for (size_t i = 1; i < errors.size(); ++i) {
    const double ratio = errors[i - 1] / errors[i];
    EXPECT_GT(ratio, 1.8);
    EXPECT_LT(ratio, 2.2);
  }
}

TEST(ArmSim, GravityCompensationHoldsTheArmStill) {
  const rm::RobotDescription d = description_with_peg();
  Bench b(d);
  rm::RobotModel model(d);
  rm::ModelData md;
  const Vector7 q0 = rm::panda_ready_q();
  b.arm->set_q(q0);
  const double h = 1e-3;
  double drift = 0.0;
  Vector7 q = q0, dq = Vector7::Zero();
  for (int k = 0; k < 10000; ++k) {  // 10 s
    model.gravity(q, md);  // a 1 kHz controller: g(q) from the model
    b.arm->apply_torques(md.g);
    b.step(h);
    b.arm->state(q, dq);
    drift = std::max(drift, (q - q0).cwiseAbs().maxCoeff());
  }
  std::printf("gravity compensation: max joint drift over 10 s = %.3e rad\n", drift);
  EXPECT_LT(drift, 1e-6);
}

// Free fall of the unactuated arm from a leaning pose for 0.5 s (it gains ~60 J of kinetic
// energy): total energy from the ODE bodies. Drift at the simulator's 1 ms step <= 1 % of the
// peak kinetic energy, and it shrinks with the step (<= 0.15 % at 0.25 ms).
TEST(ArmSim, UnactuatedArmConservesEnergyOverAShortHorizon) {
  const rm::RobotDescription d = description_with_peg();
  for (const double h : {1e-3, 0.25e-3}) {
    Bench b(d);
    Vector7 q0 = rm::panda_ready_q();
    q0[1] = 0.3;  // leaning forward: falls under gravity
    b.arm->set_q(q0);
    const double e0 = b.arm->kinetic_energy() + b.arm->potential_energy();
    double max_ke = 0.0, max_dev = 0.0;
    for (int k = 0; k < static_cast<int>(std::lround(0.5 / h)); ++k) {
      b.step(h);
      const double ke = b.arm->kinetic_energy();
      max_ke = std::max(max_ke, ke);
      max_dev = std::max(max_dev, std::abs(ke + b.arm->potential_energy() - e0));
    }
    std::printf("free fall, h = %.2f ms: max kinetic energy %.3f J, max |E - E0| = %.3e J (%.3f %%)\n", h * 1e3,
                max_ke, max_dev, 100.0 * max_dev / max_ke);
    EXPECT_GT(max_ke, 10.0);  // it really fell
    EXPECT_LT(max_dev, (h > 0.5e-3 ? 1e-2 : 1.5e-3) * max_ke);
  }
}

TEST(ArmSim, CoulombJointFrictionSticksBelowItsLevelAndSlidesAbove) {
  rm::RobotDescription d = description_with_peg();
  d.gravity_O.setZero();  // isolate friction
  JointFriction f;
  f.enabled = true;
  f.coulomb = Vector7::Constant(20.0);  // the other joints stick firmly
  f.coulomb[6] = 0.5;
  ensure_ode_initialized();
  WorldHandle world(dWorldCreate());
  dWorldSetGravity(world.get(), 0, 0, 0);
  ArmSim arm(world.get(), d, f);
  rm::RobotModel model(d);
  rm::ModelData md;
  const Vector7 q0 = rm::panda_ready_q();
  // Joint 7 alone: 0.4 Nm < 0.5 Nm sticks; 1.5 Nm accelerates by (1.5 - 0.5) / M77 (only it moves).
  for (const double t7 : {0.4, 1.5}) {
    arm.set_q(q0);
    Vector7 tau = Vector7::Zero();
    tau[6] = t7;
    arm.apply_torques(tau);
    const double h = 1e-4;
    for (int k = 0; k < 10; ++k) {
      arm.pre_step();
      dWorldStep(world.get(), h);
      arm.post_step();
    }
    Vector7 q, dq;
    arm.state(q, dq);
    if (t7 < 0.5) {
      EXPECT_LT(dq.cwiseAbs().maxCoeff(), 1e-9);
    } else {
      model.mass_matrix(q0, md);
      // With the other joints held by their friction, joint 7 sees its diagonal inertia.
      EXPECT_LT(dq.head<6>().cwiseAbs().maxCoeff(), 1e-9);
      EXPECT_NEAR(dq[6] / (10 * h), (t7 - 0.5) / md.M(6, 6), 1e-3 * (t7 - 0.5) / md.M(6, 6));
    }
  }
  arm.set_q(q0);
}

}  // namespace
}  // namespace sa::sim
