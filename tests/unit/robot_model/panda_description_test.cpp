// The Panda description: physical consistency of the published data, and the inertia
// helpers (combine, transform_inertia) against direct sums over point masses.
#include "sa/robot_model/robot_description.hpp"

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

namespace sa::robot_model {
namespace {

struct PointMass {
  double m;
  Eigen::Vector3d p;
};

// Mass, COM and inertia about the COM by direct summation.
LinkInertia sum_points(const std::vector<PointMass>& pts) {
  LinkInertia l;
  for (const auto& pt : pts) {
    l.mass += pt.m;
    l.com += pt.m * pt.p;
  }
  l.com /= l.mass;
  for (const auto& pt : pts) {
    const Eigen::Vector3d r = pt.p - l.com;
    l.inertia(0, 0) += pt.m * (r.y() * r.y() + r.z() * r.z());
    l.inertia(1, 1) += pt.m * (r.x() * r.x() + r.z() * r.z());
    l.inertia(2, 2) += pt.m * (r.x() * r.x() + r.y() * r.y());
    l.inertia(0, 1) -= pt.m * r.x() * r.y();
    l.inertia(0, 2) -= pt.m * r.x() * r.z();
    l.inertia(1, 2) -= pt.m * r.y() * r.z();
  }
  l.inertia(1, 0) = l.inertia(0, 1);
  l.inertia(2, 0) = l.inertia(0, 2);
  l.inertia(2, 1) = l.inertia(1, 2);
  return l;
}

std::vector<PointMass> random_points(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  std::uniform_real_distribution<double> m(0.1, 2.0);
  std::vector<PointMass> pts;
  for (int i = 0; i < n; ++i) pts.push_back({m(rng), Eigen::Vector3d(u(rng), u(rng), u(rng))});
  return pts;
}

void expect_inertia_eq(const LinkInertia& a, const LinkInertia& b) {
  EXPECT_NEAR(a.mass, b.mass, 1e-12);
  EXPECT_LT((a.com - b.com).norm(), 1e-12);
  EXPECT_LT((a.inertia - b.inertia).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(PandaDescription, LinkInertiasArePhysicallyConsistent) {
  const RobotDescription r = panda_description();
  double total = 0.0;
  for (int i = 0; i < kDof; ++i) {
    const LinkInertia& l = r.links[static_cast<size_t>(i)];
    EXPECT_GT(l.mass, 0.0);
    total += l.mass;
    EXPECT_LT((l.inertia - l.inertia.transpose()).cwiseAbs().maxCoeff(), 1e-15);
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(l.inertia).eigenvalues();
    EXPECT_GT(ev.minCoeff(), 0.0) << "link " << i + 1;
    // Principal moments of a real body satisfy the triangle inequality.
    EXPECT_GE(ev[0] + ev[1], ev[2]) << "link " << i + 1;
  }
  // Gaz et al. 2019: about 16.1 kg for links 1-7 (the vendor states 18 kg with base and hand).
  EXPECT_NEAR(total, 16.06, 0.05);
}

TEST(PandaDescription, LimitsAndReadyPose) {
  const RobotDescription r = panda_description();
  const Vector7 q = panda_ready_q();
  for (int i = 0; i < kDof; ++i) {
    EXPECT_LT(r.limits.q_min[i], r.limits.q_max[i]);
    EXPECT_GT(q[i], r.limits.q_min[i]);
    EXPECT_LT(q[i], r.limits.q_max[i]);
    EXPECT_GT(r.limits.dq_max[i], 0.0);
    EXPECT_GT(r.limits.tau_max[i], 0.0);
  }
  EXPECT_TRUE(r.F_T_EE.isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_EQ(r.payload.mass, 0.0);
  EXPECT_NEAR(r.gravity_O.norm(), 9.81, 1e-12);
}

TEST(PandaDescription, HandInertiaInFlange) {
  const LinkInertia hand = panda_hand_inertia_in_flange();
  EXPECT_NEAR(hand.mass, 0.73, 1e-15);
  // (-0.01, 0, 0.03) in the hand frame, rotated -pi/4 about z.
  const double s = 0.01 * std::sqrt(0.5);
  EXPECT_LT((hand.com - Eigen::Vector3d(-s, s, 0.03)).norm(), 1e-15);
  // Rotation about z keeps the principal moments and leaves z principal.
  Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(hand.inertia).eigenvalues();
  EXPECT_LT((ev - Eigen::Vector3d(0.001, 0.0017, 0.0025)).norm(), 1e-15);
  EXPECT_NEAR(hand.inertia(2, 2), 0.0017, 1e-15);
  // Hand x axis at -pi/4: inertia about (1, -1, 0)/sqrt2 is the hand's Ixx.
  const Eigen::Vector3d x_H(std::sqrt(0.5), -std::sqrt(0.5), 0.0);
  EXPECT_NEAR(x_H.dot(hand.inertia * x_H), 0.001, 1e-15);
}

TEST(InertiaHelpers, CombineEqualsTheSumOfTheParts) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 10; ++trial) {
    const auto a = random_points(rng, 5);
    const auto b = random_points(rng, 4);
    std::vector<PointMass> all = a;
    all.insert(all.end(), b.begin(), b.end());
    expect_inertia_eq(combine(sum_points(a), sum_points(b)), sum_points(all));
  }
  // A massless part changes nothing.
  const auto a = random_points(rng, 3);
  expect_inertia_eq(combine(sum_points(a), LinkInertia{}), sum_points(a));
}

TEST(InertiaHelpers, TransformMovesThePoints) {
  std::mt19937 rng(4);
  for (int trial = 0; trial < 10; ++trial) {
    const auto pts_B = random_points(rng, 6);
    Eigen::Isometry3d A_T_B = Eigen::Isometry3d::Identity();
    A_T_B.linear() = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
    A_T_B.translation() = Eigen::Vector3d(0.1, -0.3, 0.7);
    std::vector<PointMass> pts_A;
    for (const auto& pt : pts_B) pts_A.push_back({pt.m, A_T_B * pt.p});
    expect_inertia_eq(transform_inertia(sum_points(pts_B), A_T_B), sum_points(pts_A));
  }
}

}  // namespace
}  // namespace sa::robot_model
