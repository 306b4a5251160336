// BoxLcp against independent solutions: brute-force enumeration of every row state
// combination (the boxed LCP with a positive definite matrix has exactly one solution), the
// closed form of a point mass on a plane, and ODE's friction-bound semantics.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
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

// The normal rows (every third, from 0) of a contact problem alone: ODE's first pass.
Problem normal_rows(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, int contacts) {
  Problem p;
  p.A = Eigen::MatrixXd(contacts, contacts);
  p.b.resize(contacts);
  p.lo = Eigen::VectorXd::Zero(contacts);
  p.hi = Eigen::VectorXd::Constant(contacts, kInf);
  for (int c = 0; c < contacts; ++c) {
    p.b[c] = b[3 * c];
    for (int d = 0; d < contacts; ++d) p.A(c, d) = A(3 * c, 3 * d);
  }
  return p;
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
    if (std::abs(push) > mu * load_n) {
      EXPECT_GT(lcp.w()[1] * -push, 0.0);
    }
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
    const auto n_ref = brute_force(normal_rows(p.A, p.b, contacts));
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


// A real contact set on which the pivoting cycled from its warm start (task F, the peg tip on
// the hole bottom at three points next to two wall contacts: nearly redundant rows), captured
// from `sa bench sim --task F`. The solver must still end at the solution: checked on the
// complementarity conditions themselves.
TEST(BoxLcp, NearlyRedundantContactsStillSolve) {
  constexpr int n = 15;
  const double a[n * n] = {
    1.0556410192766048, -0.017285165072823881, 0.17217337022556425, -0.53975131964288869, 0.054155976060200534, 0.74865140097885918, 0.068000002509601531, 0.69610844945003014, 0.79898793426919512, 0.066189575807767881, 0.69589679613002453, 0.79809980411663295, 0.070006132472438559, 0.69604108038319024, 0.80102841704795757,
    -0.017285165072823867, 0.20698821591609876, 0.2990132906795151, -0.23648057605889228, 0.21372380527434831, -0.13053482697327873, 0.20893882574601322, 0.24998550310153803, -0.17058634171254153, 0.20997659872464805, 0.24969495078098539, -0.17084700342170639, 0.20701929930200433, 0.25054065312169027, -0.16998706555678311,
    0.17217337022556409, 0.29901329067951499, 1.4883483969717919, -1.2352739047447714, 0.36542982813164476, -0.43647964206273726, 0.34566135954164845, 1.3607849598391393, -0.61043017509401853, 0.35047419822433101, 1.36069962120331, -0.61128545659045119, 0.33619816302677197, 1.3612301830070235, -0.60847258955719552,
    -0.53975131964288869, -0.23648057605889211, -1.2352739047447716, 1.1983560246530633, -0.31537887003002091, 0.069074696862086157, -0.30498443149250837, -1.3530074148973237, 0.18723165240695777, -0.30809494077425265, -1.3517002304057424, 0.1887719725456421, -0.29828894538351097, -1.3552086528339542, 0.183690687253873,
    0.054155976060200534, 0.21372380527434817, 0.3654298281316446, -0.31537887003002074, 0.2287300754497818, -0.10288378701576187, 0.22416887113848744, 0.34496037886063574, -0.14473160735950491, 0.2252499854055928, 0.34459228286914689, -0.14510718770473993, 0.22204364778289881, 0.34562722987129985, -0.1438681743943582,
    0.74865140097885929, -0.13053482697327867, -0.43647964206273721, 0.069074696862086157, -0.10288378701576192, 0.78272956841067531, -0.084874615117475474, -0.0075806178418093249, 0.88472446924144788, -0.088093834607975818, -0.0056522304275012335, 0.88529624525033779, -0.079706098108083587, -0.011143094065535805, 0.88339962632560676,
    0.068000002509601462, 0.20893882574601308, 0.34566135954164828, -0.30498443149250815, 0.22416887113848744, -0.08487461511747546, 0.22867402300394654, 0.33504125338892965, -0.12264811730884316, 0.22130010149410503, 0.33469372570438954, -0.12301447338598147, 0.21842248578302062, 0.33566368771429106, -0.12180592296321185,
    0.69610844945003025, 0.24998550310153797, 1.3607849598391397, -1.3530074148973239, 0.34496037886063596, -0.0075806178418094654, 0.33504125338892993, 1.5527987296325667, -0.12990456004128131, 0.33827165004939169, 1.5505650416749148, -0.13198505318806308, 0.32787752803073539, 1.5562039056496089, -0.12511765796943664,
    0.7989879342691949, -0.17058634171254153, -0.61043017509401853, 0.18723165240695808, -0.14473160735950502, 0.88472446924144765, -0.12264811730884327, -0.12990456004128131, 1.0160442806328156, -0.1267014423798416, -0.12796384618279247, 1.0165692417000307, -0.11599610624141284, -0.13355347674349877, 1.0144980388347888,
    0.066189575807767881, 0.20997659872464802, 0.35047419822433107, -0.30809494077425265, 0.22524998540559285, -0.088093834607975818, 0.2213001014941052, 0.33827165004939158, -0.12670144237984154, 0.23061765637168438, 0.33791899497031819, -0.12707115794620252, 0.21933793261111037, 0.33890441503398522, -0.12585151869026318,
    0.69589679613002442, 0.24969495078098528, 1.3606996212033098, -1.3517002304057422, 0.34459228286914706, -0.0056522304275013254, 0.33469372570438966, 1.5505650416749144, -0.12796384618279222, 0.33791899497031819, 1.5486775213173596, -0.12997783725212744, 0.32754019199905116, 1.5538333732356771, -0.12333072943401599,
    0.79809980411663339, -0.17084700342170631, -0.61128545659045119, 0.18877197254564196, -0.14510718770473996, 0.88529624525033823, -0.12301447338598144, -0.13198505318806264, 1.0165692417000314, -0.12707115794620247, -0.12997783725212714, 1.017325380822472, -0.11635475185973186, -0.13574159301871994, 1.0150509195457591,
    0.070006132472438559, 0.20701929930200422, 0.33619816302677202, -0.29828894538351097, 0.2220436477828989, -0.079706098108083601, 0.2184224857830207, 0.32787752803073533, -0.11599610624141278, 0.21933793261111037, 0.32754019199905104, -0.11635475185973193, 0.2249176030166708, 0.32848014602174297, -0.11517164783249577,
    0.69604108038319035, 0.2505406531216901, 1.3612301830070233, -1.355208652833954, 0.3456272298712999, -0.011143094065535708, 0.33566368771429106, 1.5562039056496084, -0.13355347674349835, 0.33890441503398516, 1.5538333732356771, -0.13574159301872002, 0.32848014602174291, 1.5601931122826, -0.12851769678479877,
    0.80102841704795724, -0.16998706555678308, -0.60847258955719541, 0.18369068725387303, -0.14386817439435828, 0.88339962632560654, -0.1218059229632119, -0.12511765796943655, 1.0144980388347888, -0.1258515186902632, -0.12333072943401603, 1.0150509195457587, -0.11517164783249575, -0.12851769678479896, 1.0133184395555392};
  const double b[n] = {-0.30103268324821991, 1.2667472495727952, -3.4304803058858906, 2.7247694406851157, 1.1856241938083143, 0.518181295732277, 1.433311811326788, -3.1701144906614549, 1.4609671750188322, 1.3748024841693554, -3.1669100957244871, 1.4642937957509041, 1.4059715114027507, -3.1760207121522281, 1.4533176176573124};
  BoxLcp lcp;
  lcp.resize(n);
  for (int i = 0; i < n; ++i) {
    lcp.b()[i] = b[i];
    for (int j = 0; j < n; ++j) lcp.A()(i, j) = a[i * n + j];
  }
  // The warm start it came with (the previous substep's states): 0 free, 1 lower, 2 upper.
  const int guess[n] = {0, 1, 1, 0, 1, 1, 0, 0, 1, 0, 0, 1, 0, 2, 1};
  for (int i = 0; i < n; ++i) lcp.set_guess(i, static_cast<BoxLcp::State>(guess[i]));
  const double mu = 0.25;  // task F's material pair
  for (int c = 0; c < 5; ++c) {
    lcp.set_bounds(3 * c, 0.0, kInf);
    lcp.set_friction(3 * c + 1, 3 * c, mu);
    lcp.set_friction(3 * c + 2, 3 * c, mu);
  }
  const BoxLcp::Result r = lcp.solve();
  EXPECT_TRUE(r.converged);
  const Eigen::VectorXd x = lcp.x();
  const Eigen::VectorXd w = lcp.w();
  // The friction boxes: mu times the frictionless normal forces (enumerated).
  const Eigen::Map<const Eigen::Matrix<double, n, n, Eigen::RowMajor>> A(a);
  const Eigen::Map<const Eigen::VectorXd> b_map(b, n);
  const auto n_ref = brute_force(normal_rows(A, b_map, 5));
  ASSERT_EQ(n_ref.size(), 1u);
  const double tol_x = 1e-9 * x.cwiseAbs().maxCoeff();
  const double tol_w = 1e-9 * b_map.cwiseAbs().maxCoeff();
  for (int i = 0; i < n; ++i) {
    const bool normal = i % 3 == 0;
    const double lo = normal ? 0.0 : -mu * n_ref[0][i / 3];
    const double hi = normal ? kInf : mu * n_ref[0][i / 3];
    EXPECT_GE(x[i], lo - tol_x) << "row " << i;
    EXPECT_LE(x[i], hi + tol_x) << "row " << i;
    if (x[i] > lo + tol_x && x[i] < hi - tol_x) {
      EXPECT_NEAR(w[i], 0.0, tol_w) << "row " << i << " is free";
    }
    if (x[i] <= lo + tol_x && hi > lo) {
      EXPECT_GE(w[i], -tol_w) << "row " << i << " at its lower bound";
    }
    if (x[i] >= hi - tol_x && hi > lo) {
      EXPECT_LE(w[i], tol_w) << "row " << i << " at its upper bound";
    }
  }
  std::printf("15-row nearly redundant contact set: %d pivoting iterations, converged %d\n", r.iterations, r.converged);
}

// A wedged peg on which the pivoting does not converge at all (captured from a study trial;
// tests/unit/sim_physics/data). The answer must then still be a near-solution: inside its
// bounds, with complementarity residuals small against the problem's scale. (The pivoting's
// last iterate, which the solver used to return, put 1 kN on a contact and flung the peg out
// of the bore.) Reference: projected Gauss-Seidel run to a fixed point, independently here.
TEST(BoxLcp, WithoutConvergenceTheAnswerIsStillANearSolution) {
  const char* root = std::getenv("SA_SOURCE_DIR");
  ASSERT_NE(root, nullptr);
  std::ifstream in(std::string(root) + "/tests/unit/sim_physics/data/box_lcp_unconverged_f_wedge.txt");
  ASSERT_TRUE(in.good());
  std::string line;
  std::stringstream body;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] != '#') body << line << '\n';
  }
  int n = 0;
  body >> n;
  ASSERT_GT(n, 0);
  ASSERT_LE(n, BoxLcp::kMaxRows);
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) body >> A(i, j);
  }
  Eigen::VectorXd b(n), lo(n), hi(n), mu(n);
  std::vector<int> findex(static_cast<size_t>(n)), guess(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    const size_t u = static_cast<size_t>(i);
    std::string slo, shi;
    body >> b[i] >> slo >> shi >> findex[u] >> mu[i] >> guess[u];
    lo[i] = std::stod(slo);
    hi[i] = std::stod(shi);
  }
  ASSERT_FALSE(body.fail());
  BoxLcp lcp;
  lcp.resize(n);
  lcp.A() = A;
  lcp.b() = b;
  for (int i = 0; i < n; ++i) {
    const size_t u = static_cast<size_t>(i);
    if (findex[u] >= 0) lcp.set_friction(i, findex[u], mu[i]);
    else lcp.set_bounds(i, lo[i], hi[i]);
    lcp.set_guess(i, static_cast<BoxLcp::State>(guess[u]));
  }
  const BoxLcp::Result r = lcp.solve();
  const Eigen::VectorXd x = lcp.x();
  // Reference: the frictionless normal forces, then friction boxes from them (the solver's
  // two phases), each solved by Gauss-Seidel sweeps until nothing moves.
  auto gauss_seidel = [&](const Eigen::VectorXd& l, const Eigen::VectorXd& h) {
    Eigen::VectorXd z = Eigen::VectorXd::Zero(n);
    for (int sweep = 0; sweep < 200000; ++sweep) {
      double change = 0.0;
      for (int i = 0; i < n; ++i) {
        const double zi = std::clamp(z[i] - (A.row(i).dot(z) - b[i]) / A(i, i), l[i], h[i]);
        change = std::max(change, std::abs(zi - z[i]));
        z[i] = zi;
      }
      if (change < 1e-13) break;
    }
    return z;
  };
  Eigen::VectorXd l1 = lo, h1 = hi;
  for (int i = 0; i < n; ++i) {
    if (findex[static_cast<size_t>(i)] >= 0) l1[i] = h1[i] = 0.0;
  }
  const Eigen::VectorXd z1 = gauss_seidel(l1, h1);
  Eigen::VectorXd l2 = l1, h2 = h1;
  for (int i = 0; i < n; ++i) {
    const int j = findex[static_cast<size_t>(i)];
    if (j >= 0) h2[i] = mu[i] * std::max(0.0, z1[j]), l2[i] = -h2[i];
  }
  const Eigen::VectorXd z = gauss_seidel(l2, h2);
  const double scale = z.cwiseAbs().maxCoeff();
  std::printf("wedge, %d rows: converged %d after %d iterations; largest force %.1f (reference %.1f), largest "
              "difference %.3g\n", n, r.converged, r.iterations, x.cwiseAbs().maxCoeff(), scale,
              (x - z).cwiseAbs().maxCoeff());
  for (int i = 0; i < n; ++i) {
    EXPECT_GE(x[i], l2[i] - 1e-6 * scale) << "row " << i;
    EXPECT_LE(x[i], h2[i] + 1e-6 * scale) << "row " << i;
  }
  // The rows are nearly redundant, so forces may shift between them; what acts on the bodies,
  // J^T x, is what A x - b measures: the two answers' residual velocities agree.
  const Eigen::VectorXd w = A * x - b, w_ref = A * z - b;
  EXPECT_LT((w - w_ref).cwiseAbs().maxCoeff(), 0.02 * b.cwiseAbs().maxCoeff());
  EXPECT_LT(x.cwiseAbs().maxCoeff(), 2.0 * scale);
}

}  // namespace
}  // namespace sa::sim
