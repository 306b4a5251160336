#include "sa/sim/task.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <numbers>

#include <fmt/format.h>

#include "sa/common/error.hpp"
#include "sa/common/params.hpp"

#ifndef SA_SIM_TASKS_DEFAULT_DIR
#define SA_SIM_TASKS_DEFAULT_DIR "sim/tasks"
#endif

namespace sa::sim {
namespace fs = std::filesystem;
namespace {

constexpr double kMm = 1e-3;

struct Materials {
  std::string file;
  std::map<std::string, double> density;             // kg/m^3
  std::map<std::string, std::pair<double, std::string>> friction;  // "a/b" sorted -> (mu, where)
};

std::string pair_key(std::string a, std::string b) {
  if (b < a) std::swap(a, b);
  return a + "/" + b;
}

void read_materials(const YAML::Node& root, const std::string& file, Materials& m) {
  Params p(root, "materials", file);
  const YAML::Node mnode = p.raw("materials");
  if (mnode && !mnode.IsMap()) throw ConfigError(yaml_location(mnode, file) + ": materials must be a map of name: {density_kg_m3}");
  if (mnode && mnode.IsMap()) {
    for (const auto& kv : mnode) {
      const std::string name = kv.first.as<std::string>();
      Params one(kv.second, "material " + name, file);
      m.density[name] = one.get("density_kg_m3", 1000.0, 1.0, 30000.0);
      one.get_string("note", "");
      one.finish();
    }
  }
  const YAML::Node fnode = p.raw("friction");
  if (fnode && !fnode.IsMap()) throw ConfigError(yaml_location(fnode, file) + ": friction must be a map 'a/b: mu'");
  if (fnode) {
    for (const auto& kv : fnode) {
      const std::string key = kv.first.as<std::string>();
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
  p.finish();
}

Eigen::Matrix3d rpy(double r, double p, double y) {
  return (Eigen::AngleAxisd(y, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Task parse_task(const YAML::Node& root, const std::string& file, Materials materials) {
  const std::string stem = fs::path(file).stem().string();
  Params p(root, "task " + stem, file);
  Task t;
  t.source = file;
  t.name = p.get_string("name", stem);
  t.description = p.get_string("description", "");
  t.shape = shape_from_string(p.get_string("shape", "circle"), p.where("shape"));
  if (YAML::Node mats = p.raw("materials"); mats) {
    YAML::Node wrapped;
    wrapped["materials"] = mats;
    read_materials(wrapped, file, materials);
  }

  Params peg = p.sub("peg");
  {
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
  t.peg_length = peg.get("length_mm", 50.0, 1.0, 1000.0) * kMm;
  t.peg_material = peg.get_string("material", "PAM");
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
  hole.finish();

  t.success_depth = p.get("success_depth_mm", 25.0, 0.1, 500.0) * kMm;
  const std::string key = pair_key(t.peg_material, t.hole_material);
  if (p.has("friction")) {
    t.friction = p.get("friction", 0.3, 0.0, 2.0);
  } else {
    auto it = materials.friction.find(key);
    if (it == materials.friction.end()) {
      throw ConfigError(fmt::format("{}: task {}: no friction coefficient for the material pair {} (add '{}: mu' to "
                                    "the friction section of {} or set 'friction:' in the task)",
                                    file, t.name, key, key, materials.file.empty() ? "materials.yaml" : materials.file));
    }
    t.friction = it->second.first;
  }
  auto dens = materials.density.find(t.peg_material);
  if (dens == materials.density.end()) {
    throw ConfigError(fmt::format("{}: task {}: unknown peg material '{}' (define it under materials:)",
                                  peg.where("material"), t.name, t.peg_material));
  }
  t.peg_density = dens->second;
  if (!materials.density.count(t.hole_material)) {
    throw ConfigError(fmt::format("{}: task {}: unknown hole material '{}' (define it under materials:)",
                                  hole.where("material"), t.name, t.hole_material));
  }
  p.finish();

  // Consistency of the numbers.
  const double smallest = t.shape == Shape::kRectangle ? std::min(t.peg_size[0], t.peg_size[1]) : t.peg_size[0];
  if (t.clearance >= 0.5 * smallest) {
    throw ConfigError(fmt::format("{}: task {}: clearance {} mm is not small against the peg size", file, t.name,
                                  t.clearance / kMm));
  }
  if (t.success_depth > t.hole_depth) {
    throw ConfigError(fmt::format("{}: task {}: success_depth_mm {} exceeds hole.depth_mm {}", p.where("success_depth_mm"),
                                  t.name, t.success_depth / kMm, t.hole_depth / kMm));
  }
  if (t.peg_length <= t.hole_depth) {
    throw ConfigError(fmt::format("{}: task {}: peg.length_mm {} must exceed hole.depth_mm {} (the hand would hit the "
                                  "fixture)", peg.where("length_mm"), t.name, t.peg_length / kMm, t.hole_depth / kMm));
  }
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

PegGeometry Task::peg_geometry() const { return PegGeometry{peg_profile(), peg_length}; }

HoleGeometry Task::hole_geometry() const {
  HoleGeometry h;
  h.bore = bore_profile();
  h.depth = hole_depth;
  h.outer_half_x = h.outer_half_y = h.bore.circumradius() + fixture_margin;
  h.base_thickness = fixture_base;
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
  return SA_SIM_TASKS_DEFAULT_DIR;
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

}  // namespace sa::sim
