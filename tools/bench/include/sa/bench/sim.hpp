#pragma once
// `sa bench sim`: cost of the follower simulator per 1 ms control tick, on the full
// FollowerScene (7-body arm + peg + hole), for
//   free motion:   the arm tracks a joint-space sinusoid above the hole (joint impedance +
//                  model gravity/Coriolis), no contact;
//   insertion:     a Cartesian impedance controller (model J, g, c) holds the peg on the hole
//                  axis with a lateral preload against the bore wall, pushes it down and rocks
//                  it (wiggle moment), so that 2-8 contacts are active most of the time.
// Only FollowerScene::tick() is timed for "sim"; the controller's model evaluation is timed
// separately ("controller"). "sim" is the thread's CPU time of the loop (robust on a shared
// machine) less the controller's time; the wall-clock mean and p99 of the ticks are reported
// too. Real-time factor = control period / CPU time per tick.
#include <string>

#include "sa/sim/follower_scene.hpp"

namespace sa::sim {

struct SimBenchmarkOptions {
  double duration = 3.0;             // s simulated per scenario
  FollowerSceneConfig scene{};       // stepper (substeps, solver) and contact model
  double push_force = 15.0;          // N, insertion scenario
  double lateral_preload = 5.0;      // N, toward +x_H
  double wiggle_moment = 0.5;        // Nm amplitude about x_H and y_H
  double wiggle_hz = 2.0;
};

struct SimBenchmarkCase {
  std::string name;
  int ticks = 0;
  double us_per_tick = 0.0;          // FollowerScene::tick, mean thread CPU time
  double us_per_tick_p99 = 0.0;      // p99 of the per-tick wall-clock time
  double wall_us_per_tick = 0.0;     // mean wall-clock time
  double mean_substeps = 0.0;        // physics substeps per tick (adaptive)
  double controller_us_per_tick = 0.0;
  double real_time_factor = 0.0;     // control period / us_per_tick (sim only)
  double real_time_factor_with_controller = 0.0;
  double mean_contacts = 0.0;        // contact joints per substep
  double contact_tick_fraction = 0.0;  // ticks with at least one contact
  double final_depth = 0.0;          // m
  double max_penetration = 0.0;      // m, geometric, any feature
  double max_radial_penetration = 0.0;  // m, bore wall / peg side contacts
  bool diverged = false;             // stopped: a joint rate exceeded 50 rad/s (unstable solver)
  long unconverged_solves = 0;       // reduced contact solver: LCP solves that hit the iteration cap
};

// The anchor measured in the same run (SPEC §9's reference point): the bare ODE arm (the same
// 7 bodies and hinges, gravity-compensated) with 8 contact joints on its last body, created
// every tick at fixed points of a ring at the EE (4 radial, 4 axial normals, the scene's
// contact softness and friction, zero depth), one world step per 1 ms tick, no collider, no
// outputs. It shows what the machine does right now, so runs on a busy or quiet host compare.
struct SimBenchmarkAnchor {
  int contacts = 8;
  double step_us_per_tick = 0.0;       // dWorldStep, mean thread CPU time
  double quickstep_us_per_tick = 0.0;  // dWorldQuickStep, 20 iterations
};

struct SimBenchmarkResult {
  std::string task;
  int substeps = 0;
  std::string solver;
  SimBenchmarkCase free_motion, insertion;
  SimBenchmarkAnchor anchor;
};

SimBenchmarkResult run_sim_benchmark(const Task& task, const SimBenchmarkOptions& options = {});

}  // namespace sa::sim
