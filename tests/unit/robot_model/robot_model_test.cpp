// Physics checks of RobotModel against independent computations: the DH definition built
// from elementary transforms, finite differences of FK and of the energies, the
// Newton-Euler / composite-body / kinetic-energy identities, and closed forms.
#include "sa/robot_model/robot_model.hpp"

#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "sa/common/error.hpp"
#include "sa/robot_model/tool.hpp"

namespace sa::robot_model {
namespace {

constexpr double kPi = std::numbers::pi;

Vector7 random_q(std::mt19937& rng, const JointLimits& L, double margin = 0.05) {
  Vector7 q;
  for (int i = 0; i < kDof; ++i) {
    std::uniform_real_distribution<double> u(L.q_min[i] + margin, L.q_max[i] - margin);
    q[i] = u(rng);
  }
  return q;
}

Vector7 random_vector(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Vector7 v;
  for (int i = 0; i < kDof; ++i) v[i] = u(rng);
  return v;
}

Vector7 unit(int i) { return Vector7::Unit(i); }

// Rotation vector of R (log map), computed through Eigen's AngleAxis (not rotation_error).
Eigen::Vector3d log_so3(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

// A tool with a non-trivial rotation and offset, so that the EE frame differs from F.
Eigen::Isometry3d odd_tool() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized())).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.03, -0.02, 0.15);
  return T;
}

RobotDescription without_gravity() {
  RobotDescription r = panda_description();
  r.gravity_O.setZero();
  return r;
}

class RobotModelTest : public ::testing::Test {
 protected:
  RobotModel model{panda_description()};
  ModelData d;
  std::mt19937 rng{20240611u};
};

// ---------------------------------------------------------------- kinematics

TEST_F(RobotModelTest, ReadyPoseFlangeMatchesReference) {
  const Vector7 q = panda_ready_q();
  model.forward_kinematics(q, d);
  const Eigen::Vector3d p = d.O_T[7].translation();
  // Reference: flange at about (0.307, 0, 0.590) m, hand TCP at about (0.307, 0, 0.487) m.
  EXPECT_NEAR(p.x(), 0.307, 1e-3);
  EXPECT_NEAR(p.y(), 0.0, 1e-9);
  EXPECT_NEAR(p.z(), 0.590, 1e-3);
  // In the ready pose the flange points straight down.
  EXPECT_NEAR(d.O_T[7].linear().col(2).z(), -1.0, 1e-12);

  Eigen::Isometry3d F_T_TCP = Eigen::Isometry3d::Identity();
  F_T_TCP.translation().z() = kPandaHandTcpOffset;
  model.set_tool(F_T_TCP);
  const Eigen::Vector3d tcp = model.ee_pose(q, d).translation();
  EXPECT_NEAR(tcp.x(), 0.307, 1e-3);
  EXPECT_NEAR(tcp.y(), 0.0, 1e-9);
  EXPECT_NEAR(tcp.z(), 0.487, 1e-3);
}

TEST_F(RobotModelTest, FrameAtZeroIsTheStackedDhOffsets) {
  // q = 0: the arm is straight up; closed form from the DH table.
  model.forward_kinematics(Vector7::Zero(), d);
  EXPECT_TRUE(d.O_T[7].translation().isApprox(Eigen::Vector3d(0.088, 0.0, 0.333 + 0.316 + 0.384 - 0.107), 1e-12));
  EXPECT_TRUE(d.O_T[3].translation().isApprox(Eigen::Vector3d(0.0825, 0.0, 0.333 + 0.316), 1e-12));
}

TEST_F(RobotModelTest, ForwardKinematicsEqualsElementaryDhProduct) {
  const RobotDescription& r = model.description();
  model.set_tool(odd_tool());
  for (int trial = 0; trial < 20; ++trial) {
    const Vector7 q = random_q(rng, r.limits, 0.0);
    model.forward_kinematics(q, d);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int i = 0; i < kDof; ++i) {
      const DhRow& dh = r.dh[static_cast<size_t>(i)];
      T = T * Eigen::AngleAxisd(dh.alpha, Eigen::Vector3d::UnitX()) * Eigen::Translation3d(dh.a, 0, 0) *
          Eigen::AngleAxisd(q[i], Eigen::Vector3d::UnitZ()) * Eigen::Translation3d(0, 0, dh.d);
      EXPECT_TRUE(d.O_T[static_cast<size_t>(i)].matrix().isApprox(T.matrix(), 1e-12)) << "frame " << i + 1;
    }
    T = T * Eigen::Translation3d(0, 0, r.flange_d);
    EXPECT_TRUE(d.O_T[7].matrix().isApprox(T.matrix(), 1e-12));
    EXPECT_TRUE(d.O_T[8].matrix().isApprox((T * odd_tool()).matrix(), 1e-12));
  }
}

TEST_F(RobotModelTest, JointMovesDistalFramesAboutItsAxis) {
  // Turning joint i by delta rotates every frame k >= i about the line (p_i, z_i) and
  // leaves frames k < i alone.
  const Vector7 q = random_q(rng, model.limits(), 0.4);
  model.forward_kinematics(q, d);
  const auto before = d.O_T;
  const double delta = 0.3;
  for (int i = 0; i < kDof; ++i) {
    model.forward_kinematics(q + delta * unit(i), d);
    const Eigen::Vector3d z = before[static_cast<size_t>(i)].linear().col(2);
    const Eigen::Vector3d p = before[static_cast<size_t>(i)].translation();
    const Eigen::Isometry3d rot = Eigen::Translation3d(p) * Eigen::AngleAxisd(delta, z) * Eigen::Translation3d(-p);
    for (int k = 0; k < kDof + 2; ++k) {
      const auto u = static_cast<size_t>(k);
      const Eigen::Matrix4d expected = k >= i ? (rot * before[u]).matrix() : before[u].matrix();
      EXPECT_TRUE(d.O_T[u].matrix().isApprox(expected, 1e-12)) << "joint " << i + 1 << " frame " << k;
    }
  }
}

TEST_F(RobotModelTest, GeometricJacobianMatchesFiniteDifferences) {
  model.set_tool(odd_tool());
  const double h = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    const Vector7 q = random_q(rng, model.limits());
    model.jacobians(q, d);
    const Jacobian J = d.J_O;
    for (int i = 0; i < kDof; ++i) {
      const Eigen::Isometry3d Tp = model.ee_pose(q + h * unit(i), d);
      const Eigen::Isometry3d Tm = model.ee_pose(q - h * unit(i), d);
      const Eigen::Vector3d v = (Tp.translation() - Tm.translation()) / (2 * h);
      const Eigen::Vector3d w = log_so3(Tp.linear() * Tm.linear().transpose()) / (2 * h);
      EXPECT_LT((J.block<3, 1>(0, i) - v).norm(), 1e-6) << "joint " << i;
      EXPECT_LT((J.block<3, 1>(3, i) - w).norm(), 1e-6) << "joint " << i;
    }
  }
}

TEST_F(RobotModelTest, BodyJacobianMatchesFiniteDifferencesInEeFrame) {
  model.set_tool(odd_tool());
  const double h = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    const Vector7 q = random_q(rng, model.limits());
    model.jacobians(q, d);
    const Jacobian J_O = d.J_O;
    const Jacobian J_EE = d.J_EE;
    const Eigen::Matrix3d R = d.O_T[8].linear();
    Matrix6 X = Matrix6::Zero();
    X.topLeftCorner<3, 3>() = R.transpose();
    X.bottomRightCorner<3, 3>() = R.transpose();
    EXPECT_TRUE(J_EE.isApprox(X * J_O, 1e-12));
    for (int i = 0; i < kDof; ++i) {
      const Eigen::Isometry3d Tp = model.ee_pose(q + h * unit(i), d);
      const Eigen::Isometry3d Tm = model.ee_pose(q - h * unit(i), d);
      // Body velocity: R^T dp/dt and the rotation vector of R_-^T R_+ (right-trivialised).
      const Eigen::Vector3d v = R.transpose() * (Tp.translation() - Tm.translation()) / (2 * h);
      const Eigen::Vector3d w = log_so3(Tm.linear().transpose() * Tp.linear()) / (2 * h);
      EXPECT_LT((J_EE.block<3, 1>(0, i) - v).norm(), 1e-6) << "joint " << i;
      EXPECT_LT((J_EE.block<3, 1>(3, i) - w).norm(), 1e-6) << "joint " << i;
    }
  }
}

// ---------------------------------------------------------------- dynamics

TEST_F(RobotModelTest, MassMatrixIsSymmetricPositiveDefinite) {
  for (int trial = 0; trial < 50; ++trial) {
    model.mass_matrix(random_q(rng, model.limits(), 0.0), d);
    EXPECT_LT((d.M - d.M.transpose()).cwiseAbs().maxCoeff(), 1e-14);
    const Eigen::SelfAdjointEigenSolver<Matrix7> es(d.M);
    EXPECT_GT(es.eigenvalues().minCoeff(), 1e-4);  // smallest: wrist roll, about 5e-3 kg m^2
  }
}

TEST_F(RobotModelTest, MassMatrixColumnsEqualInverseDynamicsOfUnitAccelerations) {
  // CRBA vs RNEA: M e_i = ID(q, 0, e_i) - ID(q, 0, 0).
  for (int trial = 0; trial < 10; ++trial) {
    const Vector7 q = random_q(rng, model.limits());
    model.mass_matrix(q, d);
    const Matrix7 M = d.M;
    const Vector7 tau0 = model.inverse_dynamics(q, Vector7::Zero(), Vector7::Zero(), d);
    for (int i = 0; i < kDof; ++i) {
      const Vector7 col = model.inverse_dynamics(q, Vector7::Zero(), unit(i), d) - tau0;
      EXPECT_LT((M.col(i) - col).norm(), 1e-10) << "column " << i;
    }
  }
}

TEST_F(RobotModelTest, MassMatrixIsTheHessianOfKineticEnergy) {
  // CRBA vs link-velocity kinetic energy; T is quadratic in dq, so polarisation is exact:
  // M_ij = T(e_i + e_j) - T(e_i) - T(e_j).
  for (int trial = 0; trial < 10; ++trial) {
    const Vector7 q = random_q(rng, model.limits());
    model.mass_matrix(q, d);
    const Matrix7 M = d.M;
    for (int i = 0; i < kDof; ++i) {
      const double Ti = model.kinetic_energy(q, unit(i), d);
      EXPECT_NEAR(M(i, i), 2 * Ti, 1e-12);
      for (int j = 0; j < i; ++j) {
        const double Tij = model.kinetic_energy(q, unit(i) + unit(j), d);
        const double Tj = model.kinetic_energy(q, unit(j), d);
        EXPECT_NEAR(M(i, j), Tij - Ti - Tj, 1e-12) << i << "," << j;
      }
    }
    const Vector7 dq = random_vector(rng, 2.0);
    EXPECT_NEAR(model.kinetic_energy(q, dq, d), 0.5 * dq.dot(M * dq), 1e-12);
  }
}

TEST_F(RobotModelTest, CoriolisMatchesChristoffelSymbolsOfFiniteDifferenceM) {
  // c_i = sum_jk (dM_ij/dq_k - 1/2 dM_jk/dq_i) dq_j dq_k, dM/dq by central differences.
  const double h = 1e-6;
  for (int trial = 0; trial < 5; ++trial) {
    const Vector7 q = random_q(rng, model.limits());
    const Vector7 dq = random_vector(rng, 2.0);
    std::array<Matrix7, kDof> dM{};
    for (int k = 0; k < kDof; ++k) {
      model.mass_matrix(q + h * unit(k), d);
      const Matrix7 Mp = d.M;
      model.mass_matrix(q - h * unit(k), d);
      dM[static_cast<size_t>(k)] = (Mp - d.M) / (2 * h);
    }
    Vector7 c_expected = Vector7::Zero();
    for (int i = 0; i < kDof; ++i) {
      for (int j = 0; j < kDof; ++j) {
        for (int k = 0; k < kDof; ++k) {
          c_expected[i] += (dM[static_cast<size_t>(k)](i, j) - 0.5 * dM[static_cast<size_t>(i)](j, k)) * dq[j] * dq[k];
        }
      }
    }
    model.coriolis(q, dq, d);
    EXPECT_LT((d.c - c_expected).norm(), 1e-6 * (1.0 + c_expected.norm())) << d.c.transpose() << "\n"
                                                                            << c_expected.transpose();
  }
}

TEST_F(RobotModelTest, SkewSymmetryOfMdotMinusTwoC) {
  // dq^T (dM/dt - 2 C) dq = 0 with dM/dt = (M(q + h dq) - M(q - h dq)) / 2h.
  const double h = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    const Vector7 q = random_q(rng, model.limits());
    const Vector7 dq = random_vector(rng, 2.0);
    model.mass_matrix(q + h * dq, d);
    const Matrix7 Mp = d.M;
    model.mass_matrix(q - h * dq, d);
    const Matrix7 Mdot = (Mp - d.M) / (2 * h);
    model.coriolis(q, dq, d);
    const double lhs = dq.dot(Mdot * dq);
    EXPECT_NEAR(lhs, 2 * dq.dot(d.c), 1e-6 * (1.0 + std::abs(lhs)));
    EXPECT_GT(std::abs(lhs), 1e-3);  // the identity is not trivially 0 = 0
  }
}

TEST_F(RobotModelTest, FreeMotionWithoutGravityConservesKineticEnergy) {
  // tau = 0, g = 0: along the motion (dq, ddq), d/dt T = 0.
  RobotModel free_model(without_gravity());
  const double h = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    const Vector7 q = random_q(rng, model.limits());
    const Vector7 dq = random_vector(rng, 2.0);
    const Vector7 ddq = free_model.forward_dynamics(q, dq, Vector7::Zero(), d);
    const double Tp = free_model.kinetic_energy(q + h * dq, dq + h * ddq, d);
    const double Tm = free_model.kinetic_energy(q - h * dq, dq - h * ddq, d);
    EXPECT_NEAR((Tp - Tm) / (2 * h), 0.0, 1e-6 * (1.0 + ddq.norm()));
    EXPECT_GT(ddq.norm(), 1e-2);
  }
}

TEST_F(RobotModelTest, PowerBalanceWithGravityAndTorque) {
  // d/dt (T + V) = dq^T tau along the motion produced by tau.
  const double h = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    const Vector7 q = random_q(rng, model.limits());
    const Vector7 dq = random_vector(rng, 1.5);
    const Vector7 tau = random_vector(rng, 10.0);
    const Vector7 ddq = model.forward_dynamics(q, dq, tau, d);
    auto energy = [&](double t) {
      const Vector7 qt = q + t * dq;
      return model.kinetic_energy(qt, dq + t * ddq, d) + model.potential_energy(qt, d);
    };
    const double power = (energy(h) - energy(-h)) / (2 * h);
    EXPECT_NEAR(power, dq.dot(tau), 1e-5 * (1.0 + std::abs(dq.dot(tau))));
  }
}

TEST_F(RobotModelTest, GravityIsTheGradientOfPotentialEnergy) {
  const double h = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    const Vector7 q = random_q(rng, model.limits());
    model.gravity(q, d);
    const Vector7 g = d.g;
    for (int i = 0; i < kDof; ++i) {
      const double dV = (model.potential_energy(q + h * unit(i), d) - model.potential_energy(q - h * unit(i), d)) / (2 * h);
      EXPECT_NEAR(g[i], dV, 1e-6) << "joint " << i;
    }
    // Joint 1's axis is the gravity axis: gravity can do no work on it.
    EXPECT_NEAR(g[0], 0.0, 1e-12);
  }
}

TEST_F(RobotModelTest, GravityAtStretchedHorizontalPoseIsStaticMoment) {
  // Closed form: the static moment about joint 2's axis is the sum of m_k times the
  // horizontal lever of each link's COM, here from the link COMs in O (FK).
  Vector7 q = Vector7::Zero();
  q[1] = kPi / 2 - 0.2;  // within limits: arm tilted forward
  model.gravity(q, d);
  model.forward_kinematics(q, d);
  const Eigen::Vector3d p2 = d.O_T[1].translation();
  const Eigen::Vector3d z2 = d.O_T[1].linear().col(2);
  double moment = 0.0;
  for (int k = 1; k < kDof; ++k) {
    const LinkInertia& l = model.link_inertia(k);
    const Eigen::Vector3d r = d.O_T[static_cast<size_t>(k)] * l.com - p2;
    moment += z2.dot(r.cross(l.mass * Eigen::Vector3d(0, 0, -9.81)));
  }
  EXPECT_NEAR(d.g[1], -moment, 1e-9);
  EXPECT_GT(std::abs(d.g[1]), 10.0);
}

TEST_F(RobotModelTest, InverseAndForwardDynamicsRoundTrip) {
  for (int trial = 0; trial < 20; ++trial) {
    const Vector7 q = random_q(rng, model.limits());
    const Vector7 dq = random_vector(rng, 2.0);
    const Vector7 ddq = random_vector(rng, 5.0);
    const Vector7 tau = model.inverse_dynamics(q, dq, ddq, d);
    EXPECT_LT((model.forward_dynamics(q, dq, tau, d) - ddq).norm(), 1e-8);
    // And the split M ddq + c + g of update() agrees with the one-pass RNEA.
    model.update(q, dq, d);
    EXPECT_LT((d.M * ddq + d.c + d.g - tau).norm(), 1e-10);
  }
}

TEST_F(RobotModelTest, UpdateFillsTheSameValuesAsTheSingleFunctions) {
  model.set_tool(odd_tool());
  const Vector7 q = random_q(rng, model.limits());
  const Vector7 dq = random_vector(rng, 2.0);
  ModelData a;
  ModelData b;
  model.update(q, dq, a);
  model.jacobians(q, b);
  model.mass_matrix(q, b);
  model.coriolis(q, dq, b);
  model.gravity(q, b);
  EXPECT_TRUE(a.O_T[8].isApprox(b.O_T[8]));
  EXPECT_TRUE(a.J_O.isApprox(b.J_O));
  EXPECT_TRUE(a.J_EE.isApprox(b.J_EE));
  EXPECT_TRUE(a.M.isApprox(b.M));
  EXPECT_TRUE(a.c.isApprox(b.c));
  EXPECT_TRUE(a.g.isApprox(b.g));
}

// ---------------------------------------------------------------- payload

TEST_F(RobotModelTest, PayloadChangesGravityAsItsPotential) {
  const Tool tool = default_peg_tool();
  RobotModel loaded(panda_description());
  loaded.set_payload(tool.payload);
  const double h = 1e-6;
  const double m = tool.payload.mass;
  for (int trial = 0; trial < 10; ++trial) {
    const Vector7 q = random_q(rng, model.limits());
    model.gravity(q, d);
    const Vector7 g_bare = d.g;
    loaded.gravity(q, d);
    const Vector7 g_loaded = d.g;
    for (int i = 0; i < kDof; ++i) {
      // Against the loaded model's own potential ...
      const double dV = (loaded.potential_energy(q + h * unit(i), d) - loaded.potential_energy(q - h * unit(i), d)) / (2 * h);
      EXPECT_NEAR(g_loaded[i], dV, 1e-6);
      // ... and against the payload's potential alone, from the bare arm's flange pose:
      // dg_i = d/dq_i (-m g^T p_com).
      auto V_payload = [&](const Vector7& qq) {
        model.forward_kinematics(qq, d);
        return -m * Eigen::Vector3d(0, 0, -9.81).dot(d.O_T[7] * tool.payload.com);
      };
      const double dVp = (V_payload(q + h * unit(i)) - V_payload(q - h * unit(i))) / (2 * h);
      EXPECT_NEAR(g_loaded[i] - g_bare[i], dVp, 1e-6) << "joint " << i;
    }
  }
}

TEST_F(RobotModelTest, PayloadAddsItsRigidBodyMassMatrix) {
  // Delta M = m Jv_c^T Jv_c + Jw^T (O_R_F I_c O_R_F^T) Jw with J at the payload COM.
  const Tool tool = default_peg_tool();
  RobotModel loaded(panda_description());
  loaded.set_payload(tool.payload);
  RobotModel at_com(panda_description());
  Eigen::Isometry3d F_T_C = Eigen::Isometry3d::Identity();
  F_T_C.translation() = tool.payload.com;
  at_com.set_tool(F_T_C);
  for (int trial = 0; trial < 5; ++trial) {
    const Vector7 q = random_q(rng, model.limits());
    model.mass_matrix(q, d);
    const Matrix7 M_bare = d.M;
    loaded.mass_matrix(q, d);
    const Matrix7 M_loaded = d.M;
    at_com.jacobians(q, d);
    const Eigen::Matrix<double, 3, kDof> Jv = d.J_O.topRows<3>();
    const Eigen::Matrix<double, 3, kDof> Jw = d.J_O.bottomRows<3>();
    const Eigen::Matrix3d R = d.O_T[7].linear();
    const Matrix7 dM = tool.payload.mass * Jv.transpose() * Jv + Jw.transpose() * R * tool.payload.inertia * R.transpose() * Jw;
    EXPECT_LT((M_loaded - M_bare - dM).cwiseAbs().maxCoeff(), 1e-12);
  }
  // Removing the payload restores the bare arm.
  loaded.set_payload(LinkInertia{});
  const Vector7 q = random_q(rng, model.limits());
  model.mass_matrix(q, d);
  const Matrix7 M_bare = d.M;
  loaded.mass_matrix(q, d);
  EXPECT_LT((d.M - M_bare).cwiseAbs().maxCoeff(), 1e-14);
}

TEST_F(RobotModelTest, InvalidDescriptionsAndPayloadsThrow) {
  RobotDescription r = panda_description();
  r.links[2].mass = -1.0;
  EXPECT_THROW(RobotModel{r}, ConfigError);
  r = panda_description();
  r.limits.q_min[3] = r.limits.q_max[3];
  EXPECT_THROW(RobotModel{r}, ConfigError);
  LinkInertia bad{1.0, Eigen::Vector3d::Zero(), Eigen::Vector3d(1.0, -1.0, 1.0).asDiagonal()};
  EXPECT_THROW(model.set_payload(bad), ConfigError);
  Eigen::Isometry3d scaled = Eigen::Isometry3d::Identity();
  scaled.linear() *= 2.0;
  EXPECT_THROW(model.set_tool(scaled), ConfigError);
}

// ---------------------------------------------------------------- inverse kinematics

void expect_within_limits(const Vector7& q, const JointLimits& L) {
  for (int i = 0; i < kDof; ++i) {
    EXPECT_GE(q[i], L.q_min[i]) << "joint " << i;
    EXPECT_LE(q[i], L.q_max[i]) << "joint " << i;
  }
}

TEST_F(RobotModelTest, InverseKinematicsReachesReachableTargets) {
  model.set_tool(default_peg_tool().F_T_EE);
  std::uniform_real_distribution<double> noise(-0.3, 0.3);
  for (int trial = 0; trial < 20; ++trial) {
    const Vector7 q_true = random_q(rng, model.limits(), 0.2);
    const Eigen::Isometry3d target = model.ee_pose(q_true, d);
    Vector7 seed = q_true;
    for (int i = 0; i < kDof; ++i) seed[i] += noise(rng);
    Vector7 q;
    ASSERT_TRUE(model.inverse_kinematics(target, seed, q, d)) << "trial " << trial;
    expect_within_limits(q, model.limits());
    const Eigen::Isometry3d T = model.ee_pose(q, d);
    EXPECT_LT((T.translation() - target.translation()).norm(), 1e-6);
    EXPECT_LT(log_so3(T.linear() * target.linear().transpose()).norm(), 1e-6);
  }
}

TEST_F(RobotModelTest, InverseKinematicsMovesTheReadyPoseAcrossTheTable) {
  const Vector7 ready = panda_ready_q();
  Eigen::Isometry3d target = model.ee_pose(ready, d);
  target.translation() += Eigen::Vector3d(0.15, -0.2, -0.25);
  target.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix() * target.linear();
  Vector7 q;
  ASSERT_TRUE(model.inverse_kinematics(target, ready, q, d));
  expect_within_limits(q, model.limits());
  EXPECT_LT((model.ee_pose(q, d).translation() - target.translation()).norm(), 1e-6);
}

TEST_F(RobotModelTest, InverseKinematicsRespectsLimitsWhenTargetNeedsViolatingThem) {
  // Targets generated beyond the limits (joint 4 stretched past -0.0698 rad, joint 1 past
  // 2.8973 rad): whatever IK returns stays within the limits, and success means the pose.
  const JointLimits& L = model.limits();
  for (int trial = 0; trial < 10; ++trial) {
    Vector7 q_true = random_q(rng, L, 0.2);
    q_true[3] = L.q_max[3] + 0.3;
    if (trial % 2) q_true[0] = L.q_max[0] + 0.2;
    const Eigen::Isometry3d target = model.ee_pose(q_true, d);
    Vector7 q;
    const bool ok = model.inverse_kinematics(target, q_true, q, d);
    expect_within_limits(q, L);
    if (ok) {
      EXPECT_LT((model.ee_pose(q, d).translation() - target.translation()).norm(), 1e-6);
    }
  }
  // Out of reach (2 m away): fails, within limits.
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(2.0, 0.0, 0.5);
  Vector7 q;
  EXPECT_FALSE(model.inverse_kinematics(far, panda_ready_q(), q, d));
  expect_within_limits(q, L);
}

// ---------------------------------------------------------------- rotation error

TEST(RotationError, EqualsTheRotationVectorFromCurrentToDesired) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> angle(0.0, kPi - 1e-3);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    const Eigen::Matrix3d R_c = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
    const double theta = angle(rng);
    const Eigen::Matrix3d R_d = Eigen::AngleAxisd(theta, axis).toRotationMatrix() * R_c;
    EXPECT_LT((rotation_error(R_d, R_c) - theta * axis).norm(), 1e-9) << theta;
  }
}

TEST(RotationError, SmallRotationsAndIdentity) {
  const Eigen::Matrix3d R_c = Eigen::AngleAxisd(1.0, Eigen::Vector3d(0, 1, 1).normalized()).toRotationMatrix();
  EXPECT_LT(rotation_error(R_c, R_c).norm(), 1e-15);
  const Eigen::Vector3d delta(2e-9, -1e-9, 3e-9);
  const Eigen::Matrix3d R_d = Eigen::AngleAxisd(delta.norm(), delta.normalized()).toRotationMatrix() * R_c;
  EXPECT_LT((rotation_error(R_d, R_c) - delta).norm(), 1e-15);
  // Below the quaternion branch threshold (angle ~ 1e-13 rad); R_c = I keeps it exact.
  const Eigen::Vector3d tiny(1e-13, 2e-13, -0.5e-13);
  const Eigen::Matrix3d R_tiny = Eigen::AngleAxisd(tiny.norm(), tiny.normalized()).toRotationMatrix();
  EXPECT_LT((rotation_error(R_tiny, Eigen::Matrix3d::Identity()) - tiny).norm(), 1e-2 * tiny.norm());
  // Close to pi the magnitude is still the angle.
  const double theta = kPi - 1e-7;
  const Eigen::Matrix3d R_pi = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitX()).toRotationMatrix() * R_c;
  EXPECT_NEAR(rotation_error(R_pi, R_c).norm(), theta, 1e-6);
}

TEST(RotationError, ProportionalFeedbackDrivesCurrentToDesired) {
  // dR/dt = [K e]x R with e = rotation_error(R_d, R): the error decays as exp(-K t).
  const Eigen::Matrix3d R_d = Eigen::AngleAxisd(2.5, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  const double K = 10.0;
  const double dt = 1e-3;
  const double e0 = rotation_error(R_d, R).norm();
  for (int k = 0; k < 1000; ++k) {  // 1 s = 10 time constants
    const Eigen::Vector3d w = K * rotation_error(R_d, R);
    R = Eigen::AngleAxisd(w.norm() * dt, w.normalized()).toRotationMatrix() * R;
  }
  const double e1 = rotation_error(R_d, R).norm();
  // Each step rotates about the error axis itself, so the error shrinks by (1 - K dt) exactly.
  EXPECT_NEAR(e1 / e0, std::pow(1.0 - K * dt, 1000), 1e-9);
}

}  // namespace
}  // namespace sa::robot_model
