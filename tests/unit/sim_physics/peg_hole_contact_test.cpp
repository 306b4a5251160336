// Analytic peg-in-hole contacts against closed forms and brute-force geometry: depths,
// normals (radial in the bore, axial on the faces), feature choice, support of flat
// contacts, and the ODE user-class path (dCollide) with ODE's normal convention.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "sa/sim/ode.hpp"
#include "sa/sim/peg_hole_contact.hpp"
#include "sa/sim/peg_hole_geoms.hpp"
#include "sa/sim/probe.hpp"

namespace sa::sim {
namespace {

constexpr double kPi = std::numbers::pi;

struct Fixture {
  double r = 0.02, clr = 0.07e-3;
  PegGeometry peg{Profile::circle(0.02), 0.05};
  HoleGeometry hole;
  ColliderSettings settings;
  Fixture() {
    hole.bore = Profile::circle(r + 0.5 * clr);
    hole.depth = 0.03;
    hole.outer_half_x = hole.outer_half_y = 0.05;
  }
};

// Peg pose: tip at (x, y, z) in H, tilt about H x and y (see probe_pose).
Eigen::Isometry3d pose(double x, double y, double z, double rx = 0.0, double ry = 0.0) {
  return probe_pose(Eigen::Vector2d(x, y), Eigen::Vector2d(rx, ry), z);
}

std::vector<ContactPoint> collide(PegHoleCollider& c, const Eigen::Isometry3d& T) {
  std::vector<ContactPoint> out(32);
  out.resize(static_cast<size_t>(c.collide(T, out.data(), 32)));
  return out;
}

TEST(PegHoleContact, FarAboveOrCentredInTheBoreThereIsNoContact) {
  Fixture f;
  PegHoleCollider c(f.peg, f.hole, f.settings);
  EXPECT_TRUE(collide(c, pose(0, 0, 0.01)).empty());
  EXPECT_TRUE(collide(c, pose(0.002, 0, 1e-3)).empty());
  // Centred, 10 mm deep: 35 um radial gap all round.
  EXPECT_TRUE(collide(c, pose(0, 0, -0.01)).empty());
  EXPECT_TRUE(collide(c, pose(0.03e-3, 0, -0.01)).empty());
}

TEST(PegHoleContact, OffsetPegInTheBoreTouchesTheWallAtTipAndMouthWithExactDepthAndRadialNormals) {
  Fixture f;
  PegHoleCollider c(f.peg, f.hole, f.settings);
  const double gap = 0.5 * f.clr;
  for (double a : {0.0, 0.7, 2.0, 4.0}) {
    const double e = 2e-6;  // penetration
    const Eigen::Vector2d dir(std::cos(a), std::sin(a));
    const auto pts = collide(c, pose((gap + e) * dir.x(), (gap + e) * dir.y(), -0.01));
    ASSERT_EQ(pts.size(), 2u) << a;
    bool tip = false, mouth = false;
    for (const auto& p : pts) {
      // Two circles of radii r and R with centres d apart overlap radially by r + d - R.
      EXPECT_NEAR(p.depth, e, 1e-10);
      EXPECT_NEAR(p.penetration, e, 1e-10);
      EXPECT_NEAR(p.normal.z(), 0.0, 1e-12);              // radial
      EXPECT_NEAR(p.normal.head<2>().dot(dir), -1.0, 1e-9);  // pushes the peg back to the axis
      // At the offset direction (to 1e-4 rad: the depth is flat there, 2 nm over 1e-4 rad).
      EXPECT_NEAR(std::atan2(p.position.y(), p.position.x()), std::atan2(dir.y(), dir.x()), 1e-4);
      tip |= p.feature == ContactFeature::kPegRimBoreWall && std::abs(p.position.z() + 0.01) < 1e-12;
      mouth |= p.feature == ContactFeature::kBoreRimPegSide && p.position.z() == 0.0;
    }
    EXPECT_TRUE(tip && mouth) << a;
  }
}

TEST(PegHoleContact, TiltedPegInTheBoreHasTheBruteForceDeepestPointAndAPegSideNormalAtTheMouth) {
  Fixture f;
  PegHoleCollider c(f.peg, f.hole, f.settings);
  const double tilt = 1.0 * kPi / 180;
  // Tilted about x the axis leans to -y going up: 5 mm deep and 40 um toward +y, the tip rim
  // touches the +y wall and the mouth's -y edge cuts into the peg side (two-point contact).
  const Eigen::Isometry3d T = pose(0.0, 40e-6, -0.005, tilt, 0.0);
  const auto pts = collide(c, T);
  ASSERT_FALSE(pts.empty());
  // Brute force: deepest tip-rim point outside the bore (dense rim sampling).
  double brute_tip = 0.0;
  for (int k = 0; k < 200000; ++k) {
    const double th = 2 * kPi * k / 200000;
    const Eigen::Vector3d p = T * Eigen::Vector3d(f.r * std::cos(th), f.r * std::sin(th), 0.0);
    brute_tip = std::max(brute_tip, p.head<2>().norm() - f.hole.bore.circumradius());
  }
  // Brute force: deepest mouth point inside the peg's side.
  double brute_mouth = 0.0;
  const double R = f.hole.bore.circumradius();
  for (int k = 0; k < 200000; ++k) {
    const double th = 2 * kPi * k / 200000;
    const Eigen::Vector3d b = T.inverse() * Eigen::Vector3d(R * std::cos(th), R * std::sin(th), 0.0);
    if (b.z() < 0.0 && b.z() > -f.peg.length) brute_mouth = std::max(brute_mouth, f.r - b.head<2>().norm());
  }
  double tip = 0.0, mouth = 0.0;
  for (const auto& p : pts) {
    if (p.feature == ContactFeature::kPegRimBoreWall) {
      tip = std::max(tip, p.depth);
      EXPECT_NEAR(p.normal.z(), 0.0, 1e-12);
    }
    if (p.feature == ContactFeature::kBoreRimPegSide) {
      mouth = std::max(mouth, p.depth);
      // Normal of the peg side wall: perpendicular to the peg axis.
      EXPECT_NEAR(p.normal.dot(T.linear().col(2)), 0.0, 1e-9);
    }
  }
  ASSERT_GT(brute_tip, 0.0);
  ASSERT_GT(brute_mouth, 0.0);
  EXPECT_NEAR(tip, brute_tip, 1e-9);
  EXPECT_NEAR(mouth, brute_mouth, 1e-9);
}

TEST(PegHoleContact, PegRestingOnTheTopSurfaceGetsAxialContactsThatSpanItsSupport) {
  Fixture f;
  PegHoleCollider c(f.peg, f.hole, f.settings);
  const double e = 1e-6;
  const auto pts = collide(c, pose(1e-3, 0.0, -e));
  ASSERT_GE(pts.size(), 3u);
  // The overlap crescent lies at x > 0; its support must not be a line.
  Eigen::Vector2d lo(1, 1), hi(-1, -1);
  for (const auto& p : pts) {
    EXPECT_NEAR(p.normal.z(), 1.0, 1e-12);  // axial
    EXPECT_NEAR(p.penetration, e, 1e-12);
    EXPECT_NEAR(p.depth, e + f.settings.face_skin, 1e-12);
    EXPECT_TRUE(p.feature == ContactFeature::kPegRimTopSurface || p.feature == ContactFeature::kBoreRimPegFace);
    lo = lo.cwiseMin(p.position.head<2>());
    hi = hi.cwiseMax(p.position.head<2>());
  }
  EXPECT_GT(hi.y() - lo.y(), 0.03);   // spans the crescent's chord (about 40 mm)
  EXPECT_GT(hi.x() - lo.x(), 0.015);  // and its depth toward +x
  // Just above the top surface but inside the skin: contact without penetration.
  const auto skin = collide(c, pose(1e-3, 0.0, 0.5 * f.settings.face_skin));
  ASSERT_FALSE(skin.empty());
  for (const auto& p : skin) EXPECT_EQ(p.penetration, 0.0);
}

TEST(PegHoleContact, PegOnTheBottomHasAxialContactsAllRound) {
  Fixture f;
  PegHoleCollider c(f.peg, f.hole, f.settings);
  const double e = 3e-6;
  const auto pts = collide(c, pose(0.0, 0.0, -f.hole.depth - e));
  ASSERT_GE(pts.size(), 3u);
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (const auto& p : pts) {
    EXPECT_EQ(p.feature, ContactFeature::kPegRimHoleBottom);
    EXPECT_NEAR(p.normal.z(), 1.0, 1e-12);
    EXPECT_NEAR(p.penetration, e, 1e-12);
    sum += p.position.head<2>();
  }
  // Support surrounds the axis.
  EXPECT_LT(sum.norm() / static_cast<double>(pts.size()), 0.5 * f.r);
}

TEST(PegHoleContact, FlatFaceContactOfPolygonsIsSupportedAtBothEndsOfTheFace) {
  for (int shape = 0; shape < 2; ++shape) {
    const double clr = 0.1e-3;
    PegGeometry peg;
    HoleGeometry hole;
    Eigen::Vector2d face_normal;
    if (shape == 0) {
      peg.section = Profile::rectangle(0.0175, 0.0125);
      hole.bore = Profile::rectangle(0.0175 + clr / 2, 0.0125 + clr / 2);
      face_normal = Eigen::Vector2d(0, 1);
    } else {
      peg.section = Profile::hexagon(0.011);
      hole.bore = Profile::hexagon(0.011 + clr / std::sqrt(3.0));
      face_normal = Eigen::Vector2d(std::cos(kPi / 6), std::sin(kPi / 6));
    }
    peg.length = 0.05;
    hole.outer_half_x = hole.outer_half_y = 0.05;
    PegHoleCollider c(peg, hole);
    // Peg frame has y flipped (RotX(pi)); push along the H face normal.
    const double e = 2e-6;
    const Eigen::Vector2d off = (clr / 2 + e) * face_normal;
    const auto pts = collide(c, pose(off.x(), off.y(), -0.01));
    int at_tip = 0, at_mouth = 0;
    double span_tip = 0.0;
    std::vector<Eigen::Vector3d> tips;
    for (const auto& p : pts) {
      EXPECT_NEAR(p.depth, e, 1e-10) << shape;
      EXPECT_NEAR(p.normal.head<2>().dot(face_normal), -1.0, 1e-9) << shape;
      if (p.feature == ContactFeature::kPegRimBoreWall) {
        ++at_tip;
        for (const auto& q : tips) span_tip = std::max(span_tip, (q - p.position).norm());
        tips.push_back(p.position);
      }
      if (p.feature == ContactFeature::kBoreRimPegSide) ++at_mouth;
    }
    EXPECT_GE(at_tip, 2) << shape;
    EXPECT_GE(at_mouth, 2) << shape;
    // The tip support spans the face: the corners of the touching edge.
    const double face_len = shape == 0 ? 0.035 : 0.011;
    EXPECT_NEAR(span_tip, face_len, 1e-9) << shape;
  }
}

TEST(PegHoleContact, OdeUserClassesReportTheSameContactsWithOdesNormalConvention) {
  Fixture f;
  PegHoleCollider c(f.peg, f.hole, f.settings);
  Eigen::Isometry3d O_T_H = Eigen::Isometry3d::Identity();
  O_T_H.translation() = Eigen::Vector3d(0.4, 0.1, 0.2);
  O_T_H.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  GeomHandle hole = create_hole_geom(c, O_T_H);
  GeomHandle peg = create_peg_geom(c);
  const Eigen::Isometry3d H_T_P = pose(0.5 * f.clr + 3e-6, 0.0, -0.01);
  const Eigen::Isometry3d O_T_P = O_T_H * H_T_P;
  dMatrix3 R;
  rotation_to_ode(O_T_P.linear(), R);
  dGeomSetRotation(peg.get(), R);
  dGeomSetPosition(peg.get(), O_T_P.translation().x(), O_T_P.translation().y(), O_T_P.translation().z());
  std::array<dContactGeom, 16> g{};
  const int n = dCollide(peg.get(), hole.get(), 16, g.data(), sizeof(dContactGeom));
  const auto ref = collide(c, H_T_P);
  ASSERT_EQ(n, static_cast<int>(ref.size()));
  ASSERT_GT(n, 0);
  for (int i = 0; i < n; ++i) {
    // Normal points into o1 = the peg: moving the peg along it separates.
    EXPECT_LT((to_eigen(g[i].normal) - O_T_H.linear() * ref[static_cast<size_t>(i)].normal).norm(), 1e-12);
    EXPECT_LT((to_eigen(g[i].pos) - O_T_H * ref[static_cast<size_t>(i)].position).norm(), 1e-12);
    EXPECT_NEAR(g[i].depth, ref[static_cast<size_t>(i)].depth, 1e-15);
    EXPECT_EQ(g[i].g1, peg.get());
  }
  // Reversed order: normals flip (they point into o1 = the hole).
  const int m = dCollide(hole.get(), peg.get(), 16, g.data(), sizeof(dContactGeom));
  ASSERT_EQ(m, n);
  for (int i = 0; i < m; ++i) {
    EXPECT_LT((to_eigen(g[i].normal) + O_T_H.linear() * ref[static_cast<size_t>(i)].normal).norm(), 1e-12);
    EXPECT_EQ(g[i].g1, hole.get());
  }
  // The broad phase boxes contain the geometry.
  dReal aabb[6];
  dGeomGetAABB(hole.get(), aabb);
  EXPECT_LE(aabb[0], O_T_H.translation().x() - 0.05);
  EXPECT_GE(aabb[5], O_T_H.translation().z() - 1e-12);
}

TEST(PegHoleContact, RespectsTheContactCap) {
  Fixture f;
  f.settings.max_contacts = 3;
  PegHoleCollider c(f.peg, f.hole, f.settings);
  EXPECT_LE(collide(c, pose(1e-3, 0.0, -1e-6)).size(), 3u);
  EXPECT_THROW(PegHoleCollider(f.peg, f.hole, ColliderSettings{.max_contacts = 0}), std::exception);
}

}  // namespace
}  // namespace sa::sim
