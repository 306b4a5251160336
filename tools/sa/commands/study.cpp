// sa study: the user-study protocol with simulated operators, metrics and report.
#include <unistd.h>

#include <cstdio>

#include "sa/common/error.hpp"
#include "sa/study/study_runner.hpp"
#include "sa/tools/checks.hpp"
#include "sa/tools/command.hpp"

namespace {

std::string self_exe() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  buf[n > 0 ? n : 0] = '\0';
  return buf;
}

struct Args {
  std::string participants, tasks, methods, out;
  int reps = -1;
  uint64_t seed = 1;
  int jobs = 2;
  bool quick = false;
  bool report_only = false;
  double time_limit = 60.0;
  std::vector<std::string> sets;
};

void setup(CLI::App& app) {
  auto a = std::make_shared<Args>();
  auto* c = app.add_subcommand("study", "Run the user study (SPEC §5) with simulated operators; writes trials.csv, summary.json, report.md");
  c->add_option("--participants", a->participants, "Participants per level (default novice:11,intermediate:10,expert:8)")
      ->check(CLI::Validator(
          [](std::string& s) {
            try {
              sa::study::parse_participants(s);
            } catch (const sa::ConfigError& e) {
              return std::string(e.what());
            }
            return std::string();
          },
          ""));
  c->add_option("--tasks", a->tasks, "Tasks (default A,B,C,D,E,F)")->check(sa::tools::known_tasks());
  c->add_option("--methods", a->methods, "Methods (default unilateral,bilateral,shared)")
      ->check(CLI::Validator(
          [](std::string& s) {
            const auto methods = sa::study::split_list(s);
            if (methods.empty()) return std::string("needs at least one method (unilateral, bilateral, shared)");
            for (const auto& m : methods) {
              if (std::string e = sa::study::check_method(m); !e.empty()) return e;
            }
            return std::string();
          },
          ""));
  c->add_option("--reps", a->reps, "Repetitions per participant, task and method (default 3)")
      ->check(sa::tools::int_in(1, 100));
  c->add_option("--seed", a->seed, "Study seed (default 1)")->check(sa::tools::uint_in());
  c->add_option("--jobs", a->jobs, "Worker processes (default 2)")->check(sa::tools::int_in(1, 64));
  c->add_option("--time-limit", a->time_limit, "Seconds per trial (default 60)")
      ->check(sa::tools::number_in(0, 3600, true));
  c->add_option("--out", a->out, "Output directory (re-running with it resumes)")->required();
  c->add_flag("--quick", a->quick, "Small preset: 2 participants per level, tasks A,C,F, 1 repetition");
  c->add_flag("--report-only", a->report_only, "Only rebuild the report from DIR/trials.csv");
  c->add_option("--set", a->sets,
                "Deployment variable of every trial: key=value (repeatable), e.g. --set allocator_policy=jam_aware");
  c->callback([a] {
    sa::study::StudyRun run;
    if (a->quick) {
      run.config.participants = {{"novice", 2}, {"intermediate", 2}, {"expert", 2}};
      run.config.tasks = {"A", "C", "F"};
      run.config.reps = 1;
    }
    if (!a->participants.empty()) run.config.participants = sa::study::parse_participants(a->participants);
    if (!a->tasks.empty()) run.config.tasks = sa::study::split_list(a->tasks);
    if (!a->methods.empty()) run.config.methods = sa::study::split_list(a->methods);
    if (a->reps > 0) run.config.reps = a->reps;
    run.config.seed = a->seed;
    run.config.time_limit_s = a->time_limit;
    run.config.vars = sa::study::parse_var_assignments(a->sets);
    run.out_dir = a->out;
    run.jobs = a->jobs;
    run.self_exe = self_exe();
    sa::study::StudyOutcome o;
    if (a->report_only && sa::study::read_trials(run.out_dir + "/trials.csv").empty()) {
      throw sa::ConfigError("--report-only: " + run.out_dir + " holds no trials (no trials.csv, or an empty one); "
                            "run the study into it first");
    }
    if (!a->report_only) {
      const auto plan = sa::study::plan_study(run.config);
      std::fprintf(stderr, "study: %zu trials (%d workers) -> %s\n", plan.size(), run.jobs, run.out_dir.c_str());
      o = sa::study::run_study(run);
    }
    const std::string report = sa::study::write_report(run.out_dir, run.config, a->report_only ? nullptr : &o);
    std::printf("report: %s\n", report.c_str());
    if (!a->report_only) {
      std::printf("ran %d trials in %.1f s wall (%.1f s simulated, %.1fx real time over %d workers)%s\n", o.ran, o.wall_s,
                  o.sim_s, o.wall_s > 0 ? o.sim_s / o.wall_s : 0.0, run.jobs,
                  o.failed_to_run ? (", " + std::to_string(o.failed_to_run) + " did not complete").c_str() : "");
    }
    sa::tools::set_exit_code(o.failed_to_run > 0 ? 1 : 0);
  });
}

}  // namespace

SA_COMMAND(study, 31, setup);
