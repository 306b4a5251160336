#include "sa/robot_model/robot_model.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include "sa/common/error.hpp"

namespace sa::robot_model {
namespace {

// cos(pi/2) is 6e-17 in floating point; the DH table means exactly 0.
double snap(double x) { return std::abs(x) < 1e-15 ? 0.0 : x; }


void check_inertia(const LinkInertia& l, const std::string& where) {
  if (!std::isfinite(l.mass) || l.mass < 0.0) {
    throw ConfigError(fmt::format("{}.mass = {} must be a finite number >= 0 kg", where, l.mass));
  }
  if (!l.com.allFinite() || !l.inertia.allFinite()) throw ConfigError(fmt::format("{}: com and inertia must be finite", where));
  const double scale = std::max(1.0, l.inertia.cwiseAbs().maxCoeff());
  if ((l.inertia - l.inertia.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale) {
    throw ConfigError(fmt::format("{}.inertia must be symmetric", where));
  }
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(l.inertia, Eigen::EigenvaluesOnly).eigenvalues();
  if (ev.minCoeff() < -1e-12 * scale) {
    throw ConfigError(fmt::format("{}.inertia must be positive semi-definite (smallest eigenvalue {} kg m^2)", where,
                                  ev.minCoeff()));
  }
}

void check_transform(const Eigen::Isometry3d& T, const std::string& where) {
  if (!T.matrix().allFinite()) throw ConfigError(fmt::format("{} must be finite", where));
  const Eigen::Matrix3d R = T.linear();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-9 || R.determinant() < 0.0) {
    throw ConfigError(fmt::format("{} must have a proper rotation (orthonormal, det +1)", where));
  }
}

void validate(const RobotDescription& r) {
  const std::string who = fmt::format("robot description '{}'", r.name);
  for (int i = 0; i < kDof; ++i) {
    const DhRow& dh = r.dh[static_cast<size_t>(i)];
    if (!std::isfinite(dh.a) || !std::isfinite(dh.d) || !std::isfinite(dh.alpha)) {
      throw ConfigError(fmt::format("{}: dh[{}] must be finite", who, i));
    }
    check_inertia(r.links[static_cast<size_t>(i)], fmt::format("{}: links[{}]", who, i));
    const JointLimits& L = r.limits;
    if (!(L.q_min[i] < L.q_max[i])) {
      throw ConfigError(fmt::format("{}: q_min[{}] = {} must be < q_max[{}] = {} rad", who, i, L.q_min[i], i, L.q_max[i]));
    }
    if (!(L.dq_max[i] > 0.0) || !(L.tau_max[i] > 0.0) || !(L.dtau_max[i] > 0.0)) {
      throw ConfigError(fmt::format("{}: dq_max[{}], tau_max[{}] and dtau_max[{}] must be > 0", who, i, i, i));
    }
  }
  if (!std::isfinite(r.flange_d)) throw ConfigError(fmt::format("{}: flange_d must be finite", who));
  if (!r.gravity_O.allFinite()) throw ConfigError(fmt::format("{}: gravity_O must be finite", who));
  check_transform(r.F_T_EE, who + ": F_T_EE");
  check_inertia(r.payload, who + ": payload");
}

}  // namespace

RobotModel::RobotModel(RobotDescription description) : desc_(std::move(description)) {
  validate(desc_);
  rebuild_links();
}

void RobotModel::set_tool(const Eigen::Isometry3d& F_T_EE) {
  check_transform(F_T_EE, "RobotModel::set_tool: F_T_EE");
  desc_.F_T_EE = F_T_EE;
}

void RobotModel::set_payload(const LinkInertia& payload_in_F) {
  check_inertia(payload_in_F, "RobotModel::set_payload: payload");
  desc_.payload = payload_in_F;
  rebuild_links();
}

void RobotModel::rebuild_links() {
  for (size_t i = 0; i < kDof; ++i) {
    const DhRow& dh = desc_.dh[i];
    cos_alpha_[i] = snap(std::cos(dh.alpha));
    sin_alpha_[i] = snap(std::sin(dh.alpha));
    // RotX(alpha) TransX(a) RotZ(q) TransZ(d): the offset does not depend on q.
    p_local_[i] = Eigen::Vector3d(dh.a, -sin_alpha_[i] * dh.d, cos_alpha_[i] * dh.d);
    links_[i] = desc_.links[i];
  }
  Eigen::Isometry3d T7_F = Eigen::Isometry3d::Identity();
  T7_F.translation() = Eigen::Vector3d(0.0, 0.0, desc_.flange_d);
  if (desc_.payload.mass > 0.0) links_[kDof - 1] = combine(links_[kDof - 1], transform_inertia(desc_.payload, T7_F));
  for (size_t i = 0; i < kDof; ++i) {
    const LinkInertia& l = links_[i];
    mass_[i] = l.mass;
    h_[i] = l.mass * l.com;
    // Parallel-axis theorem: inertia about the frame origin.
    I_origin_[i] = l.inertia + l.mass * (l.com.squaredNorm() * Eigen::Matrix3d::Identity() - l.com * l.com.transpose());
  }
}

void RobotModel::local_rotations(const Vector7& q, ModelData& d) const noexcept {
  for (size_t i = 0; i < kDof; ++i) {
    const double cq = std::cos(q[static_cast<int>(i)]);
    const double sq = std::sin(q[static_cast<int>(i)]);
    const double ca = cos_alpha_[i];
    const double sa = sin_alpha_[i];
    // RotX(alpha) RotZ(q)
    d.scratch_R[i] << cq, -sq, 0.0, ca * sq, ca * cq, -sa, sa * sq, sa * cq, ca;
  }
}

void RobotModel::fk_from_rotations(ModelData& d) const noexcept {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < kDof; ++i) {
    p += R * p_local_[i];
    R = (R * d.scratch_R[i]).eval();
    d.O_T[i].linear() = R;
    d.O_T[i].translation() = p;
    d.O_T[i].makeAffine();
  }
  Eigen::Isometry3d& F = d.O_T[kDof];
  F.linear() = R;
  F.translation() = p + desc_.flange_d * R.col(2);
  F.makeAffine();
  d.O_T[kDof + 1] = F * desc_.F_T_EE;
}

void RobotModel::jacobians_from_fk(ModelData& d) const noexcept {
  const Eigen::Vector3d p_ee = d.O_T[kDof + 1].translation();
  for (int i = 0; i < kDof; ++i) {
    const Eigen::Isometry3d& T = d.O_T[static_cast<size_t>(i)];
    const Eigen::Vector3d z = T.linear().col(2);
    d.J_O.block<3, 1>(0, i) = z.cross(p_ee - T.translation());
    d.J_O.block<3, 1>(3, i) = z;
  }
  const Eigen::Matrix3d Rt = d.O_T[kDof + 1].linear().transpose();
  d.J_EE.topRows<3>().noalias() = Rt * d.J_O.topRows<3>();
  d.J_EE.bottomRows<3>().noalias() = Rt * d.J_O.bottomRows<3>();
}

void RobotModel::crba(ModelData& d) const noexcept {
  // Composite bodies i..7 in frame i: mass, first moment, inertia about the frame origin.
  std::array<double, kDof> mc{};
  std::array<Eigen::Vector3d, kDof> hc{};
  std::array<Eigen::Matrix3d, kDof> Ic{};
  for (int i = kDof - 1; i >= 0; --i) {
    const auto u = static_cast<size_t>(i);
    mc[u] = mass_[u];
    hc[u] = h_[u];
    Ic[u] = I_origin_[u];
    if (i + 1 < kDof) {
      // Child composite re-expressed in frame i (R = {i}_R_{i+1}, p = {i}_p_{i+1}):
      // I' = R I R^T - [p][Rh] - [Rh][p] - m [p][p].
      const Eigen::Matrix3d& R = d.scratch_R[u + 1];
      const Eigen::Vector3d& p = p_local_[u + 1];
      const Eigen::Vector3d Rh = R * hc[u + 1];
      const Eigen::Matrix3d P = skew(p);
      const Eigen::Matrix3d H = skew(Rh);
      mc[u] += mc[u + 1];
      hc[u] += Rh + mc[u + 1] * p;
      Ic[u].noalias() += R * Ic[u + 1] * R.transpose();
      Ic[u].noalias() -= P * H + H * P + mc[u + 1] * P * P;
    }
  }
  for (int i = 0; i < kDof; ++i) {
    const auto u = static_cast<size_t>(i);
    // Spatial force at origin i needed for a unit acceleration of joint i (axis z_i):
    // f = z x h, n = I z.
    Eigen::Vector3d f(-hc[u].y(), hc[u].x(), 0.0);
    Eigen::Vector3d n = Ic[u].col(2);
    d.M(i, i) = n.z();
    for (int j = i - 1; j >= 0; --j) {
      const auto c = static_cast<size_t>(j + 1);
      f = (d.scratch_R[c] * f).eval();
      n = (d.scratch_R[c] * n).eval() + p_local_[c].cross(f);
      d.M(i, j) = n.z();
      d.M(j, i) = n.z();
    }
  }
}

template <bool kVelocity, bool kAcceleration>
void RobotModel::rnea(const Vector7& dq, const Vector7& ddq, const Eigen::Vector3d& a_base, ModelData& d,
                      Vector7& tau) const noexcept {
  // Outward: angular velocity/acceleration and origin acceleration of each link, in its frame.
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  Eigen::Vector3d dw = Eigen::Vector3d::Zero();
  Eigen::Vector3d a = a_base;
  for (size_t i = 0; i < kDof; ++i) {
    const int k = static_cast<int>(i);
    const Eigen::Matrix3d& R = d.scratch_R[i];
    const Eigen::Vector3d& p = p_local_[i];
    if constexpr (kVelocity) {
      a = R.transpose() * (a + dw.cross(p) + w.cross(w.cross(p)));
      const Eigen::Vector3d w_in = R.transpose() * w;
      dw = R.transpose() * dw + w_in.cross(Eigen::Vector3d(0.0, 0.0, dq[k]));
      w = w_in;
      w.z() += dq[k];
    } else {
      a = R.transpose() * (a + dw.cross(p));
      dw = R.transpose() * dw;
    }
    if constexpr (kAcceleration) dw.z() += ddq[k];
    const Eigen::Vector3d& h = h_[i];
    const Eigen::Matrix3d& I = I_origin_[i];
    // Net force and moment about the frame origin: F = m a + dw x h + w x (w x h),
    // N = I dw + w x I w + h x a.
    d.scratch_f[i] = mass_[i] * a + dw.cross(h);
    d.scratch_n[i] = I * dw + h.cross(a);
    if constexpr (kVelocity) {
      d.scratch_f[i] += w.cross(w.cross(h));
      d.scratch_n[i] += w.cross(I * w);
      d.scratch_w[i] = w;
    }
    d.scratch_dw[i] = dw;
    d.scratch_a[i] = a;
  }
  // Inward: joint forces/moments from the tip down.
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (int i = kDof - 1; i >= 0; --i) {
    const auto u = static_cast<size_t>(i);
    if (i + 1 < kDof) {
      const Eigen::Matrix3d& R = d.scratch_R[u + 1];
      const Eigen::Vector3d Rf = R * f;
      n = d.scratch_n[u] + R * n + p_local_[u + 1].cross(Rf);
      f = d.scratch_f[u] + Rf;
    } else {
      f = d.scratch_f[u];
      n = d.scratch_n[u];
    }
    tau[i] = n.z();
  }
}

void RobotModel::forward_kinematics(const Vector7& q, ModelData& d) const noexcept {
  local_rotations(q, d);
  fk_from_rotations(d);
}

Eigen::Isometry3d RobotModel::ee_pose(const Vector7& q, ModelData& d) const noexcept {
  forward_kinematics(q, d);
  return d.O_T[kDof + 1];
}

void RobotModel::jacobians(const Vector7& q, ModelData& d) const noexcept {
  forward_kinematics(q, d);
  jacobians_from_fk(d);
}

void RobotModel::mass_matrix(const Vector7& q, ModelData& d) const noexcept {
  local_rotations(q, d);
  crba(d);
}

void RobotModel::coriolis(const Vector7& q, const Vector7& dq, ModelData& d) const noexcept {
  local_rotations(q, d);
  rnea<true, false>(dq, dq, Eigen::Vector3d::Zero(), d, d.c);
}

void RobotModel::gravity(const Vector7& q, ModelData& d) const noexcept {
  local_rotations(q, d);
  rnea<false, false>(q, q, -desc_.gravity_O, d, d.g);
}

void RobotModel::update(const Vector7& q, const Vector7& dq, ModelData& d) const noexcept {
  local_rotations(q, d);
  fk_from_rotations(d);
  jacobians_from_fk(d);
  crba(d);
  rnea<true, false>(dq, dq, Eigen::Vector3d::Zero(), d, d.c);
  rnea<false, false>(q, q, -desc_.gravity_O, d, d.g);
}

Vector7 RobotModel::inverse_dynamics(const Vector7& q, const Vector7& dq, const Vector7& ddq,
                                     ModelData& d) const noexcept {
  local_rotations(q, d);
  Vector7 tau;
  rnea<true, true>(dq, ddq, -desc_.gravity_O, d, tau);
  return tau;
}

Vector7 RobotModel::forward_dynamics(const Vector7& q, const Vector7& dq, const Vector7& tau,
                                     ModelData& d) const noexcept {
  local_rotations(q, d);
  crba(d);
  Vector7 bias;
  rnea<true, false>(dq, dq, -desc_.gravity_O, d, bias);
  return Eigen::LLT<Matrix7>(d.M).solve(tau - bias);
}

double RobotModel::kinetic_energy(const Vector7& q, const Vector7& dq, ModelData& d) const noexcept {
  // Summed over links from their spatial velocities (independent of the CRBA):
  // T_i = 1/2 m v.v + v.(w x h) + 1/2 w.I w, v the velocity of the frame origin.
  local_rotations(q, d);
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  double T = 0.0;
  for (size_t i = 0; i < kDof; ++i) {
    const Eigen::Matrix3d& R = d.scratch_R[i];
    v = R.transpose() * (v + w.cross(p_local_[i]));
    w = R.transpose() * w;
    w.z() += dq[static_cast<int>(i)];
    T += 0.5 * mass_[i] * v.squaredNorm() + v.dot(w.cross(h_[i])) + 0.5 * w.dot(I_origin_[i] * w);
  }
  return T;
}

double RobotModel::potential_energy(const Vector7& q, ModelData& d) const noexcept {
  forward_kinematics(q, d);
  double V = 0.0;
  for (size_t i = 0; i < kDof; ++i) V -= links_[i].mass * desc_.gravity_O.dot(d.O_T[i] * links_[i].com);
  return V;
}

bool RobotModel::inverse_kinematics(const Eigen::Isometry3d& O_T_EE_target, const Vector7& q_seed, Vector7& q_out,
                                    ModelData& d, int max_iterations) const noexcept {
  constexpr double kTolerance = 1e-6;  // m and rad
  constexpr double kMaxStep = 0.5;     // rad, per iteration (keeps far targets from overshooting)
  const Vector7& lo = desc_.limits.q_min;
  const Vector7& hi = desc_.limits.q_max;
  const Eigen::Matrix3d R_target = O_T_EE_target.linear();
  auto pose_error = [&](const Vector7& q, Vector6& e) {
    const Eigen::Isometry3d T = ee_pose(q, d);
    e.head<3>() = O_T_EE_target.translation() - T.translation();
    e.tail<3>() = rotation_error(R_target, T.linear());
  };
  auto converged = [&](const Vector6& e) {
    return e.head<3>().norm() < kTolerance && e.tail<3>().norm() < kTolerance;
  };

  Vector7 q = q_seed.cwiseMax(lo).cwiseMin(hi);
  Vector6 e;
  pose_error(q, e);
  double cost = e.squaredNorm();
  double lambda2 = 1e-3;  // Levenberg-Marquardt damping, adapted below
  for (int it = 0; it < max_iterations && !converged(e); ++it) {
    jacobians(q, d);
    Jacobian J = d.J_O;
    Vector7 step = Vector7::Zero();
    // Damped least squares; joints at a limit that the step pushes outward are frozen and
    // the step recomputed without them (once is enough: freezing only removes motion).
    for (int pass = 0; pass < 2; ++pass) {
      const Matrix6 A = J * J.transpose() + lambda2 * Matrix6::Identity();
      step = J.transpose() * Eigen::LLT<Matrix6>(A).solve(e);
      bool frozen = false;
      for (int i = 0; i < kDof; ++i) {
        if ((q[i] <= lo[i] && step[i] < 0.0) || (q[i] >= hi[i] && step[i] > 0.0)) {
          if (!J.col(i).isZero()) frozen = true;
          J.col(i).setZero();
          step[i] = 0.0;
        }
      }
      if (!frozen) break;
    }
    const double norm = step.cwiseAbs().maxCoeff();
    if (norm > kMaxStep) step *= kMaxStep / norm;
    const Vector7 q_new = (q + step).cwiseMax(lo).cwiseMin(hi);
    Vector6 e_new;
    pose_error(q_new, e_new);
    const double cost_new = e_new.squaredNorm();
    if (cost_new < cost) {
      q = q_new;
      e = e_new;
      cost = cost_new;
      lambda2 = std::max(lambda2 * 0.1, 1e-12);
    } else {
      lambda2 *= 10.0;
      if (lambda2 > 1e8) break;  // no descent direction left (local minimum or at the limits)
    }
  }
  q_out = q;
  return converged(e);
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) noexcept {
  Eigen::Matrix3d S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

Eigen::Vector3d rotation_error(const Eigen::Matrix3d& R_desired, const Eigen::Matrix3d& R_current) noexcept {
  // log(R_desired R_current^T) through the unit quaternion (robust up to pi).
  Eigen::Quaterniond dq(Eigen::Matrix3d(R_desired * R_current.transpose()));
  if (dq.w() < 0.0) dq.coeffs() = -dq.coeffs();
  const double s = dq.vec().norm();
  if (s < 1e-12) return 2.0 * dq.vec() / dq.w();  // angle ~ 2 s
  return (2.0 * std::atan2(s, dq.w()) / s) * dq.vec();
}

}  // namespace sa::robot_model
