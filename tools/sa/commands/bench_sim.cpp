// `sa bench sim --task T [--duration S] [--substeps N | --contact-substeps M] [--solver step|quickstep]
//                [--contacts reduced|ode] [--json]`
#include "sa/tools/bench_sim.hpp"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "sa/common/error.hpp"
#include "sa/bench/sim.hpp"
#include "sa/task/task.hpp"
#include "sa/tools/command.hpp"

namespace sa::tools {
namespace {

struct BenchSimArgs {
  std::string task = "C";
  double duration = 3.0;
  int substeps = 0;
  int contact_substeps = 0;
  std::string solver = "step";
  std::string contacts = "reduced";
  bool json = false;
};

nlohmann::ordered_json case_json(const sim::SimBenchmarkCase& c) {
  return {{"ticks", c.ticks},
          {"us_per_tick", c.us_per_tick},
          {"wall_us_per_tick", c.wall_us_per_tick},
          {"wall_us_per_tick_p99", c.us_per_tick_p99},
          {"real_time_factor", c.real_time_factor},
          {"mean_substeps", c.mean_substeps},
          {"controller_us_per_tick", c.controller_us_per_tick},
          {"real_time_factor_with_controller", c.real_time_factor_with_controller},
          {"mean_contacts", c.mean_contacts},
          {"contact_tick_fraction", c.contact_tick_fraction},
          {"final_depth_mm", c.final_depth * 1e3},
          {"max_penetration_um", c.max_penetration * 1e6},
          {"max_radial_penetration_um", c.max_radial_penetration * 1e6},
          {"unconverged_contact_solves", c.unconverged_solves},
          {"diverged", c.diverged}};
}

void run(const BenchSimArgs& a) {
  const task::Task task = task::load_task(a.task);
  sim::SimBenchmarkOptions o;
  if (!(a.duration > 0.0 && a.duration <= 600.0)) throw ConfigError(fmt::format("--duration {} must be in (0, 600] s", a.duration));
  o.duration = a.duration;
  auto& st = o.scene.stepper;
  if (a.substeps < 0 || a.substeps > 64 || a.contact_substeps < 0 || a.contact_substeps > 64) {
    throw ConfigError(fmt::format("--substeps {} / --contact-substeps {} must be in 1..64", a.substeps, a.contact_substeps));
  }
  if (a.substeps > 0) {
    st.substeps = st.contact_substeps = st.max_substeps = a.substeps;
  } else if (a.contact_substeps > 0) {
    st.contact_substeps = std::max(a.contact_substeps, st.substeps);
    st.max_substeps = std::max(st.max_substeps, st.contact_substeps);
  }
  if (a.solver == "quickstep") {
    o.scene.stepper.type = sim::Stepper::kQuickStep;
  } else if (a.solver != "step") {
    throw ConfigError("--solver '" + a.solver + "' must be step or quickstep");
  }
  o.scene.contact.solver = sim::parse_contact_solver(a.contacts);
  // ODE's contact joints act on one rigid body: the peg rigid on the hand (as `sa sim probe`).
  if (o.scene.contact.solver == sim::ContactSolver::kOdeJoints) o.scene.gripper.compliant = false;
  const sim::SimBenchmarkResult r = sim::run_sim_benchmark(task, o);
  if (a.json) {
    // The task may be a path: the library escapes it.
    const nlohmann::ordered_json j = {
        {"task", r.task},
        {"solver", r.solver},
        {"contacts", std::string(sim::to_string(o.scene.contact.solver))},
        {"substeps", r.substeps},
        {"contact_substeps", st.contact_substeps},
        {"max_substeps", st.max_substeps},
        {"control_period_ms", 1e3 * st.control_period},
        {"free_motion", case_json(r.free_motion)},
        {"insertion", case_json(r.insertion)},
        {"anchor",
         {{"what", fmt::format("bare ODE arm + {} contact joints, one step per tick", r.anchor.contacts)},
          {"dWorldStep_us_per_tick", r.anchor.step_us_per_tick},
          {"dWorldQuickStep_us_per_tick", r.anchor.quickstep_us_per_tick}}},
        {"insertion_over_anchor", r.insertion.us_per_tick / r.anchor.step_us_per_tick}};
    std::printf("%s\n", j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
  } else {
    std::printf("follower simulator, task %s, %s, %s contacts, substeps per 1 ms tick: %d free, %d in contact, up to %d "
                "at impacts; %.1f s per case\n",
                r.task.c_str(), r.solver.c_str(), std::string(sim::to_string(o.scene.contact.solver)).c_str(), r.substeps,
                st.contact_substeps, st.max_substeps, o.duration);
    for (const auto* c : {&r.free_motion, &r.insertion}) {
      std::printf("  %-12s %7.1f us/tick CPU (wall %.1f, p99 %.1f)  %6.1fx real time, %.2f substeps/tick | "
                  "+ controller %5.1f us -> %6.1fx | contacts %.2f in %3.0f%% of ticks, depth %.2f mm, "
                  "max penetration %.2f um (radial %.2f um)%s\n",
                  c->name.c_str(), c->us_per_tick, c->wall_us_per_tick, c->us_per_tick_p99, c->real_time_factor,
                  c->mean_substeps, c->controller_us_per_tick,
                  c->real_time_factor_with_controller, c->mean_contacts, 100.0 * c->contact_tick_fraction,
                  c->final_depth * 1e3, c->max_penetration * 1e6, c->max_radial_penetration * 1e6,
                  c->diverged ? "  DIVERGED (stopped)" : "");
    }
    std::printf("  anchor       bare ODE arm + %d contact joints, one step per tick: dWorldStep %.1f us, "
                "dWorldQuickStep(20) %.1f us (SPEC §9 quotes ~36 / ~20 us for this kind of machine); "
                "insertion / anchor = %.2f\n",
                r.anchor.contacts, r.anchor.step_us_per_tick, r.anchor.quickstep_us_per_tick,
                r.insertion.us_per_tick / r.anchor.step_us_per_tick);
  }
  set_exit_code(0);
}

}  // namespace

void add_bench_sim(CLI::App& bench) {
  auto args = std::make_shared<BenchSimArgs>();
  auto* c = bench.add_subcommand("sim", "Follower simulator: us per 1 ms tick and real-time factor, free motion and "
                                        "contact-rich insertion (arm + peg + hole)");
  c->add_option("--task", args->task, "Task name or path")->capture_default_str();
  c->add_option("--duration", args->duration, "Simulated seconds per case")->capture_default_str();
  c->add_option("--substeps", args->substeps,
                 "Fixed physics substeps per 1 ms tick (default: adaptive, 1 free / 1 in contact / up to 16 at impacts)");
  c->add_option("--contact-substeps", args->contact_substeps, "Adaptive: substeps in contact (default 1)");
  c->add_option("--solver", args->solver, "step (dWorldStep, default) or quickstep (dWorldQuickStep)")
      ->capture_default_str();
  c->add_option("--contacts", args->contacts,
                "reduced (contact LCP in the arm's joint space, default) or ode (ODE contact joints in the world LCP)")
      ->capture_default_str();
  c->add_flag("--json", args->json, "One JSON object on stdout");
  c->callback([args] { run(*args); });
}

}  // namespace sa::tools
