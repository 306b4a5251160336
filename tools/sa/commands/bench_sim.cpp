// `sa bench sim --task T [--duration S] [--substeps N] [--solver step|quickstep] [--json]`
#include "sa/tools/bench_sim.hpp"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "sa/common/error.hpp"
#include "sa/sim/benchmark.hpp"
#include "sa/sim/task.hpp"
#include "sa/tools/command.hpp"

namespace sa::tools {
namespace {

struct BenchSimArgs {
  std::string task = "C";
  double duration = 3.0;
  int substeps = 0;
  bool fixed = false;
  std::string solver = "step";
  bool json = false;
};

std::string case_json(const sim::SimBenchmarkCase& c) {
  return fmt::format(
      "{{\"ticks\": {}, \"us_per_tick\": {:.2f}, \"us_per_tick_p99\": {:.2f}, \"real_time_factor\": {:.1f}, "
      "\"controller_us_per_tick\": {:.2f}, \"real_time_factor_with_controller\": {:.1f}, \"mean_contacts\": {:.2f}, "
      "\"contact_tick_fraction\": {:.3f}, \"final_depth_mm\": {:.3f}, \"max_penetration_um\": {:.3f}}}",
      c.ticks, c.us_per_tick, c.us_per_tick_p99, c.real_time_factor, c.controller_us_per_tick,
      c.real_time_factor_with_controller, c.mean_contacts, c.contact_tick_fraction, c.final_depth * 1e3,
      c.max_penetration * 1e6);
}

void run(const BenchSimArgs& a) {
  const sim::Task task = sim::load_task(a.task);
  sim::SimBenchmarkOptions o;
  if (!(a.duration > 0.0 && a.duration <= 600.0)) throw ConfigError(fmt::format("--duration {} must be in (0, 600] s", a.duration));
  o.duration = a.duration;
  if (a.substeps != 0) {
    if (a.substeps < 1 || a.substeps > 64) throw ConfigError(fmt::format("--substeps {} must be in 1..64", a.substeps));
    o.scene.stepper.substeps = a.substeps;
    o.scene.stepper.max_substeps = std::max(o.scene.stepper.max_substeps, a.substeps);
  }
  if (a.fixed) o.scene.stepper.max_substeps = o.scene.stepper.substeps;
  if (a.solver == "quickstep") {
    o.scene.stepper.type = sim::Stepper::kQuickStep;
  } else if (a.solver != "step") {
    throw ConfigError("--solver '" + a.solver + "' must be step or quickstep");
  }
  const sim::SimBenchmarkResult r = sim::run_sim_benchmark(task, o);
  if (a.json) {
    std::printf("{\"task\": \"%s\", \"solver\": \"%s\", \"substeps\": %d, \"control_period_ms\": %.3f, "
                "\"free_motion\": %s, \"insertion\": %s}\n",
                r.task.c_str(), r.solver.c_str(), r.substeps, 1e3 * o.scene.stepper.control_period,
                case_json(r.free_motion).c_str(), case_json(r.insertion).c_str());
  } else {
    std::printf("follower simulator, task %s, %s, %d substeps per 1 ms tick, %.1f s per case\n", r.task.c_str(),
                r.solver.c_str(), r.substeps, o.duration);
    for (const auto* c : {&r.free_motion, &r.insertion}) {
      std::printf("  %-12s %7.1f us/tick (p99 %6.1f)  %6.1fx real time  | + controller %5.1f us -> %6.1fx | "
                  "contacts %.2f/substep in %3.0f%% of ticks, depth %.2f mm, max penetration %.2f um\n",
                  c->name.c_str(), c->us_per_tick, c->us_per_tick_p99, c->real_time_factor, c->controller_us_per_tick,
                  c->real_time_factor_with_controller, c->mean_contacts, 100.0 * c->contact_tick_fraction,
                  c->final_depth * 1e3, c->max_penetration * 1e6);
    }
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
  c->add_option("--substeps", args->substeps, "Base physics substeps per tick (default: the simulator's)");
  c->add_flag("--fixed-substeps", args->fixed, "Do not raise the substeps for axial impacts");
  c->add_option("--solver", args->solver, "step (dWorldStep, default) or quickstep (dWorldQuickStep)")
      ->capture_default_str();
  c->add_flag("--json", args->json, "One JSON object on stdout");
  c->callback([args] { run(*args); });
}

}  // namespace sa::tools
