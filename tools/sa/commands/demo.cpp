// sa demo: the main job. One shared-autonomy trial on task C with an expert simulated
// operator, the real deployment path: processes over DDS laid out as the two PCs run
// them (a leader process and a follower process, each one real-time loop, and the
// rest), in real time, recorded like a data-collection session (two cameras, every
// topic) and exported to a training file. Output in runs/<timestamp>/.
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "sa/common/paths.hpp"
#include "sa/exporter/export_hdf5.hpp"
#include "sa/launcher/launcher.hpp"
#include "sa/study/trial_runner.hpp"
#include "sa/tools/checks.hpp"
#include "sa/tools/command.hpp"

namespace {

struct Args {
  std::string method = "shared", task = "C", level = "expert";
  uint64_t seed = 1;
  double time_limit = 60.0;
  std::string out;
  bool no_record = false;
};

std::string timestamp() {
  std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y%m%d-%H%M%S", std::localtime(&t));
  return buf;
}

void setup(CLI::App& app) {
  auto a = std::make_shared<Args>();
  auto* c = app.add_subcommand("demo", "The main job: one shared-autonomy trial in real time on the simulator");
  c->add_option("--method", a->method, "unilateral | bilateral | shared (default shared)")
      ->check(CLI::IsMember({"unilateral", "bilateral", "shared"}));
  c->add_option("--task", a->task, "Task (default C)")->check(sa::tools::known_task());
  c->add_option("--operator", a->level, "novice | intermediate | expert (default expert)")
      ->check(CLI::IsMember({"novice", "intermediate", "expert"}));
  c->add_option("--seed", a->seed, "Trial seed (default 1)")->check(sa::tools::uint_in());
  c->add_option("--time-limit", a->time_limit, "Seconds before the operator gives up (default 60)")
      ->check(sa::tools::number_in(0, 3600, true));
  c->add_option("--out", a->out, "Output directory (default runs/<timestamp>)");
  c->add_flag("--no-record", a->no_record, "No cameras, no recording.mcap / episodes.h5");
  c->callback([a] {
    const std::string dir = a->out.empty() ? sa::project_path("runs/" + timestamp()) : a->out;
    std::filesystem::create_directories(dir);
    std::printf("SharedAssembly demo: %s trial on task %s with an %s simulated operator, seed %llu (real time over DDS: "
                "leader and follower processes as on the two PCs, and the rest; `./sa demo --seed N` for another trial)\noutput: %s\n",
                a->method.c_str(), a->task.c_str(), a->level.c_str(), static_cast<unsigned long long>(a->seed),
                dir.c_str());
    sa::launcher::LaunchOptions o;
    o.file = sa::project_path("deployment/sim_trial.yaml");
    o.vars = {{"executor", "realtime"},      {"method", a->method},
              {"task", a->task},             {"operator", a->level},
              {"seed", std::to_string(a->seed)}, {"live", "true"},
              {"time_limit_s", std::to_string(a->time_limit)}, {"result_file", dir + "/trial.json"}};
    const std::string mcap = dir + "/recording.mcap", h5 = dir + "/episodes.h5";
    if (!a->no_record) {
      o.vars["recording"] = "true";
      o.vars["record"] = mcap;
    }
    o.duration_s = a->time_limit + 20.0;
    o.log_dir = dir;
    o.quiet_children = true;
    o.passthrough_marker = "[trial]";
    o.status_interval_s = 0.0;
    int rc = sa::launcher::launch(o);
    std::ifstream in(dir + "/trial.json");
    std::stringstream ss;
    ss << in.rdbuf();
    if (ss.str().empty()) {
      std::fprintf(stderr, "demo: no trial result (launcher exit %d); logs in %s\n", rc, dir.c_str());
      sa::tools::set_exit_code(1);
      return;
    }
    const auto r = sa::study::parse_trial_json(ss.str());
    std::printf("\nresult: %s  t_move %.2f s  t_insert %s  t_entire %.2f s  final depth %.2f mm  max force %.1f N\n",
                r.success ? "SUCCESS" : ("FAILED (" + r.failure_reason + ")").c_str(), r.t_move_s,
                r.t_insert_s < 0 ? "-" : (std::to_string(r.t_insert_s).substr(0, 5) + " s").c_str(), r.t_entire_s,
                r.final_depth_mm, r.max_contact_force_n);
    std::string files = "trial.json, one log per process";
    if (!a->no_record) {
      try {
        const auto rep = sa::exporter::export_hdf5(mcap, h5);
        for (const auto& e : rep.episodes) {
          std::printf("episode %u: %.2f s, %llu control ticks, %llu + %llu camera frames -> %s%s\n", e.index,
                      e.duration_s, static_cast<unsigned long long>(e.control_ticks),
                      static_cast<unsigned long long>(e.samples.count("images/left") ? e.samples.at("images/left") : 0),
                      static_cast<unsigned long long>(e.samples.count("images/right") ? e.samples.at("images/right") : 0),
                      h5.c_str(), e.group.c_str());
        }
        for (const auto& w : rep.warnings) std::printf("export: %s\n", w.c_str());
        files += ", recording.mcap (MCAP: Foxglove, `sa recording info`), episodes.h5";
      } catch (const std::exception& e) {
        std::fprintf(stderr, "demo: export of %s failed: %s\n", mcap.c_str(), e.what());
        rc = rc == 0 ? 1 : rc;
      }
    }
    std::printf("output: %s (%s)\n", dir.c_str(), files.c_str());
    sa::tools::set_exit_code(rc == 0 ? 0 : rc);
  });
}

}  // namespace

SA_COMMAND(demo, 5, setup);
