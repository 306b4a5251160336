#include "sa/bench/sim.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <ctime>
#include <numbers>
#include <vector>

#include "sa/common/error.hpp"
#include "sa/sim/probe.hpp"

namespace sa::sim {
namespace {

using Clock = std::chrono::steady_clock;

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
namespace rm = robot_model;

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<ptrdiff_t>(k), v.end());
  return v[k];
}

// Joint impedance with the model's gravity and Coriolis terms (SPEC §3 follower law),
// D = 2 sqrt(K m_eff) with m_eff = diag M(q). (The vendor's D gains assume the real arm's
// reflected rotor inertia, which the rigid-link model lacks; at 1 kHz they are unstable on
// the light distal links.)
struct JointImpedance {
  rm::Vector7 K, D;
  explicit JointImpedance(const rm::Matrix7& M) {
    K << 600, 600, 600, 600, 250, 150, 50;
    D = 2.0 * (K.cwiseProduct(M.diagonal())).cwiseSqrt();
  }
};

template <typename Control>
SimBenchmarkCase run_case(const char* name, FollowerScene& scene, int ticks, Control&& control) {
  if (ticks < 1) ticks = 1;
  SimBenchmarkCase c;
  c.name = name;
  std::vector<double> tick_us;
  tick_us.reserve(static_cast<size_t>(ticks));
  double ctrl_s = 0.0, contacts = 0.0, substeps = 0.0;
  int contact_ticks = 0;
  rm::Vector7 tau;
  // The thread's CPU clock is a system call of ~2 us on a VM: read once around the loop; the
  // controller's share is taken off with the (vDSO, ~30 ns) monotonic clock.
  const auto unconverged0 = scene.world().contacts().unconverged_solves();
  const double cpu0 = thread_cpu_seconds();
  for (int k = 0; k < ticks; ++k) {
    const auto t0 = Clock::now();
    control(k, scene.robot(), tau);
    const auto t1 = Clock::now();
    scene.tick(tau);
    const auto t2 = Clock::now();
    ctrl_s += std::chrono::duration<double>(t1 - t0).count();
    substeps += scene.world().tick_substeps();
    tick_us.push_back(std::chrono::duration<double, std::micro>(t2 - t1).count());
    const int n = scene.ground_truth().contact_count;
    contacts += n;
    contact_ticks += n > 0;
    c.max_penetration = std::max(c.max_penetration, scene.ground_truth().max_penetration);
    c.max_radial_penetration = std::max(c.max_radial_penetration, scene.ground_truth().max_radial_penetration);
    // Stop before an unstable solver (QuickStep with few iterations) drives ODE into NaNs,
    // which it answers with an internal assertion that aborts the process.
    if (!scene.robot().dq.allFinite() || scene.robot().dq.cwiseAbs().maxCoeff() > 50.0) {
      c.diverged = true;
      ticks = k + 1;
      break;
    }
  }
  const double cpu_s = thread_cpu_seconds() - cpu0;
  c.unconverged_solves = static_cast<long>(scene.world().contacts().unconverged_solves() - unconverged0);
  double sum = 0.0;
  for (double x : tick_us) sum += x;
  c.ticks = ticks;
  c.wall_us_per_tick = sum / ticks;
  c.us_per_tick = 1e6 * std::max(0.0, cpu_s - ctrl_s) / ticks;
  c.mean_substeps = substeps / ticks;
  c.us_per_tick_p99 = percentile(tick_us, 0.99);
  c.controller_us_per_tick = 1e6 * ctrl_s / ticks;
  const double period_us = 1e6 * scene.world().stepper().control_period;
  c.real_time_factor = period_us / c.us_per_tick;
  c.real_time_factor_with_controller = period_us / (c.us_per_tick + c.controller_us_per_tick);
  c.mean_contacts = contacts / ticks;
  c.contact_tick_fraction = static_cast<double>(contact_ticks) / ticks;
  c.final_depth = scene.ground_truth().insertion_depth;
  return c;
}

// See SimBenchmarkAnchor.
double anchor_us_per_tick(const FollowerScene& scene, const rm::Vector7& q, Stepper type, int ticks) {
  WorldHandle world(dWorldCreate());
  const rm::RobotDescription& d = scene.description();
  dWorldSetGravity(world.get(), d.gravity_O.x(), d.gravity_O.y(), d.gravity_O.z());
  dWorldSetERP(world.get(), 0.2);
  dWorldSetCFM(world.get(), 1e-10);
  dWorldSetQuickStepNumIterations(world.get(), 20);
  JointGroupHandle group(dJointGroupCreate(0));
  ArmSim arm(world.get(), d);
  arm.set_q(q);
  rm::RobotModel model(d);
  rm::ModelData md;
  model.gravity(q, md);
  arm.apply_torques(md.g);
  const double h = scene.world().stepper().control_period;
  // The contacts, fixed in place: only creating the joints is part of each timed tick.
  std::array<dContact, 8> contacts{};
  const Eigen::Isometry3d T = arm.ee_pose();
  for (size_t i = 0; i < contacts.size(); ++i) {
    const double phi = std::numbers::pi * static_cast<double>(i) / 4.0;
    const Eigen::Vector3d radial(std::cos(phi), std::sin(phi), 0.0);
    const Eigen::Vector3d p = T * Eigen::Vector3d(0.02 * radial);
    const Eigen::Vector3d n = i % 2 == 0 ? Eigen::Vector3d(T.linear() * -radial) : Eigen::Vector3d(T.linear().col(2));
    dContact& c = contacts[i];
    for (int j = 0; j < 3; ++j) {
      c.geom.pos[j] = p[j];
      c.geom.normal[j] = n[j];
    }
    c.surface = contact_surface(ContactModel{}, h);
  }
  const double cpu0 = thread_cpu_seconds();
  for (int k = 0; k < ticks; ++k) {
    for (const dContact& c : contacts) {
      dJointAttach(dJointCreateContact(world.get(), group.get(), &c), arm.link_body(kDof - 1), nullptr);
    }
    arm.pre_step();
    if (type == Stepper::kStep) {
      dWorldStep(world.get(), h);
    } else {
      dWorldQuickStep(world.get(), h);
    }
    arm.post_step();
    dJointGroupEmpty(group.get());
  }
  return 1e6 * (thread_cpu_seconds() - cpu0) / ticks;
}

}  // namespace

SimBenchmarkResult run_sim_benchmark(const Task& task, const SimBenchmarkOptions& o) {
  if (!(o.duration > 0.0)) throw ConfigError("bench sim: duration must be > 0");
  SimBenchmarkResult res;
  res.task = task.name;
  res.substeps = o.scene.stepper.substeps;
  res.solver = o.scene.stepper.type == Stepper::kStep ? "dWorldStep" : "dWorldQuickStep";
  const double dt = o.scene.stepper.control_period;
  const int ticks = static_cast<int>(std::lround(o.duration / dt));

  // Free motion around a pose with the peg 100 mm above the mouth, tool axis along -z_H
  // (0.1 rad joint sinusoids keep it clear of the fixture).
  FollowerScene scene(task, o.scene);
  rm::RobotModel model(scene.description());
  rm::ModelData md;
  rm::Vector7 q_start;
  const Eigen::Isometry3d above = probe_pose(Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), 0.10);
  if (!scene.solve_ik(above, rm::panda_ready_q(), q_start)) {
    throw ConfigError("bench sim: the hole of task " + task.name + " is not reachable with the tool axis vertical");
  }

  // Free motion: joint impedance around q_start, 0.1 rad sinusoids, 0.5-1.1 Hz.
  {
    scene.set_q(q_start);
    model.mass_matrix(q_start, md);
    const JointImpedance ji(md.M);
    res.free_motion = run_case("free_motion", scene, ticks, [&](int k, const RobotTruth& r, rm::Vector7& tau) {
      const double t = k * dt;
      rm::Vector7 qd, dqd;
      for (int i = 0; i < 7; ++i) {
        const double w = 2.0 * std::numbers::pi * (0.5 + 0.1 * i);
        qd[i] = q_start[i] + 0.1 * std::sin(w * t);
        dqd[i] = 0.1 * w * std::cos(w * t);
      }
      model.update(r.q, r.dq, md);
      tau = ji.K.cwiseProduct(qd - r.q) + ji.D.cwiseProduct(dqd - r.dq) + md.c + md.g;
    });
  }

  // Insertion: Cartesian impedance at the EE in the hole frame; the peg starts 1 mm inside
  // the mouth, is pressed against the +x wall, pushed down and rocked.
  {
    rm::Vector7 q0;
    const Eigen::Isometry3d start = probe_pose(Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), -1e-3);
    if (!scene.solve_ik(start, q_start, q0)) {
      throw ConfigError("bench sim: no inverse kinematics for the insertion start of task " + task.name);
    }
    scene.set_q(q0);
    const Eigen::Matrix3d R_OH = task.O_T_H.linear();
    const Eigen::Isometry3d O_T_cmd = task.O_T_H * start;
    const double k_lat = 2000.0, d_lat = 80.0, k_rot = 50.0, d_rot = 2.0, d_ax = 200.0;
    const rm::Vector7 d_null = rm::Vector7::Constant(2.0);
    res.insertion = run_case("insertion", scene, ticks, [&](int k, const RobotTruth& r, rm::Vector7& tau) {
      const double t = k * dt;
      model.update(r.q, r.dq, md);
      const Eigen::Isometry3d& T = md.O_T[8];
      const Eigen::Matrix<double, 6, 1> V = md.J_O * r.dq;
      const Eigen::Vector3d e_H = R_OH.transpose() * (O_T_cmd.translation() - T.translation());
      const Eigen::Vector3d v_H = R_OH.transpose() * V.head<3>();
      Eigen::Vector3d f_H(k_lat * e_H.x() - d_lat * v_H.x() + o.lateral_preload, k_lat * e_H.y() - d_lat * v_H.y(),
                          -o.push_force - d_ax * v_H.z());
      const double ph = 2.0 * std::numbers::pi * o.wiggle_hz * t;
      const Eigen::Vector3d wiggle_H(o.wiggle_moment * std::sin(ph), o.wiggle_moment * std::sin(1.5 * ph + 0.5), 0.0);
      const Eigen::Vector3d m_O =
          k_rot * rm::rotation_error(O_T_cmd.linear(), T.linear()) - d_rot * V.tail<3>() + R_OH * wiggle_H;
      Eigen::Matrix<double, 6, 1> F;
      F << R_OH * f_H, m_O;
      tau = md.J_O.transpose() * F + md.c + md.g - d_null.cwiseProduct(r.dq);
    });
    res.anchor.step_us_per_tick = anchor_us_per_tick(scene, q0, Stepper::kStep, ticks);
    res.anchor.quickstep_us_per_tick = anchor_us_per_tick(scene, q0, Stepper::kQuickStep, ticks);
  }
  return res;
}

}  // namespace sa::sim
