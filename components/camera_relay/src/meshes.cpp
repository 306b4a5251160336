#include "sa/camera_relay/meshes.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace sa::camera_relay {
namespace {

uint32_t add_vertex(Mesh& m, const Eigen::Vector3d& p) {
  m.vertices.push_back(p.cast<float>());
  return static_cast<uint32_t>(m.vertices.size() - 1);
}

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

}  // namespace

Polygon2 circle_polygon(double radius, int sides) {
  Polygon2 p;
  for (int i = 0; i < sides; ++i) {
    const double a = 2.0 * std::numbers::pi * i / sides;
    p.emplace_back(radius * std::cos(a), radius * std::sin(a));
  }
  return p;
}

Polygon2 rectangle_polygon(double half_x, double half_y) {
  return {{half_x, -half_y}, {half_x, half_y}, {-half_x, half_y}, {-half_x, -half_y}};
}

Polygon2 hexagon_polygon(double side) { return circle_polygon(side, 6); }

Mesh prism(const Polygon2& profile, double z0, double z1, bool caps, Rgb color) {
  Mesh m;
  m.color = color;
  const auto n = static_cast<uint32_t>(profile.size());
  for (const auto& p : profile) add_vertex(m, {p.x(), p.y(), z0});
  for (const auto& p : profile) add_vertex(m, {p.x(), p.y(), z1});
  for (uint32_t i = 0; i < n; ++i) {
    const uint32_t j = (i + 1) % n;
    m.triangles.push_back({i, j, n + j});
    m.triangles.push_back({i, n + j, n + i});
  }
  if (caps) {
    // Fans from vertex 0 (the profiles used here are convex).
    for (uint32_t i = 1; i + 1 < n; ++i) {
      m.triangles.push_back({0, i + 1, i});
      m.triangles.push_back({n, n + i, n + i + 1});
    }
  }
  return m;
}

Mesh box(const Eigen::Vector3d& half, Rgb color) {
  return prism(rectangle_polygon(half.x(), half.y()), -half.z(), half.z(), true, color);
}

Mesh rod(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, int sides, Rgb color) {
  const Eigen::Vector3d axis = b - a;
  const double len = axis.norm();
  if (len < 1e-9) return Mesh{{}, {}, color};
  Mesh m = prism(circle_polygon(radius, sides), 0.0, len, true, color);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis / len).toRotationMatrix();
  T.translation() = a;
  Mesh out;
  out.color = color;
  out.append(m, T);
  return out;
}

double ray_distance(const Polygon2& outline, const Eigen::Vector2d& dir) {
  double best = std::numeric_limits<double>::infinity();
  const size_t n = outline.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = outline[i];
    const Eigen::Vector2d& b = outline[(i + 1) % n];
    // Solve t * dir = a + s * (b - a) for t >= 0, s in [0, 1].
    const Eigen::Vector2d e = b - a;
    const double den = cross2(dir, e);
    if (std::abs(den) < 1e-15) continue;
    const double t = cross2(a, e) / den;
    const double s = cross2(a, dir) / den;
    if (t >= 0.0 && s >= -1e-12 && s <= 1.0 + 1e-12) best = std::min(best, t);
  }
  return best;
}

Mesh ring(const Polygon2& inner, const Polygon2& outer, double z, Rgb color) {
  std::vector<double> angles;
  for (const auto* poly : {&inner, &outer}) {
    for (const auto& p : *poly) angles.push_back(std::atan2(p.y(), p.x()));
  }
  std::sort(angles.begin(), angles.end());
  angles.erase(std::unique(angles.begin(), angles.end(), [](double a, double b) { return std::abs(a - b) < 1e-12; }),
               angles.end());
  Mesh m;
  m.color = color;
  const auto n = static_cast<uint32_t>(angles.size());
  for (double a : angles) {
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    const Eigen::Vector2d pi = ray_distance(inner, d) * d;
    const Eigen::Vector2d po = ray_distance(outer, d) * d;
    add_vertex(m, {pi.x(), pi.y(), z});
    add_vertex(m, {po.x(), po.y(), z});
  }
  for (uint32_t k = 0; k < n; ++k) {
    const uint32_t i0 = 2 * k, o0 = 2 * k + 1;
    const uint32_t i1 = 2 * ((k + 1) % n), o1 = i1 + 1;
    m.triangles.push_back({i0, o0, o1});
    m.triangles.push_back({i0, o1, i1});
  }
  return m;
}

}  // namespace sa::camera_relay
