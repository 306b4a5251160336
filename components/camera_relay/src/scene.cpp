#include "sa/camera_relay/scene.hpp"

#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "sa/common/error.hpp"

namespace sa::camera_relay {
namespace {

constexpr int kFixedO = -1;
constexpr int kFixedH = -2;
constexpr int kFlange = 7;
constexpr int kEE = 8;

Mesh flat_polygon(const Polygon2& outline, double z, Rgb color) {
  Mesh m;
  m.color = color;
  for (const auto& p : outline) m.vertices.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(z));
  for (uint32_t i = 1; i + 1 < outline.size(); ++i) m.triangles.push_back({0, i, i + 1});
  return m;
}

Mesh transformed(const Mesh& m, const Eigen::Isometry3d& T) {
  Mesh out;
  out.color = m.color;
  out.append(m, T);
  return out;
}

double circumradius(const Polygon2& p) {
  double r = 0.0;
  for (const auto& v : p) r = std::max(r, v.norm());
  return r;
}

}  // namespace

void SceneGeometry::validate(const std::string& where) const {
  const auto positive = [&](double x, const char* what) {
    if (!(x > 0.0 && std::isfinite(x))) throw ConfigError(fmt::format("{}: {} = {} must be > 0", where, what, x));
  };
  positive(peg_size[0], "peg_size[0]");
  if (shape == BoreShape::rectangle) positive(peg_size[1], "peg_size[1]");
  positive(peg_length, "peg_length");
  positive(hole_depth, "hole_depth");
  positive(fixture_margin, "fixture_margin");
  if (!(clearance >= 0.0 && std::isfinite(clearance))) throw ConfigError(fmt::format("{}: clearance = {} must be >= 0", where, clearance));
  if (!(tcp_offset >= 0.0 && std::isfinite(tcp_offset))) throw ConfigError(fmt::format("{}: tcp_offset = {} must be >= 0", where, tcp_offset));
  if (!O_T_H.matrix().allFinite()) throw ConfigError(where + ": hole pose is not finite");
}

Eigen::Isometry3d SceneGeometry::F_T_EE() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation().z() = tcp_offset + peg_length;
  return T;
}

Polygon2 SceneGeometry::peg_outline() const {
  switch (shape) {
    case BoreShape::circle: return circle_polygon(0.5 * peg_size[0], 40);
    case BoreShape::rectangle: return rectangle_polygon(0.5 * peg_size[0], 0.5 * peg_size[1]);
    case BoreShape::hexagon: return hexagon_polygon(peg_size[0]);
  }
  return {};
}

Polygon2 SceneGeometry::bore_outline() const {
  switch (shape) {
    case BoreShape::circle: return circle_polygon(0.5 * (peg_size[0] + clearance), 64);
    case BoreShape::rectangle: return rectangle_polygon(0.5 * (peg_size[0] + clearance), 0.5 * (peg_size[1] + clearance));
    case BoreShape::hexagon: return hexagon_polygon(peg_size[0] + clearance / std::sqrt(3.0));
  }
  return {};
}

ArmPose arm_pose(const robot_model::RobotModel& model, const robot_model::Vector7& q, robot_model::ModelData& d) {
  model.forward_kinematics(q, d);
  ArmPose p;
  for (size_t i = 0; i < p.size(); ++i) p[i] = d.O_T[i];
  return p;
}

Eigen::Isometry3d place_camera(const Eigen::Isometry3d& O_T_H, const CameraPlacement& c) {
  const Eigen::Vector3d dir(std::cos(c.elevation) * std::cos(c.azimuth), std::cos(c.elevation) * std::sin(c.azimuth),
                            std::sin(c.elevation));
  const Eigen::Vector3d target_O = O_T_H * c.target_H;
  const Eigen::Vector3d eye_O = O_T_H * (c.target_H + c.distance * dir);
  return look_at(eye_O, target_O, O_T_H.linear().col(2));
}

SceneModel::SceneModel(const SceneGeometry& g, const robot_model::RobotModel& arm, SceneColors colors)
    : geometry_(g), colors_(colors) {
  geometry_.validate("camera scene");
  const SceneColors& c = colors_;
  // Drawn front to back in typical views (peg, arm, then the large planes) so that most
  // table pixels fail the depth test instead of being written twice.
  const Polygon2 peg = g.peg_outline();
  parts_.push_back({prism(peg, -g.peg_length, 0.0, true, c.peg), kEE});

  // Hand: a palm block and two fingers, mounted -pi/4 about z_F as the vendor hand.
  const double grip = circumradius(peg);
  Eigen::Isometry3d F_T_hand = Eigen::Isometry3d::Identity();
  F_T_hand.linear() = Eigen::AngleAxisd(-std::numbers::pi / 4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Mesh palm = transformed(box({0.03, 0.1, 0.03}, c.hand), F_T_hand * Eigen::Translation3d(0.0, 0.0, 0.03));
  Mesh fingers;
  fingers.color = c.finger;
  for (double side : {-1.0, 1.0}) {
    fingers.append(box({0.01, 0.006, 0.022}, c.finger),
                   F_T_hand * Eigen::Translation3d(0.0, side * (grip + 0.006), g.tcp_offset - 0.012));
  }
  parts_.push_back({std::move(fingers), kFlange});
  parts_.push_back({std::move(palm), kFlange});

  // Arm: a drum along each joint axis and rods between consecutive joint origins.
  robot_model::ModelData d;
  const ArmPose zero = arm_pose(arm, robot_model::Vector7::Zero(), d);
  parts_.push_back({rod({0, 0, 0}, zero[0].translation(), 0.075, 10, c.link), kFixedO});
  for (int i = 0; i < 7; ++i) {
    const auto idx = static_cast<size_t>(i);
    parts_.push_back({rod({0, 0, -0.06}, {0, 0, 0.06}, 0.06, 10, c.joint), i});
    const Eigen::Vector3d next_in_i = zero[idx].inverse() * zero[idx + 1].translation();
    Mesh link = rod({0, 0, 0}, next_in_i, 0.05, 8, c.link);
    if (!link.vertices.empty()) parts_.push_back({std::move(link), i});
  }

  // Fixture top around the bore, the table around the fixture, the bore inside.
  const Polygon2 bore = g.bore_outline();
  const double fixture_half = circumradius(bore) + g.fixture_margin;
  const Polygon2 fixture = rectangle_polygon(fixture_half, fixture_half);
  const Polygon2 table = rectangle_polygon(1.0, 1.0);  // 2 m x 2 m, centred on the hole
  parts_.push_back({ring(bore, fixture, 0.0, c.fixture), kFixedH});
  parts_.push_back({ring(fixture, table, 0.0, c.table), kFixedH});
  parts_.push_back({prism(bore, -g.hole_depth, 0.0, false, c.bore_wall), kFixedH});
  parts_.push_back({flat_polygon(bore, -g.hole_depth, c.bore_bottom), kFixedH});
  parts_.push_back({prism(table, -0.03, 0.0, false, c.table), kFixedH});
}

size_t SceneModel::max_vertices() const {
  size_t n = 0;
  for (const auto& p : parts_) n = std::max(n, p.mesh.vertices.size());
  return n;
}

void SceneModel::render(Renderer& r, const Eigen::Isometry3d& O_T_C, const ArmPose& pose, bool draw_arm) const noexcept {
  const Eigen::Isometry3d C_T_O = O_T_C.inverse();
  r.clear(colors_.background);
  r.set_light(C_T_O.linear() * to_light_O_, 0.35);
  const Eigen::Isometry3d O_T_EE = pose[kFlange] * geometry_.F_T_EE();
  for (const auto& part : parts_) {
    Eigen::Isometry3d O_T_M;
    if (part.frame == kFixedH) {
      O_T_M = geometry_.O_T_H;
    } else if (part.frame == kEE) {
      O_T_M = O_T_EE;
    } else {
      if (!draw_arm) continue;
      O_T_M = part.frame == kFixedO ? Eigen::Isometry3d::Identity() : pose[static_cast<size_t>(part.frame)];
    }
    r.draw(part.mesh, C_T_O * O_T_M);
  }
}

}  // namespace sa::camera_relay
