// `sa robot`: the project's robot model from the command line.
//   sa robot model --q q1,...,q7 [--dq ...] [--tool flange|peg] [--payload none|task] [--json]
//   sa robot bench [--iterations N]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "sa/common/error.hpp"
#include "sa/robot_model/robot_model.hpp"
#include "sa/robot_model/tool.hpp"
#include "sa/tools/command.hpp"

namespace {

namespace rm = sa::robot_model;

struct ModelOptions {
  std::string q;
  std::string dq;
  std::string tool = "flange";
  std::string payload = "none";
  bool json = false;
};

// "a,b,c" -> 7 finite numbers, or a ConfigError naming the option (exit status 2).
rm::Vector7 parse_vector7(const std::string& text, const std::string& option, const char* unit) {
  std::vector<double> values;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t end = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, end - start);
    char* stop = nullptr;
    const double v = std::strtod(item.c_str(), &stop);
    const bool blank = item.find_first_not_of(" \t") == std::string::npos;
    if (blank || stop == nullptr || std::string(stop).find_first_not_of(" \t") != std::string::npos) {
      throw sa::ConfigError(fmt::format("{} '{}': item {} ('{}') is not a number; expected 7 comma-separated values in {}",
                                        option, text, values.size() + 1, item, unit));
    }
    if (!std::isfinite(v)) {
      throw sa::ConfigError(fmt::format("{} '{}': item {} ('{}') is not finite", option, text, values.size() + 1, item));
    }
    values.push_back(v);
    start = end + 1;
  }
  if (values.size() != static_cast<size_t>(rm::kDof)) {
    throw sa::ConfigError(fmt::format("{} '{}': got {} values, expected 7 comma-separated values in {}", option, text,
                                      values.size(), unit));
  }
  return Eigen::Map<const rm::Vector7>(values.data());
}

template <typename Vec>
nlohmann::ordered_json json_array(const Vec& v) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

template <typename Mat>
nlohmann::ordered_json json_rows(const Mat& m) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) rows.push_back(json_array(m.row(r)));
  return rows;
}

template <typename Vec>
std::string table_row(const Vec& v, const char* fmt_spec = "{:>11.5f}") {
  std::string s;
  for (Eigen::Index i = 0; i < v.size(); ++i) s += fmt::format(fmt::runtime(fmt_spec), v[i]);
  return s;
}

void run_model(const ModelOptions& o) {
  if (o.q.empty()) throw sa::ConfigError("--q is required: 7 comma-separated joint positions in rad");
  const rm::Vector7 q = parse_vector7(o.q, "--q", "rad");
  const rm::Vector7 dq = o.dq.empty() ? rm::Vector7::Zero() : parse_vector7(o.dq, "--dq", "rad/s");
  if (o.tool != "flange" && o.tool != "peg") {
    throw sa::ConfigError(fmt::format("--tool '{}': expected flange or peg", o.tool));
  }
  if (o.payload != "none" && o.payload != "task") {
    throw sa::ConfigError(fmt::format("--payload '{}': expected none or task", o.payload));
  }

  rm::RobotModel model(rm::panda_description());
  const rm::Tool peg = rm::default_peg_tool();
  if (o.tool == "peg") model.set_tool(peg.F_T_EE);
  if (o.payload == "task") model.set_payload(peg.payload);

  const rm::JointLimits& L = model.limits();
  for (int i = 0; i < rm::kDof; ++i) {
    if (q[i] < L.q_min[i] || q[i] > L.q_max[i]) {
      std::fprintf(stderr, "warning: q%d = %g rad is outside the joint limits [%g, %g]\n", i + 1, q[i], L.q_min[i],
                   L.q_max[i]);
    }
  }

  rm::ModelData d;
  model.update(q, dq, d);
  const Eigen::Isometry3d& T = d.O_T[rm::kDof + 1];
  const Eigen::Vector3d p = T.translation();
  const Eigen::Quaterniond quat(T.linear());
  const Eigen::Vector4d xyzw = quat.coeffs();  // Eigen stores (x, y, z, w)

  if (o.json) {
    const nlohmann::ordered_json j = {{"q", json_array(q)},
                                      {"dq", json_array(dq)},
                                      {"tool", o.tool},
                                      {"payload", o.payload},
                                      {"position", json_array(p)},
                                      {"quaternion", json_array(xyzw)},
                                      {"jacobian", json_rows(d.J_O)},
                                      {"M", json_rows(d.M)},
                                      {"c", json_array(d.c)},
                                      {"g", json_array(d.g)}};
    const std::string s = j.dump(2) + "\n";
    std::fputs(s.c_str(), stdout);
    sa::tools::set_exit_code(0);
    return;
  }

  std::string s;
  s += fmt::format("robot {}   tool {}   payload {} ({:.3f} kg)\n", model.description().name, o.tool, o.payload,
                   model.description().payload.mass);
  s += fmt::format("q  (rad)   {}\n", table_row(q));
  s += fmt::format("dq (rad/s) {}\n\n", table_row(dq));
  s += fmt::format("O_T_EE position (m)        {}\n", table_row(p, "{:>10.5f}"));
  s += fmt::format("O_T_EE quaternion (x,y,z,w){}\n", table_row(xyzw, "{:>10.5f}"));
  s += "\nJ_O (EE reference point, expressed in O)\n";
  const char* rows[] = {"vx", "vy", "vz", "wx", "wy", "wz"};
  for (int r = 0; r < 6; ++r) s += fmt::format("  {:<8}{}\n", rows[r], table_row(d.J_O.row(r)));
  s += "\nM (kg m^2)\n";
  for (int r = 0; r < rm::kDof; ++r) s += fmt::format("  {:<8}{}\n", fmt::format("q{}", r + 1), table_row(d.M.row(r)));
  s += fmt::format("\nc (Nm)    {}\n", table_row(d.c));
  s += fmt::format("g (Nm)    {}\n", table_row(d.g));
  std::fputs(s.c_str(), stdout);
  sa::tools::set_exit_code(0);
}

// Mean time per call over `iterations` calls at slowly varying q (so nothing is cached).
template <typename F>
double time_us(int iterations, F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < iterations; ++k) f(k);
  const auto t1 = std::chrono::steady_clock::now();
  return std::chrono::duration<double, std::micro>(t1 - t0).count() / iterations;
}

void run_bench(int iterations) {
  if (iterations < 1) throw sa::ConfigError(fmt::format("--iterations {}: must be >= 1", iterations));
  rm::RobotModel model(rm::panda_description());
  const rm::Tool peg = rm::default_peg_tool();
  model.set_tool(peg.F_T_EE);
  model.set_payload(peg.payload);
  rm::ModelData d;
  const rm::Vector7 q0 = rm::panda_ready_q();
  rm::Vector7 dq;
  dq << 0.3, -0.2, 0.1, 0.4, -0.5, 0.2, 0.6;
  volatile double sink = 0.0;  // keeps the optimiser from dropping the work
  auto q_at = [&](int k) { return rm::Vector7(q0 + 1e-6 * (k % 1000) * dq); };
  time_us(iterations / 10 + 1, [&](int k) { model.update(q_at(k), dq, d); });  // warm-up
  const double t_update = time_us(iterations, [&](int k) {
    model.update(q_at(k), dq, d);
    sink = sink + d.M(0, 0) + d.c[0] + d.g[1] + d.J_O(0, 0);
  });
  const double t_fk = time_us(iterations, [&](int k) {
    model.forward_kinematics(q_at(k), d);
    sink = sink + d.O_T[8](0, 3);
  });
  const double t_jac = time_us(iterations, [&](int k) {
    model.jacobians(q_at(k), d);
    sink = sink + d.J_EE(0, 0);
  });
  const double t_m = time_us(iterations, [&](int k) {
    model.mass_matrix(q_at(k), d);
    sink = sink + d.M(0, 0);
  });
  const double t_c = time_us(iterations, [&](int k) {
    model.coriolis(q_at(k), dq, d);
    sink = sink + d.c[0];
  });
  const double t_g = time_us(iterations, [&](int k) {
    model.gravity(q_at(k), d);
    sink = sink + d.g[1];
  });
  const double t_id = time_us(iterations, [&](int k) { sink = sink + model.inverse_dynamics(q_at(k), dq, dq, d)[0]; });
  const double t_fd = time_us(iterations, [&](int k) { sink = sink + model.forward_dynamics(q_at(k), dq, dq, d)[0]; });
  std::printf("robot model timing, %d calls each (mean per call)\n", iterations);
  std::printf("  update (FK + J_O + J_EE + M + c + g)  %8.3f us\n", t_update);
  std::printf("  forward_kinematics                     %8.3f us\n", t_fk);
  std::printf("  jacobians (incl. FK)                   %8.3f us\n", t_jac);
  std::printf("  mass_matrix                            %8.3f us\n", t_m);
  std::printf("  coriolis                               %8.3f us\n", t_c);
  std::printf("  gravity                                %8.3f us\n", t_g);
  std::printf("  inverse_dynamics                       %8.3f us\n", t_id);
  std::printf("  forward_dynamics                       %8.3f us\n", t_fd);
  sa::tools::set_exit_code(0);
}

void setup(CLI::App& app) {
  auto* robot = app.add_subcommand("robot", "Robot model (kinematics, dynamics) of the Panda-class arm");
  robot->require_subcommand(1);

  auto o = std::make_shared<ModelOptions>();
  auto* model = robot->add_subcommand("model", "Print EE pose, Jacobian J_O, M, c and g at a joint configuration");
  // Required, but checked in run_model so that a missing --q exits with status 2 like a bad one.
  model->add_option("--q", o->q, "joint positions q1,...,q7 in rad, comma-separated (required)");
  model->add_option("--dq", o->dq, "joint velocities in rad/s, comma-separated (default 0)");
  model->add_option("--tool", o->tool, "EE frame: flange, or peg (default peg tip, 0.1534 m along z_F)")
      ->capture_default_str();
  model->add_option("--payload", o->payload, "none, or task (vendor hand + default peg)")->capture_default_str();
  model->add_flag("--json", o->json, "print JSON instead of a table");
  model->callback([o] { run_model(*o); });

  auto iterations = std::make_shared<int>(200000);
  auto* bench = robot->add_subcommand("bench", "Time update() and the individual model functions");
  bench->add_option("--iterations", *iterations, "calls per function")->capture_default_str();
  bench->callback([iterations] { run_bench(*iterations); });
}

}  // namespace

SA_COMMAND(robot, 40, setup);
