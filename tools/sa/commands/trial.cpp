// sa trial: one trial of the full graph with a simulated operator (lockstep by default).
#include <cstdio>

#include "sa/study/trial_runner.hpp"
#include "sa/tools/checks.hpp"
#include "sa/tools/command.hpp"

namespace {

void setup(CLI::App& app) {
  auto spec = std::make_shared<sa::study::TrialSpec>();
  auto json = std::make_shared<bool>(false);
  auto* c = app.add_subcommand("trial", "Run one peg-in-hole trial with a simulated operator (lockstep by default)");
  c->add_option("--task", spec->task, "Task (sim/tasks/<T>.yaml), default C")->check(sa::tools::known_task());
  c->add_option("--method", spec->method, "unilateral | bilateral | shared")
      ->check(CLI::IsMember({"unilateral", "bilateral", "shared"}));
  c->add_option("--operator", spec->level, "novice | intermediate | expert")
      ->check(CLI::IsMember({"novice", "intermediate", "expert"}));
  c->add_option("--participant", spec->participant, "Participant number within the level (default 0)")
      ->check(sa::tools::uint_in(999));
  c->add_option("--seed", spec->seed, "Trial seed (default 1)")->check(sa::tools::uint_in());
  c->add_option("--study-seed", spec->study_seed, "Seed that draws the participant (default 1)")
      ->check(sa::tools::uint_in());
  c->add_option("--time-limit", spec->time_limit_s, "Seconds before the operator gives up (default 60)")
      ->check(sa::tools::number_in(0, 3600, true));
  c->add_flag("--realtime", spec->realtime, "Run on wall-clock time instead of lockstep");
  c->add_option("--record", spec->record_file, "Record the trial to this MCAP file");
  c->add_option("--trace", spec->trace_file, "Write a CSV trace of the trial (100 Hz; --set trace_period_ms=1 for every tick)");
  c->add_option("--deployment", spec->deployment, "Graph to run (default deployment/sim_trial.yaml)");
  auto sets = std::make_shared<std::vector<std::string>>();
  c->add_option("--set", *sets,
                "Deployment variable: key=value (repeatable), e.g. --set allocator_policy=jam_aware, "
                "--set force_limit_n=60");
  c->add_flag("--json", *json, "Print the result as JSON only");
  c->callback([spec, json, sets] {
    for (const auto& [k, v] : sa::study::parse_var_assignments(*sets)) spec->extra_vars[k] = v;
    const auto r = sa::study::run_trial(*spec);
    if (*json) {
      std::printf("%s\n", r.json.c_str());
    } else {
      std::printf("task %s, %s, %s operator (participant %u, seed %llu): %s\n", spec->task.c_str(), spec->method.c_str(),
                  spec->level.c_str(), spec->participant, static_cast<unsigned long long>(spec->seed),
                  r.success ? "SUCCESS" : ("FAILED (" + r.failure_reason + ")").c_str());
      std::printf("  t_move %.2f s, t_insert %s, t_entire %.2f s, final depth %.2f mm, max contact force %.1f N\n",
                  r.t_move_s, r.t_insert_s < 0 ? "-" : (std::to_string(r.t_insert_s).substr(0, 5) + " s").c_str(),
                  r.t_entire_s, r.final_depth_mm, r.max_contact_force_n);
      std::printf("  %.2f s simulated in %.2f s wall (%.1fx real time)\n", r.sim_time_s, r.wall_time_s,
                  r.wall_time_s > 0 ? r.sim_time_s / r.wall_time_s : 0.0);
      if (!spec->record_file.empty()) {
        std::printf("  recorded to %s (two 30 fps cameras and every topic; `sa recording info %s`, "
                    "`sa export %s --hdf5 episodes.h5`)\n",
                    spec->record_file.c_str(), spec->record_file.c_str(), spec->record_file.c_str());
      }
    }
  });
}

}  // namespace

SA_COMMAND(trial, 30, setup);
