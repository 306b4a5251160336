// The rasterizer against independent pinhole projections: coverage, depth order, clipping,
// shading, and the follower scene (the peg where its pose projects, moving into the hole).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sa/camera_relay/meshes.hpp"
#include "sa/camera_relay/renderer.hpp"
#include "sa/camera_relay/scene.hpp"
#include "sa/robot_model/robot_model.hpp"

namespace {

using namespace sa::camera_relay;

bool same(Rgb a, Rgb b) { return a.r == b.r && a.g == b.g && a.b == b.b; }

// A square quad of half-size h in the plane z = depth of the camera frame, facing the camera.
Mesh quad(double h, Rgb c) {
  Mesh m;
  m.color = c;
  m.vertices = {{-float(h), -float(h), 0}, {float(h), -float(h), 0}, {float(h), float(h), 0}, {-float(h), float(h), 0}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

// The peg's orange at any shading level (shading scales all channels alike); no other
// scene colour has this hue.
bool is_peg(Rgb c) { return c.r > 40 && c.r > 2.5 * c.b && c.g < 0.7 * c.r && c.g > 0.3 * c.r; }

Eigen::Isometry3d at(double x, double y, double z) {
  return Eigen::Isometry3d(Eigen::Translation3d(x, y, z));
}

TEST(Renderer, SquareCoversExactlyThePixelsWhoseCentresProjectInside) {
  const Intrinsics k = Intrinsics::centred(160, 120, 100.0);
  Renderer r(k);
  r.set_light({0, 0, -1}, 1.0);  // ambient 1: the colour is exact
  r.clear({0, 0, 0});
  const Rgb red{200, 10, 10};
  // Square of side 0.2 m at 1 m, offset so its edges fall between pixel centres.
  const double x0 = 0.0123, y0 = -0.0311, h = 0.1, z = 1.0;
  r.draw(quad(h, red), at(x0, y0, z));
  // Independent projection: u = fx x / z + cx.
  const double u_lo = k.fx * (x0 - h) / z + k.cx, u_hi = k.fx * (x0 + h) / z + k.cx;
  const double v_lo = k.fy * (y0 - h) / z + k.cy, v_hi = k.fy * (y0 + h) / z + k.cy;
  int wrong = 0, inside = 0;
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const bool in = u >= u_lo && u < u_hi && v >= v_lo && v < v_hi;
      inside += in;
      const bool drawn = same(r.image().at(u, v), red);
      wrong += in != drawn;
    }
  }
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(inside, 20 * 20);
  // Depth: 1/z at a covered pixel.
  EXPECT_NEAR(r.inverse_depth(80, 60), 1.0 / z, 1e-6);
  EXPECT_EQ(r.inverse_depth(5, 5), 0.0f);
}

TEST(Renderer, NearerSurfaceWinsWhateverTheDrawingOrder) {
  const Intrinsics k = Intrinsics::centred(64, 48, 50.0);
  const Rgb near_c{250, 0, 0}, far_c{0, 0, 250};
  for (int order = 0; order < 2; ++order) {
    Renderer r(k);
    r.set_light({0, 0, -1}, 1.0);
    r.clear({0, 0, 0});
    // Far quad large, near quad small, both centred: the centre shows the near one.
    if (order == 0) {
      r.draw(quad(3.0, far_c), at(0, 0, 2.0));
      r.draw(quad(0.1, near_c), at(0, 0, 1.0));
    } else {
      r.draw(quad(0.1, near_c), at(0, 0, 1.0));
      r.draw(quad(3.0, far_c), at(0, 0, 2.0));
    }
    EXPECT_TRUE(same(r.image().at(32, 24), near_c)) << "order " << order;
    EXPECT_TRUE(same(r.image().at(2, 2), far_c)) << "order " << order;
    EXPECT_NEAR(r.inverse_depth(32, 24), 1.0, 1e-6);
    EXPECT_NEAR(r.inverse_depth(2, 2), 0.5, 1e-6);
  }
}

TEST(Renderer, InterpenetratingPlanesSplitWhereTheirDepthsCross) {
  // Plane A tilted about the camera's y axis: depth z = 1 + 0.5 x. Plane B at z = 1.
  // Left of x = 0 A is nearer, right of it B: the split is at the image centre column.
  const Intrinsics k = Intrinsics::centred(100, 20, 50.0);
  Renderer r(k);
  r.set_light({0, 0, -1}, 1.0);
  r.clear({0, 0, 0});
  Mesh a = quad(0.8, {255, 0, 0});
  Eigen::Isometry3d T = at(0, 0, 1.0);
  T.linear() = Eigen::AngleAxisd(std::atan(0.5), Eigen::Vector3d::UnitY()).toRotationMatrix().transpose();
  r.draw(a, T);
  r.draw(quad(0.8, {0, 0, 255}), at(0, 0, 1.0));
  // Independent: a point at image column u looks along x/z = (u - cx) / fx; on A, z - 1 = 0.5 x.
  const Eigen::Vector3d xa = T.linear().col(0);
  const double slope = xa.z() / xa.x();  // dz/dx on plane A
  ASSERT_NEAR(std::abs(slope), 0.5, 1e-9);
  for (int u : {20, 30, 45, 55, 70, 80}) {
    const double ray = (u - k.cx) / k.fx;            // x/z along the ray
    const double z_a = 1.0 / (1.0 - slope * ray);    // z = 1 + slope x, x = ray z
    const bool a_nearer = z_a < 1.0;
    const Rgb px = r.image().at(u, 10);
    EXPECT_EQ(px.r == 255, a_nearer) << "u " << u;
    EXPECT_NEAR(1.0 / r.inverse_depth(u, 10), std::min(z_a, 1.0), 1e-4) << "u " << u;
  }
}

TEST(Renderer, SharedEdgesLeaveNoGapsAndNoOverlap) {
  // A fan of thin triangles around a centre covers a regular polygon: every pixel whose
  // centre is well inside must be drawn (no cracks between the triangles).
  const Intrinsics k = Intrinsics::centred(200, 200, 200.0);
  Renderer r(k);
  r.set_light({0, 0, -1}, 1.0);
  r.clear({0, 0, 0});
  Mesh fan;
  fan.color = {255, 255, 255};
  fan.vertices.push_back({0, 0, 0});
  const int n = 97;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * std::numbers::pi * i / n + 0.1;
    fan.vertices.push_back({float(0.4 * std::cos(a)), float(0.4 * std::sin(a)), 0});
  }
  for (int i = 0; i < n; ++i) fan.triangles.push_back({0, uint32_t(1 + i), uint32_t(1 + (i + 1) % n)});
  r.draw(fan, at(0.0013, -0.0021, 1.0));
  int holes = 0;
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const double x = (u - k.cx) / k.fx - 0.0013, y = (v - k.cy) / k.fy + 0.0021;
      if (std::hypot(x, y) < 0.4 * std::cos(std::numbers::pi / n) - 0.01 && r.image().at(u, v).r != 255) ++holes;
    }
  }
  EXPECT_EQ(holes, 0);
}

TEST(Renderer, GeometryBehindTheCameraIsClippedNotMirrored) {
  const Intrinsics k = Intrinsics::centred(64, 48, 50.0);
  Renderer r(k);
  r.clear({0, 0, 0});
  r.draw(quad(0.5, {255, 255, 255}), at(0, 0, -1.0));
  int drawn = 0;
  for (uint8_t b : r.image().pixels) drawn += b != 0;
  EXPECT_EQ(drawn, 0);
  // A floor plane crossing the near plane (under the camera, extending behind it): only the
  // part in front is visible, in the lower half of the image (y down).
  Mesh floor = quad(5.0, {255, 255, 255});
  Eigen::Isometry3d T = at(0, 0.5, 0);
  T.linear() = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  r.draw(floor, T);
  EXPECT_EQ(r.image().at(32, 5).r, 0);   // above the horizon: nothing
  EXPECT_GT(r.image().at(32, 45).r, 0);  // below: the floor
}

TEST(Renderer, LambertShadingFollowsTheLightAngle) {
  const Intrinsics k = Intrinsics::centred(32, 32, 40.0);
  Renderer r(k);
  const double ambient = 0.2;
  for (double deg : {0.0, 60.0, 120.0}) {
    // Normal of the quad is -z (toward the camera); light at angle deg from it.
    const double a = deg * std::numbers::pi / 180;
    r.set_light({std::sin(a), 0, -std::cos(a)}, ambient);
    r.clear({0, 0, 0});
    r.draw(quad(1.0, {200, 200, 200}), at(0, 0, 1.0));
    const double expect = 200 * (ambient + (1 - ambient) * std::max(0.0, std::cos(a)));
    EXPECT_NEAR(r.image().at(16, 16).r, expect, 1.0) << deg;
  }
}

// ---- the follower scene ---------------------------------------------------------------

struct SceneFixture : ::testing::Test {
  sa::robot_model::RobotModel arm{sa::robot_model::panda_description()};
  sa::robot_model::ModelData data;
  SceneGeometry g;
  SceneFixture() { g.O_T_H = at(0.5, 0.0, 0.1); }

  // Joint configuration putting the peg tip at height h above the hole centre, axis down.
  sa::robot_model::Vector7 q_at(double h) {
    Eigen::Isometry3d H_T_EE = at(0, 0, h);
    H_T_EE.linear() = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()).toRotationMatrix();
    const Eigen::Isometry3d O_T_F = g.O_T_H * H_T_EE * g.F_T_EE().inverse();
    arm.set_tool(Eigen::Isometry3d::Identity());
    sa::robot_model::Vector7 q;
    EXPECT_TRUE(arm.inverse_kinematics(O_T_F, sa::robot_model::panda_ready_q(), q, data));
    return q;
  }
};

TEST_F(SceneFixture, PegAppearsWhereItsPoseProjects) {
  const Intrinsics k = Intrinsics::centred(640, 480, 600.0);
  SceneModel scene(g, arm);
  Renderer r(k, scene.max_vertices());
  CameraPlacement p;
  p.azimuth = std::numbers::pi / 3;
  const Eigen::Isometry3d O_T_C = place_camera(g.O_T_H, p);
  const ArmPose pose = arm_pose(arm, q_at(0.06), data);
  scene.render(r, O_T_C, pose);
  // Independent projection of points on the peg's axis (between tip and top face).
  const Eigen::Isometry3d O_T_EE = pose[7] * g.F_T_EE();
  int hits = 0;
  for (double s : {-0.01, -0.025, -0.04}) {
    const Eigen::Vector3d p_C = O_T_C.inverse() * (O_T_EE * Eigen::Vector3d(0, 0, s));
    const Eigen::Vector2d uv = project(k, p_C);
    ASSERT_TRUE(uv.x() > 0 && uv.x() < 640 && uv.y() > 0 && uv.y() < 480);
    const Rgb px = r.image().at(int(std::lround(uv.x())), int(std::lround(uv.y())));
    hits += is_peg(px);
  }
  EXPECT_EQ(hits, 3);
  // A point of the fixture top between the hole and the camera shows the fixture colour.
  const Eigen::Vector3d side_C = O_T_C.inverse() * (g.O_T_H * Eigen::Vector3d(0.02, 0.035, 0.0));
  const Eigen::Vector2d uv = project(k, side_C);
  const Rgb fixture = r.image().at(int(uv.x()), int(uv.y()));
  const double base = scene.colors().fixture.b;
  EXPECT_GT(fixture.b, fixture.r);  // bluish grey
  EXPECT_LE(fixture.b, base + 1);
  // Depth at the peg axis pixel is that of the peg's front surface: nearer than the axis
  // point by at most radius / cos(elevation) (the ray meets the side obliquely).
  const Eigen::Vector3d mid_C = O_T_C.inverse() * (O_T_EE * Eigen::Vector3d(0, 0, -0.025));
  const Eigen::Vector2d m = project(k, mid_C);
  const double z = 1.0 / r.inverse_depth(int(std::lround(m.x())), int(std::lround(m.y())));
  EXPECT_GT(z, mid_C.z() - 0.02 / std::cos(p.elevation) - 1e-3);
  EXPECT_LT(z, mid_C.z() + 1e-3);
}

int count_peg_pixels(const Renderer& r) {
  int n = 0;
  const RgbImage& im = r.image();
  for (int v = 0; v < im.height; ++v) {
    for (int u = 0; u < im.width; ++u) n += is_peg(im.at(u, v));
  }
  return n;
}

TEST_F(SceneFixture, PegVisiblyMovesIntoTheHole) {
  const Intrinsics k = Intrinsics::centred(640, 480, 600.0);
  SceneModel scene(g, arm);
  Renderer r(k, scene.max_vertices());
  CameraPlacement p;
  p.azimuth = -std::numbers::pi / 3;
  const Eigen::Isometry3d O_T_C = place_camera(g.O_T_H, p);
  int above = 0, in10 = 0, in25 = 0;
  for (auto [h, out] : {std::pair{0.02, &above}, std::pair{-0.01, &in10}, std::pair{-0.025, &in25}}) {
    scene.render(r, O_T_C, arm_pose(arm, q_at(h), data), false);  // peg only: no finger in front
    *out = count_peg_pixels(r);
  }
  // Above the hole the whole 50 mm side shows; 10 mm in, 40 mm of it; 25 mm in, half
  // (perspective makes the fractions approximate).
  EXPECT_GT(above, 2000);
  EXPECT_GT(in10, 0.65 * above);
  EXPECT_LT(in10, 0.92 * above);
  EXPECT_GT(in25, 0.35 * above);
  EXPECT_LT(in25, 0.65 * above);
  // The tip, once inside, is hidden by the fixture top: its projection shows the fixture.
  scene.render(r, O_T_C, arm_pose(arm, q_at(-0.02), data));
  const Eigen::Vector3d tip_C = O_T_C.inverse() * (g.O_T_H * Eigen::Vector3d(0.0, 0.0, -0.02));
  const Eigen::Vector2d uv = project(k, tip_C);
  const Rgb px = r.image().at(int(std::lround(uv.x())), int(std::lround(uv.y())));
  EXPECT_FALSE(is_peg(px)) << int(px.r) << "," << int(px.g) << "," << int(px.b);
  // ... while a point 5 mm above the mouth on the camera side of the peg shows the peg.
  const Eigen::Vector3d dir_H = (g.O_T_H.inverse() * O_T_C.translation()).normalized();
  const Eigen::Vector3d side_H(0.019 * dir_H.x() / std::hypot(dir_H.x(), dir_H.y()),
                               0.019 * dir_H.y() / std::hypot(dir_H.x(), dir_H.y()), 0.005);
  const Eigen::Vector2d uv2 = project(k, O_T_C.inverse() * (g.O_T_H * side_H));
  EXPECT_TRUE(is_peg(r.image().at(int(std::lround(uv2.x())), int(std::lround(uv2.y())))));
}

TEST(Meshes, RingCoversTheAnnulusExactly) {
  // Area of the triangulated ring = area(outer) - area(inner), for a hexagon in a rectangle.
  const Polygon2 inner = hexagon_polygon(0.011);
  const Polygon2 outer = {{0.6, -0.6}, {0.6, 0.6}, {-0.45, 0.6}, {-0.45, -0.6}};
  const Mesh m = ring(inner, outer, 0.0, {});
  double area = 0.0;
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d a = m.vertices[t[0]].cast<double>(), b = m.vertices[t[1]].cast<double>(),
                          c = m.vertices[t[2]].cast<double>();
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  const double hex = 1.5 * std::sqrt(3.0) * 0.011 * 0.011;
  EXPECT_NEAR(area, 1.05 * 1.2 - hex, 1e-6);
}

}  // namespace
