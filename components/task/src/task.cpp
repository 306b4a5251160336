#include "sa/task/task.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <numbers>

#include <fmt/format.h>

#include "sa/common/error.hpp"
#include "sa/common/params.hpp"

#ifndef SA_TASKS_DEFAULT_DIR
#define SA_TASKS_DEFAULT_DIR "sim/tasks"
#endif

namespace sa::task {
namespace fs = std::filesystem;
namespace {

constexpr double kMm = 1e-3;

struct Material {
  double density = 1000.0;          // kg/m^3
  double youngs_modulus = 3.0e9;    // Pa
  double poisson_ratio = 0.35;
  std::string process;              // key into Materials::processes
  std::string where;
};

struct Process {
  Chamfer chamfer{};
  double edge_radius = 0.1e-3;      // m
};

struct Materials {
  std::string file;
  std::map<std::string, Material> materials;
  std::map<std::string, Process> processes;
  std::map<std::string, std::pair<double, std::string>> friction;  // "a/b" sorted -> (mu, where)
  double force_limit = 80.0;        // N, the trials' default safety force limit
  double restitution = 0.5;
};

std::string pair_key(std::string a, std::string b) {
  if (b < a) std::swap(a, b);
  return a + "/" + b;
}

Chamfer read_chamfer(Params& p, Chamfer c) {
  c.width = p.get("width_mm", c.width / kMm, 0.0, 20.0) * kMm;
  c.angle = p.get("angle_deg", c.angle * 180.0 / std::numbers::pi, 10.0, 80.0) * std::numbers::pi / 180.0;
  return c;
}

// A map key as a plain name; a complex key (`? [a, b]`) is an error at its place.
std::string key_name(const YAML::Node& key, const std::string& file) {
  if (!key.IsScalar()) throw ConfigError(yaml_location(key, file) + ": a key must be a plain name, not a list or a map");
  return key.Scalar();
}

void read_material_map(const YAML::Node& mnode, const std::string& file, Materials& m) {
  if (!mnode) return;
  if (!mnode.IsMap()) {
    throw ConfigError(yaml_location(mnode, file) + ": materials must be a map of name: {density_kg_m3, youngs_modulus_gpa, "
                      "poisson_ratio, process}");
  }
  for (const auto& kv : mnode) {
    const std::string name = key_name(kv.first, file);
    Params one(kv.second, "material " + name, file);
    Material mat;
    mat.where = yaml_location(kv.first, file);
    mat.density = one.get("density_kg_m3", 1000.0, 1.0, 30000.0);
    mat.youngs_modulus = one.get("youngs_modulus_gpa", 3.0, 1e-3, 1500.0) * 1e9;
    mat.poisson_ratio = one.get("poisson_ratio", 0.35, 0.0, 0.499);
    mat.process = one.get_string("process", "");  // "": no process known, sharp edges
    one.get_string("note", "");
    one.finish();
    m.materials[name] = mat;
  }
}

void read_materials(const YAML::Node& root, const std::string& file, Materials& m) {
  Params p(root, "materials", file);
  read_material_map(p.raw("materials"), file, m);
  const YAML::Node pnode = p.raw("processes");
  if (pnode && !pnode.IsMap()) throw ConfigError(yaml_location(pnode, file) + ": processes must be a map of name: {chamfer_mm, ...}");
  if (pnode) {
    for (const auto& kv : pnode) {
      const std::string name = key_name(kv.first, file);
      Params one(kv.second, "process " + name, file);
      Process pr;
      pr.chamfer.width = one.get("chamfer_mm", 0.0, 0.0, 20.0) * kMm;
      pr.chamfer.angle = one.get("chamfer_angle_deg", 45.0, 10.0, 80.0) * std::numbers::pi / 180.0;
      pr.edge_radius = one.get("edge_radius_mm", 0.1, 1e-3, 10.0) * kMm;
      one.get_string("note", "");
      one.finish();
      m.processes[name] = pr;
    }
  }
  const YAML::Node fnode = p.raw("friction");
  if (fnode && !fnode.IsMap()) throw ConfigError(yaml_location(fnode, file) + ": friction must be a map 'a/b: mu'");
  if (fnode) {
    for (const auto& kv : fnode) {
      const std::string key = key_name(kv.first, file);
      const auto slash = key.find('/');
      const std::string where = yaml_location(kv.first, file);
      if (slash == std::string::npos) throw ConfigError(where + ": friction key '" + key + "' must be 'material/material'");
      double mu = 0.0;
      try {
        mu = kv.second.as<double>();
      } catch (const YAML::Exception&) {
        throw ConfigError(where + ": friction '" + key + "' must be a number");
      }
      if (!(mu >= 0.0 && mu <= 2.0)) throw ConfigError(fmt::format("{}: friction '{}' = {} out of range [0, 2]", where, key, mu));
      m.friction[pair_key(key.substr(0, slash), key.substr(slash + 1))] = {mu, where};
    }
  }
  Params contact = p.sub("contact");
  m.force_limit = contact.get("force_limit_n", m.force_limit, 1.0, 10000.0);
  m.restitution = contact.get("restitution", m.restitution, 0.01, 0.99);
  contact.get_string("note", "");
  contact.finish();
  p.finish();
}

// Coefficient of restitution e of a linear spring-dashpot -> damping ratio.
double damping_ratio(double e) {
  const double l = std::log(e);
  return -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}

// The pair's contact model (materials.yaml `contact:`): Hertz for a sphere of the sharper
// edge's radius R on a flat, F = 4/3 E* sqrt(R) d^(3/2), secant stiffness F/d at the design
// load F = force_limit / mu per point; raised so that the overlap at that load stays below
// clearance / 4.
ContactProperties contact_model(const Material& a, const Material& b, double edge_radius, double clearance,
                                double friction, double peg_mass, const Materials& m) {
  ContactProperties c;
  c.effective_modulus =
      1.0 / ((1.0 - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus + (1.0 - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus);
  c.edge_radius = edge_radius;
  // A two-point jam pushed at the force limit: the push balanced by the contacts' friction,
  // mu N each; with the moment a holder adds to the wedge each takes about F / mu.
  c.design_force = m.force_limit / std::max(friction, 0.05);
  c.restitution = m.restitution;
  const double d = std::pow(3.0 * c.design_force / (4.0 * c.effective_modulus * std::sqrt(edge_radius)), 2.0 / 3.0);
  c.elastic_stiffness = c.design_force / d;
  c.overlap_stiffness = c.design_force / (0.25 * clearance);
  c.stiffness = std::max(c.elastic_stiffness, c.overlap_stiffness);
  c.damping = 2.0 * damping_ratio(c.restitution) * std::sqrt(c.stiffness * peg_mass);
  return c;
}

Eigen::Matrix3d rpy(double r, double p, double y) {
  return (Eigen::AngleAxisd(y, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// peg.size_mm: one value (the diameter or across-flats size), two for a rectangle.
void read_peg_size(Params& peg, Task& t) {
  const YAML::Node size = peg.raw("size_mm");
  const std::string where = peg.where("size_mm");
  std::vector<double> v;
  if (!size) throw ConfigError(where + ": task " + t.name + ": peg.size_mm is required");
  try {
    if (size.IsScalar()) {
      v.push_back(size.as<double>());
    } else if (size.IsSequence()) {
      for (const auto& x : size) v.push_back(x.as<double>());
    }
  } catch (const YAML::Exception&) {
    throw ConfigError(where + ": peg.size_mm must be a number or a list of numbers");
  }
  const size_t want = t.shape == Shape::kRectangle ? 2 : 1;
  if (v.size() != want) {
    throw ConfigError(fmt::format("{}: peg.size_mm needs {} value(s) for a {} (got {})", where, want,
                                  to_string(t.shape), v.size()));
  }
  for (double x : v) {
    if (!(x > 0.0 && x < 1000.0)) throw ConfigError(fmt::format("{}: peg.size_mm = {} must be in (0, 1000)", where, x));
  }
  t.peg_size = {v[0] * kMm, v.size() > 1 ? v[1] * kMm : 0.0};
}

// The task's friction: its own, else the materials' for the peg/hole pair.
double task_friction(Params& p, const Task& t, const Materials& materials, const std::string& file) {
  if (p.has("friction")) return p.get("friction", 0.3, 0.0, 2.0);
  const std::string key = pair_key(t.peg_material, t.hole_material);
  auto it = materials.friction.find(key);
  if (it == materials.friction.end()) {
    throw ConfigError(fmt::format("{}: task {}: no friction coefficient for the material pair {} (add '{}: mu' to "
                                  "the friction section of {} or set 'friction:' in the task)",
                                  file, t.name, key, key, materials.file.empty() ? "materials.yaml" : materials.file));
  }
  return it->second.first;
}

const Material& find_material(const Materials& materials, const std::string& name, const std::string& where,
                              const std::string& task, const char* part) {
  auto it = materials.materials.find(name);
  if (it == materials.materials.end()) {
    throw ConfigError(fmt::format("{}: task {}: unknown {} material '{}' (define it under materials:)", where, task,
                                  part, name));
  }
  return it->second;
}

const Process& find_process(const Materials& materials, const Material& mat, const std::string& name) {
  static const Process kNoProcess{};  // sharp edges, 0.1 mm edge radius for the contact model
  if (mat.process.empty()) return kNoProcess;
  auto it = materials.processes.find(mat.process);
  if (it == materials.processes.end()) {
    throw ConfigError(fmt::format("{}: material {}: unknown process '{}' (define it under processes: in {})", mat.where,
                                  name, mat.process, materials.file.empty() ? "materials.yaml" : materials.file));
  }
  return it->second;
}

// A part's chamfer: its process's (`c`) unless the task says otherwise (`chamfer: 0` is sharp).
Chamfer task_chamfer(const YAML::Node& node, Chamfer c, const std::string& part, const std::string& task,
                     const std::string& file) {
  if (!node) return c;
  if (node.IsScalar()) {
    double w = -1.0;
    try {
      w = node.as<double>();
    } catch (const YAML::Exception&) {
    }
    if (w != 0.0) {
      throw ConfigError(yaml_location(node, file) + ": " + part + ".chamfer must be 0 (a sharp edge) or {width_mm, angle_deg}");
    }
    return Chamfer{0.0, c.angle};
  }
  Params cp(node, "task " + task + " " + part + ".chamfer", file);
  c = read_chamfer(cp, c);
  cp.finish();
  return c;
}

// Consistency of the numbers; `p` and `peg` (the task's and peg's parameters) locate the keys.
void check_consistency(const Task& t, const std::string& file, const Params& p, const Params& peg) {
  const double smallest = t.shape == Shape::kRectangle ? std::min(t.peg_size[0], t.peg_size[1]) : t.peg_size[0];
  if (t.clearance >= 0.5 * smallest) {
    throw ConfigError(fmt::format("{}: task {}: clearance {} mm is not small against the peg size", file, t.name,
                                  t.clearance / kMm));
  }
  if (t.success_depth > t.hole_depth) {
    throw ConfigError(fmt::format("{}: task {}: success_depth_mm {} exceeds hole.depth_mm {}", p.where("success_depth_mm"),
                                  t.name, t.success_depth / kMm, t.hole_depth / kMm));
  }
  if (t.peg_chamfer.width >= 0.5 * t.peg_profile().inradius()) {
    throw ConfigError(fmt::format("{}: task {}: the peg chamfer ({} mm) must be narrower than half the peg's inradius "
                                  "({} mm)", file, t.name, t.peg_chamfer.width / kMm, 0.5 * t.peg_profile().inradius() / kMm));
  }
  if (t.hole_chamfer.width >= 0.5 * t.fixture_margin) {
    throw ConfigError(fmt::format("{}: task {}: the hole chamfer ({} mm) must be narrower than half the fixture margin ({} mm)",
                                  file, t.name, t.hole_chamfer.width / kMm, 0.5 * t.fixture_margin / kMm));
  }
  if (t.entry_depth() >= 0.5 * t.success_depth) {
    throw ConfigError(fmt::format("{}: task {}: the chamfers reach {} mm deep, more than half the success depth", file,
                                  t.name, t.entry_depth() / kMm));
  }
  if (t.peg_length <= t.hole_depth) {
    throw ConfigError(fmt::format("{}: task {}: peg.length_mm {} must exceed hole.depth_mm {} (the hand would hit the "
                                  "fixture)", peg.where("length_mm"), t.name, t.peg_length / kMm, t.hole_depth / kMm));
  }
}

Task parse_task(const YAML::Node& root, const std::string& file, Materials materials) {
  const std::string stem = fs::path(file).stem().string();
  Params p(root, "task " + stem, file);
  Task t;
  t.source = file;
  t.name = p.get_string("name", stem);
  t.description = p.get_string("description", "");
  t.shape = shape_from_string(p.get_string("shape", "circle"), p.where("shape"));
  read_material_map(p.raw("materials"), file, materials);

  Params peg = p.sub("peg");
  read_peg_size(peg, t);
  t.peg_length = peg.get("length_mm", 50.0, 1.0, 1000.0) * kMm;
  t.peg_material = peg.get_string("material", "PAM");
  const YAML::Node peg_chamfer = peg.raw("chamfer");
  peg.finish();

  Params hole = p.sub("hole");
  t.clearance = hole.get("clearance_mm", 0.1, 1e-4, 10.0) * kMm;
  t.hole_depth = hole.get("depth_mm", 30.0, 1.0, 500.0) * kMm;
  t.hole_material = hole.get_string("material", "PLA");
  const auto pos = hole.get_list("position_m", {0.40, 0.0, 0.20}, 3, -2.0, 2.0);
  const auto ang = hole.get_list("rpy_deg", {0.0, 0.0, 0.0}, 3, -360.0, 360.0);
  t.O_T_H.linear() = rpy(ang[0] * std::numbers::pi / 180, ang[1] * std::numbers::pi / 180, ang[2] * std::numbers::pi / 180);
  t.O_T_H.translation() = Eigen::Vector3d(pos[0], pos[1], pos[2]);
  t.fixture_margin = hole.get("fixture_margin_mm", 30.0, 2.0, 500.0) * kMm;
  t.fixture_base = hole.get("fixture_base_mm", 10.0, 1.0, 500.0) * kMm;
  const YAML::Node hole_chamfer = hole.raw("chamfer");
  hole.finish();

  t.success_depth = p.get("success_depth_mm", 25.0, 0.1, 500.0) * kMm;
  t.friction = task_friction(p, t, materials, file);
  const Material& peg_mat = find_material(materials, t.peg_material, peg.where("material"), t.name, "peg");
  const Material& hole_mat = find_material(materials, t.hole_material, hole.where("material"), t.name, "hole");
  t.peg_density = peg_mat.density;
  t.peg_process = peg_mat.process;
  t.hole_process = hole_mat.process;
  const Process& peg_proc = find_process(materials, peg_mat, t.peg_material);
  const Process& hole_proc = find_process(materials, hole_mat, t.hole_material);
  t.peg_chamfer = task_chamfer(peg_chamfer, peg_proc.chamfer, "peg", t.name, file);
  t.hole_chamfer = task_chamfer(hole_chamfer, hole_proc.chamfer, "hole", t.name, file);
  t.peg_edge_radius = peg_proc.edge_radius;
  t.hole_edge_radius = hole_proc.edge_radius;
  const double edge_radius = std::min(peg_proc.edge_radius, hole_proc.edge_radius);
  t.contact = contact_model(peg_mat, hole_mat, edge_radius, t.clearance, t.friction, t.peg_inertia().mass, materials);
  p.finish();
  check_consistency(t, file, p, peg);
  return t;
}

}  // namespace

Profile Task::peg_profile() const {
  switch (shape) {
    case Shape::kCircle: return Profile::circle(0.5 * peg_size[0]);
    case Shape::kRectangle: return Profile::rectangle(0.5 * peg_size[0], 0.5 * peg_size[1]);
    case Shape::kHexagon: return Profile::hexagon(peg_size[0]);
  }
  return Profile::circle(0.5 * peg_size[0]);
}

Profile Task::bore_profile() const {
  switch (shape) {
    case Shape::kCircle: return Profile::circle(0.5 * (peg_size[0] + clearance));
    case Shape::kRectangle: return Profile::rectangle(0.5 * (peg_size[0] + clearance), 0.5 * (peg_size[1] + clearance));
    case Shape::kHexagon: return Profile::hexagon(peg_size[0] + clearance / std::sqrt(3.0));
  }
  return Profile::circle(0.5 * (peg_size[0] + clearance));
}

PegGeometry Task::peg_geometry() const { return PegGeometry{peg_profile(), peg_length, peg_chamfer, peg_edge_radius}; }

HoleGeometry Task::hole_geometry() const {
  HoleGeometry h;
  h.bore = bore_profile();
  h.depth = hole_depth;
  h.outer_half_x = h.outer_half_y = h.bore.circumradius() + fixture_margin;
  h.base_thickness = fixture_base;
  h.mouth_chamfer = hole_chamfer;
  h.edge_radius = hole_edge_radius;
  return h;
}

robot_model::LinkInertia Task::peg_inertia() const {
  const Profile s = peg_profile();
  robot_model::LinkInertia li;
  li.mass = peg_density * s.area() * peg_length;
  li.com = Eigen::Vector3d(0.0, 0.0, -0.5 * peg_length);
  const Eigen::Vector2d J = s.second_moments();
  const double rl = peg_density * peg_length;
  const double axial = li.mass * peg_length * peg_length / 12.0;
  li.inertia = Eigen::Vector3d(rl * J.x() + axial, rl * J.y() + axial, rl * (J.x() + J.y())).asDiagonal();
  return li;
}

robot_model::Tool Task::peg_tool(bool with_hand) const {
  robot_model::Tool tool;
  // P = EE: peg top face at the hand TCP, tip peg_length further along z_F, axes parallel to F.
  tool.F_T_EE = Eigen::Isometry3d::Identity();
  tool.F_T_EE.translation() = Eigen::Vector3d(0.0, 0.0, robot_model::kPandaHandTcpOffset + peg_length);
  const robot_model::LinkInertia peg_F = robot_model::transform_inertia(peg_inertia(), tool.F_T_EE);
  tool.payload = with_hand ? robot_model::combine(robot_model::panda_hand_inertia_in_flange(), peg_F) : peg_F;
  return tool;
}

std::string tasks_dir() {
  if (const char* d = std::getenv("SA_SIM_TASKS_DIR"); d && *d) return d;
  if (const char* s = std::getenv("SA_SOURCE_DIR"); s && *s) {
    const fs::path p = fs::path(s) / "sim" / "tasks";
    if (fs::is_directory(p)) return p.string();
  }
  return SA_TASKS_DEFAULT_DIR;
}

std::vector<std::string> list_tasks() {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(tasks_dir(), ec)) {
    if (e.path().extension() == ".yaml" && e.path().stem() != "materials") out.push_back(e.path().stem().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

Task load_task(const std::string& name_or_path) {
  fs::path path(name_or_path);
  const bool is_path = name_or_path.find('/') != std::string::npos || path.extension() == ".yaml";
  if (!is_path) path = fs::path(tasks_dir()) / (name_or_path + ".yaml");
  if (!fs::exists(path)) {
    std::string known;
    for (const auto& n : list_tasks()) known += (known.empty() ? "" : ", ") + n;
    throw ConfigError(fmt::format("task '{}' not found ({} does not exist; known tasks in {}: {})", name_or_path,
                                  path.string(), tasks_dir(), known.empty() ? "none" : known));
  }
  Materials materials;
  const fs::path mats = path.parent_path() / "materials.yaml";
  if (fs::exists(mats)) {
    materials.file = mats.string();
    read_materials(load_yaml_file(mats.string()), mats.string(), materials);
  }
  const YAML::Node root = load_yaml_file(path.string());
  if (!root.IsMap()) throw ConfigError(path.string() + ": a task file must be a map");
  return parse_task(root, path.string(), std::move(materials));
}

}  // namespace sa::task
