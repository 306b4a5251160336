// The default peg tool: geometry, mass and inertia against closed forms and a numerical
// integration over the cylinder; overrides; validation.
#include "sa/robot_model/tool.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

#include "sa/common/error.hpp"

namespace sa::robot_model {
namespace {

constexpr double kPi = std::numbers::pi;

Eigen::Matrix3d about_point(const LinkInertia& l, const Eigen::Vector3d& o) {
  const Eigen::Vector3d r = l.com - o;
  return l.inertia + l.mass * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
}

TEST(PegTool, DefaultGeometryAndMass) {
  const Tool t = default_peg_tool();
  // Tip: TCP 0.1034 m + peg 0.05 m along z_F, axes parallel to F.
  EXPECT_LT((t.F_T_EE.translation() - Eigen::Vector3d(0, 0, 0.1534)).norm(), 1e-15);
  EXPECT_TRUE(t.F_T_EE.linear().isIdentity(0.0));
  // Ø40 x 50 mm at 1400 kg/m^3.
  const double m_peg = kPi * 0.02 * 0.02 * 0.05 * 1400.0;
  EXPECT_NEAR(m_peg, 0.08796, 1e-5);
  EXPECT_NEAR(t.payload.mass, 0.73 + m_peg, 1e-12);
  const double s = 0.01 * std::sqrt(0.5);
  const Eigen::Vector3d com_hand(-s, s, 0.03);
  const Eigen::Vector3d com_peg(0, 0, 0.1034 + 0.025);
  EXPECT_LT((t.payload.com - (0.73 * com_hand + m_peg * com_peg) / (0.73 + m_peg)).norm(), 1e-14);
}

TEST(PegTool, PegInertiaMatchesNumericalIntegrationOverTheCylinder) {
  const Tool t = default_peg_tool({.with_hand = false});
  const double r0 = 0.02;
  const double L = 0.05;
  const double m = t.payload.mass;
  const double rho = m / (kPi * r0 * r0 * L);
  // Midpoint rule in cylindrical coordinates about the COM (z in [-L/2, L/2]).
  const int nr = 60;
  const int nt = 64;
  const int nz = 60;
  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
  for (int ir = 0; ir < nr; ++ir) {
    const double r = (ir + 0.5) * r0 / nr;
    for (int it = 0; it < nt; ++it) {
      const double th = (it + 0.5) * 2 * kPi / nt;
      for (int iz = 0; iz < nz; ++iz) {
        const double z = -L / 2 + (iz + 0.5) * L / nz;
        const double dm = rho * r * (r0 / nr) * (2 * kPi / nt) * (L / nz);
        const Eigen::Vector3d p(r * std::cos(th), r * std::sin(th), z);
        I += dm * (p.squaredNorm() * Eigen::Matrix3d::Identity() - p * p.transpose());
      }
    }
  }
  EXPECT_LT((t.payload.inertia - I).cwiseAbs().maxCoeff(), 1e-3 * I.maxCoeff());
  EXPECT_LT((t.payload.com - Eigen::Vector3d(0, 0, 0.1284)).norm(), 1e-15);
}

TEST(PegTool, HandAndPegInertiasAddAboutTheFlange) {
  // Inertias about a fixed point are additive, whatever the combined COM.
  const Tool with = default_peg_tool();
  const Tool peg = default_peg_tool({.with_hand = false});
  const LinkInertia hand = panda_hand_inertia_in_flange();
  const Eigen::Vector3d o = Eigen::Vector3d::Zero();
  EXPECT_LT((about_point(with.payload, o) - about_point(peg.payload, o) - about_point(hand, o)).cwiseAbs().maxCoeff(),
            1e-15);
}

TEST(PegTool, OverridesLengthMassAndCom) {
  const Eigen::Vector3d com(0.001, 0.0, 0.13);
  const Tool t = default_peg_tool({.length = 0.06, .mass = 0.2, .com_F = com, .with_hand = false});
  EXPECT_NEAR(t.F_T_EE.translation().z(), 0.1034 + 0.06, 1e-15);
  EXPECT_EQ(t.payload.mass, 0.2);
  EXPECT_LT((t.payload.com - com).norm(), 1e-15);
  EXPECT_NEAR(t.payload.inertia(2, 2), 0.5 * 0.2 * 0.02 * 0.02, 1e-15);
}

TEST(PegTool, InvalidSpecsThrow) {
  EXPECT_THROW(default_peg_tool({.length = 0.0}), ConfigError);
  EXPECT_THROW(default_peg_tool({.mass = -0.1}), ConfigError);
  EXPECT_THROW(default_peg_tool({.mass = std::numeric_limits<double>::quiet_NaN()}), ConfigError);
  EXPECT_THROW(default_peg_tool({.com_F = Eigen::Vector3d(0, std::numeric_limits<double>::infinity(), 0)}),
               ConfigError);
  EXPECT_THROW(default_peg_tool({.radius = -1.0}), ConfigError);
}

TEST(FlangeTool, IsTheBareFlange) {
  const Tool t = flange_tool();
  EXPECT_TRUE(t.F_T_EE.isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_EQ(t.payload.mass, 0.0);
}

}  // namespace
}  // namespace sa::robot_model
