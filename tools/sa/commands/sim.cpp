// `sa sim`: the follower simulator's physics from the command line.
//   sa sim probe --task T --offset-mm DX,DY --tilt-deg RX,RY --push-n F --duration S [--json]
//   sa sim tasks [--json]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "sa/common/error.hpp"
#include "sa/sim/probe.hpp"
#include "sa/sim/task.hpp"
#include "sa/tools/command.hpp"

namespace {

// "a,b" -> 2 finite numbers, or a ConfigError naming the option.
Eigen::Vector2d parse_pair(const std::string& text, const std::string& option, const char* unit) {
  std::vector<double> v;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t end = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, end - start);
    char* stop = nullptr;
    const double x = std::strtod(item.c_str(), &stop);
    if (item.find_first_not_of(" \t") == std::string::npos || std::string(stop).find_first_not_of(" \t") != std::string::npos ||
        !std::isfinite(x)) {
      throw sa::ConfigError(fmt::format("{} '{}': '{}' is not a number; expected two comma-separated values in {}",
                                        option, text, item, unit));
    }
    v.push_back(x);
    start = end + 1;
  }
  if (v.size() != 2) {
    throw sa::ConfigError(fmt::format("{} '{}': got {} values, expected 2 comma-separated values in {}", option, text,
                                      v.size(), unit));
  }
  return {v[0], v[1]};
}

// --substeps N: fixed N (no adaptation); --contact-substeps M: adaptive with M in contact.
void apply_substeps(sa::sim::StepperConfig& st, int fixed, int contact) {
  if (fixed < 0 || fixed > 64 || contact < 0 || contact > 64) {
    throw sa::ConfigError(fmt::format("--substeps {} / --contact-substeps {} must be in 1..64", fixed, contact));
  }
  if (fixed > 0) {
    st.substeps = st.contact_substeps = st.max_substeps = fixed;
  } else if (contact > 0) {
    st.contact_substeps = std::max(contact, st.substeps);
    st.max_substeps = std::max(st.max_substeps, st.contact_substeps);
  }
}

struct ProbeArgs {
  std::string task = "C";
  std::string offset = "0,0";
  std::string tilt = "0,0";
  double push = 15.0;
  double duration = 3.0;
  double friction = -1.0;
  int substeps = 0;
  int contact_substeps = 0;
  std::string contacts = "reduced";
  bool json = false;
};

void run_probe_command(const ProbeArgs& a) {
  const sa::sim::Task task = sa::sim::load_task(a.task);
  sa::sim::ProbeOptions o;
  o.offset = parse_pair(a.offset, "--offset-mm", "mm") * 1e-3;
  o.tilt = parse_pair(a.tilt, "--tilt-deg", "degrees") * (std::numbers::pi / 180.0);
  if (!(a.push >= 0.0 && a.push <= 200.0)) throw sa::ConfigError(fmt::format("--push-n {} must be in [0, 200] N", a.push));
  if (!(a.duration > 0.0 && a.duration <= 600.0)) {
    throw sa::ConfigError(fmt::format("--duration {} must be in (0, 600] s", a.duration));
  }
  o.push_force = a.push;
  o.duration = a.duration;
  if (a.friction >= 0.0) o.scene.contact.friction = a.friction;
  apply_substeps(o.scene.stepper, a.substeps, a.contact_substeps);
  o.scene.contact.solver = sa::sim::parse_contact_solver(a.contacts);
  const auto& st = o.scene.stepper;
  const sa::sim::ProbeResult r = sa::sim::run_probe(task, o);
  const double mu = a.friction >= 0.0 ? a.friction : task.friction;
  if (a.json) {
    std::printf(
        "{\"task\": \"%s\", \"final_depth_mm\": %.4f, \"max_depth_mm\": %.4f, \"max_penetration_um\": %.3f, "
        "\"max_radial_penetration_um\": %.3f, \"max_radial_excursion_um\": %.3f, \"max_contact_force_n\": %.3f, \"jammed\": %s, \"inserted\": %s, "
        "\"jam_depth_mm\": %.4f, \"time_to_insert_s\": %.3f, \"final_tilt_deg\": %.4f, \"radial_clearance_um\": %.2f, "
        "\"friction\": %.3f, \"body\": \"free_peg\", \"k_lateral_n_per_m\": %.1f, \"k_rotation_nm_per_rad\": %.1f, "
        "\"substeps\": %d, \"contact_substeps\": %d, \"max_substeps\": %d}\n",
        task.name.c_str(), r.final_depth * 1e3, r.max_depth * 1e3, r.max_penetration * 1e6, r.max_radial_penetration * 1e6, r.max_radial_excursion * 1e6,
        r.max_contact_force, r.jammed ? "true" : "false", r.inserted ? "true" : "false", r.jam_depth * 1e3,
        r.time_to_insert, r.final_tilt * 180.0 / std::numbers::pi, task.radial_clearance() * 1e6, mu, o.k_lateral,
        o.k_rotation, st.substeps, st.contact_substeps, st.max_substeps);
  } else {
    std::printf("task %s (%s), free peg held by a tip spring-damper (%.0f N/m, %.0f Nm/rad), push %.1f N for %.2f s\n",
                task.name.c_str(), task.description.c_str(), o.k_lateral, o.k_rotation, o.push_force, o.duration);
    std::printf("  final depth        %9.4f mm (max %.4f, success at %.1f)\n", r.final_depth * 1e3, r.max_depth * 1e3,
                task.success_depth * 1e3);
    std::printf("  inserted           %s%s\n", r.inserted ? "yes" : "no",
                r.inserted ? fmt::format(" (after {:.3f} s)", r.time_to_insert).c_str() : "");
    std::printf("  jammed             %s%s\n", r.jammed ? "yes" : "no",
                r.jammed ? fmt::format(" (at {:.3f} mm)", r.jam_depth * 1e3).c_str() : "");
    std::printf("  max penetration    %9.3f um (radial contacts %.3f um)\n", r.max_penetration * 1e6,
                r.max_radial_penetration * 1e6);
    std::printf("  max radial excursion %7.3f um (radial clearance %.1f um)\n", r.max_radial_excursion * 1e6,
                task.radial_clearance() * 1e6);
    std::printf("  max contact force  %9.3f N\n", r.max_contact_force);
  }
  sa::tools::set_exit_code(0);
}

void setup(CLI::App& app) {
  auto* sim = app.add_subcommand("sim", "Follower simulator physics: probe a task's contact, list tasks");
  sim->require_subcommand(1);

  auto args = std::make_shared<ProbeArgs>();
  auto* probe = sim->add_subcommand(
      "probe",
      "Push a free peg into the task's hole from an offset/tilted start (tip spring-damper 2000 N/m, 50 Nm/rad) "
      "and report depth, penetration, excursion, contact force, jam and success");
  probe->add_option("--task", args->task, "Task name in sim/tasks (A-F) or a path to a task .yaml")->capture_default_str();
  probe->add_option("--offset-mm", args->offset, "Lateral tip offset DX,DY in the hole frame, mm")->capture_default_str();
  probe->add_option("--tilt-deg", args->tilt, "Tilt RX,RY about the hole x and y axes, degrees")->capture_default_str();
  probe->add_option("--push-n", args->push, "Axial push force, N")->capture_default_str();
  probe->add_option("--duration", args->duration, "Simulated time, s")->capture_default_str();
  probe->add_option("--friction", args->friction, "Override the material pair's Coulomb coefficient");
  probe->add_option("--substeps", args->substeps,
                    "Fixed physics substeps per 1 ms tick (default: adaptive, 1 free / 1 in contact / up to 16 at impacts)");
  probe->add_option("--contact-substeps", args->contact_substeps, "Adaptive: substeps in contact (default 1)");
  probe->add_option("--contacts", args->contacts,
                    "reduced (contact LCP in the body's own coordinates, default) or ode (ODE contact joints)")
      ->capture_default_str();
  probe->add_flag("--json", args->json, "One JSON object on stdout");
  probe->callback([args] { run_probe_command(*args); });

  auto json = std::make_shared<bool>(false);
  auto* tasks = sim->add_subcommand("tasks", "List the tasks in sim/tasks with their geometry");
  tasks->add_flag("--json", *json, "JSON array on stdout");
  tasks->callback([json] {
    std::vector<sa::sim::Task> all;
    for (const auto& n : sa::sim::list_tasks()) all.push_back(sa::sim::load_task(n));
    if (*json) std::printf("[");
    for (size_t i = 0; i < all.size(); ++i) {
      const auto& t = all[i];
      if (*json) {
        std::printf("%s{\"name\": \"%s\", \"shape\": \"%s\", \"peg_size_mm\": [%.3f, %.3f], \"peg_length_mm\": %.2f, "
                    "\"clearance_mm\": %.4f, \"hole_depth_mm\": %.2f, \"success_depth_mm\": %.2f, \"friction\": %.3f, "
                    "\"peg_mass_kg\": %.4f}",
                    i ? ", " : "", t.name.c_str(), std::string(sa::sim::to_string(t.shape)).c_str(), t.peg_size[0] * 1e3,
                    t.peg_size[1] * 1e3, t.peg_length * 1e3, t.clearance * 1e3, t.hole_depth * 1e3,
                    t.success_depth * 1e3, t.friction, t.peg_inertia().mass);
      } else {
        std::printf("%-4s %-9s size %6.2f x %6.2f mm  length %5.1f mm  clearance %.3f mm  depth %4.1f/%4.1f mm  mu %.2f  (%s)\n",
                    t.name.c_str(), std::string(sa::sim::to_string(t.shape)).c_str(), t.peg_size[0] * 1e3,
                    t.peg_size[1] * 1e3, t.peg_length * 1e3, t.clearance * 1e3, t.success_depth * 1e3,
                    t.hole_depth * 1e3, t.friction, t.description.c_str());
      }
    }
    if (*json) std::printf("]\n");
    sa::tools::set_exit_code(0);
  });
}

}  // namespace

SA_COMMAND(sim, 60, setup);
