// BoxLcp against independent solutions: brute-force enumeration of every row state
// combination (the boxed LCP with a positive definite matrix has exactly one solution), the
// closed form of a point mass on a plane, and ODE's friction-bound semantics.
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "sa/sim/box_lcp.hpp"

namespace sa::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Problem {
  Eigen::MatrixXd A;
  Eigen::VectorXd b, lo, hi;
};

Problem random_problem(std::mt19937& rng, int n) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_int_distribution<int> kind(0, 2);
  Problem p;
  Eigen::MatrixXd G(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) G(i, j) = N(rng);
  }
  p.A = G * G.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
  p.b.resize(n);
  p.lo.resize(n);
  p.hi.resize(n);
  for (int i = 0; i < n; ++i) {
    p.b[i] = 2.0 * N(rng);
    switch (kind(rng)) {
      case 0: p.lo[i] = 0.0, p.hi[i] = kInf; break;                   // a normal row
      case 1: p.lo[i] = -0.5, p.hi[i] = 0.5; break;                   // a box
      default: p.lo[i] = -kInf, p.hi[i] = kInf; break;                // unbounded
    }
  }
  return p;
}

// Every assignment of {lo, free, hi} to the rows; the one whose linear solution satisfies
// all conditions.
std::vector<Eigen::VectorXd> brute_force(const Problem& p) {
  const int n = static_cast<int>(p.b.size());
  int combos = 1;
  for (int i = 0; i < n; ++i) combos *= 3;
  std::vector<Eigen::VectorXd> solutions;
  for (int c = 0; c < combos; ++c) {
    std::vector<int> s(static_cast<size_t>(n));
    int code = c;
    bool valid = true;
    for (int i = 0; i < n; ++i) {
      s[static_cast<size_t>(i)] = code % 3;
      code /= 3;
      if ((s[static_cast<size_t>(i)] == 1 && !std::isfinite(p.lo[i])) ||
          (s[static_cast<size_t>(i)] == 2 && !std::isfinite(p.hi[i]))) {
        valid = false;
      }
    }
    if (!valid) continue;
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n, n);
    Eigen::VectorXd r(n);
    for (int i = 0; i < n; ++i) {
      const int si = s[static_cast<size_t>(i)];
      if (si == 0) {
        K.row(i) = p.A.row(i);
        r[i] = p.b[i];
      } else {
        K(i, i) = 1.0;
        r[i] = si == 1 ? p.lo[i] : p.hi[i];
      }
    }
    const Eigen::VectorXd x = K.fullPivLu().solve(r);
    const Eigen::VectorXd w = p.A * x - p.b;
    bool ok = true;
    for (int i = 0; i < n && ok; ++i) {
      const int si = s[static_cast<size_t>(i)];
      if (si == 0) ok = x[i] >= p.lo[i] - 1e-12 && x[i] <= p.hi[i] + 1e-12;
      if (si == 1) ok = w[i] >= -1e-12;
      if (si == 2) ok = w[i] <= 1e-12;
    }
    if (ok) solutions.push_back(x);
  }
  return solutions;
}

void load(BoxLcp& lcp, const Problem& p) {
  const int n = static_cast<int>(p.b.size());
  lcp.resize(n);
  lcp.A() = p.A;
  lcp.b() = p.b;
  for (int i = 0; i < n; ++i) lcp.set_bounds(i, p.lo[i], p.hi[i]);
}

TEST(BoxLcp, MatchesTheEnumeratedSolutionOfRandomPositiveDefiniteProblems) {
  std::mt19937 rng(7);
  BoxLcp lcp;
  int iterations = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Problem p = random_problem(rng, 1 + trial % 7);
    const std::vector<Eigen::VectorXd> ref = brute_force(p);
    ASSERT_EQ(ref.size(), 1u) << "a positive definite boxed LCP has one solution";
    load(lcp, p);
    const BoxLcp::Result r = lcp.solve();
    ASSERT_TRUE(r.converged) << "trial " << trial;
    iterations += r.iterations;
    EXPECT_LT((Eigen::VectorXd(lcp.x()) - ref[0]).cwiseAbs().maxCoeff(), 1e-9) << "trial " << trial;
  }
  std::printf("300 problems of 1-7 rows: %.2f iterations on average\n", iterations / 300.0);
}

TEST(BoxLcp, AnyWarmStartGivesTheSameSolution) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> state(0, 2);
  BoxLcp lcp;
  for (int trial = 0; trial < 100; ++trial) {
    const Problem p = random_problem(rng, 6);
    load(lcp, p);
    ASSERT_TRUE(lcp.solve().converged);
    const Eigen::VectorXd x0 = lcp.x();
    load(lcp, p);
    for (int i = 0; i < 6; ++i) lcp.set_guess(i, static_cast<BoxLcp::State>(state(rng)));
    ASSERT_TRUE(lcp.solve().converged);
    EXPECT_LT((Eigen::VectorXd(lcp.x()) - x0).cwiseAbs().maxCoeff(), 1e-9);
  }
}

// A point mass on a plane (rows: normal, two tangents; A = I / m): the normal force carries
// the load, friction holds a tangential push up to mu N and then slides at mu N.
TEST(BoxLcp, PointMassOnAPlaneSticksBelowMuNAndSlidesAtMuN) {
  const double m = 2.0, mu = 0.4, load_n = 10.0;
  BoxLcp lcp;
  for (const double push : {1.0, 3.9, 4.1, 8.0, -6.0}) {
    lcp.resize(3);
    lcp.A() = Eigen::Matrix3d::Identity() / m;
    // b = what the contact must cancel (acceleration units): load into the plane, push along t1.
    lcp.b() = Eigen::Vector3d(load_n / m, push / m, 0.0);
    lcp.set_bounds(0, 0.0, kInf);
    lcp.set_friction(1, 0, mu);
    lcp.set_friction(2, 0, mu);
    ASSERT_TRUE(lcp.solve().converged);
    EXPECT_NEAR(lcp.x()[0], load_n, 1e-12);
    const double expected = std::abs(push) <= mu * load_n ? push : std::copysign(mu * load_n, push);
    EXPECT_NEAR(lcp.x()[1], expected, 1e-12) << "push " << push;
    EXPECT_NEAR(lcp.x()[2], 0.0, 1e-12);
    // Sliding: the tangential residual w points with the push (the mass accelerates).
    if (std::abs(push) > mu * load_n) EXPECT_GT(lcp.w()[1] * -push, 0.0);
  }
  // Pulled off the plane: no normal force, so no friction either.
  lcp.resize(3);
  lcp.A() = Eigen::Matrix3d::Identity() / m;
  lcp.b() = Eigen::Vector3d(-1.0, 2.0, 0.0);
  lcp.set_bounds(0, 0.0, kInf);
  lcp.set_friction(1, 0, mu);
  lcp.set_friction(2, 0, mu);
  ASSERT_TRUE(lcp.solve().converged);
  EXPECT_EQ(Eigen::Vector3d(lcp.x()).norm(), 0.0);
}

// Coupled contacts: the friction bounds are mu times the normal forces of the frictionless
// solution (ODE's dSolveLCP order), then the whole problem is solved with those bounds fixed.
TEST(BoxLcp, FrictionBoundsComeFromTheFrictionlessNormalForces) {
  std::mt19937 rng(3);
  std::normal_distribution<double> N(0.0, 1.0);
  BoxLcp lcp;
  for (int trial = 0; trial < 50; ++trial) {
    const int contacts = 2;
    const int n = 3 * contacts;
    Eigen::MatrixXd G(n, 4);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < 4; ++j) G(i, j) = N(rng);
    }
    Problem p;
    p.A = G * G.transpose() + 0.05 * Eigen::MatrixXd::Identity(n, n);
    p.b.resize(n);
    for (int i = 0; i < n; ++i) p.b[i] = N(rng) + (i % 3 == 0 ? 1.0 : 0.0);
    const double mu = 0.3;
    // Reference, phase 1: the normal rows alone (friction held at zero).
    Problem normals;
    normals.A = Eigen::MatrixXd(contacts, contacts);
    normals.b.resize(contacts);
    normals.lo = Eigen::VectorXd::Zero(contacts);
    normals.hi = Eigen::VectorXd::Constant(contacts, kInf);
    for (int a = 0; a < contacts; ++a) {
      normals.b[a] = p.b[3 * a];
      for (int c = 0; c < contacts; ++c) normals.A(a, c) = p.A(3 * a, 3 * c);
    }
    const auto n_ref = brute_force(normals);
    ASSERT_EQ(n_ref.size(), 1u);
    // Phase 2: every row, the friction boxes fixed.
    p.lo.resize(n);
    p.hi.resize(n);
    for (int a = 0; a < contacts; ++a) {
      p.lo[3 * a] = 0.0;
      p.hi[3 * a] = kInf;
      for (int m = 1; m < 3; ++m) {
        p.lo[3 * a + m] = -mu * n_ref[0][a];
        p.hi[3 * a + m] = mu * n_ref[0][a];
      }
    }
    const auto ref = brute_force(p);
    ASSERT_EQ(ref.size(), 1u);
    lcp.resize(n);
    lcp.A() = p.A;
    lcp.b() = p.b;
    for (int a = 0; a < contacts; ++a) {
      lcp.set_bounds(3 * a, 0.0, kInf);
      lcp.set_friction(3 * a + 1, 3 * a, mu);
      lcp.set_friction(3 * a + 2, 3 * a, mu);
    }
    ASSERT_TRUE(lcp.solve().converged);
    EXPECT_LT((Eigen::VectorXd(lcp.x()) - ref[0]).cwiseAbs().maxCoeff(), 1e-9) << "trial " << trial;
  }
}

}  // namespace
}  // namespace sa::sim
