#include "sa/leader_control/leader_controller.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "sa/common/error.hpp"

namespace sa::leader_control {

void LeaderConfig::validate() const {
  if (!(assembly_axis.norm() > 1e-9)) throw ConfigError("assembly_axis must be a non-zero vector");
  if (!(k_rot.minCoeff() >= 0)) throw ConfigError("k_rot entries must be >= 0");
  for (int i = 0; i < 6; ++i) {
    if (d_c[i] < 0) throw ConfigError("d_c entries must be >= 0");
    if (lambda1[i] < 0 || lambda1[i] > 1) throw ConfigError("lambda1 entries must be in [0, 1]");
  }
  if (!(feedback_timeout_s > 0)) throw ConfigError("feedback_timeout_s must be > 0");
  if (!(wall_zone >= 0 && wall_zone < 1.0)) throw ConfigError("wall_zone must be in [0, 1) rad");
  if (!(wall_fraction >= 0 && wall_fraction <= 1)) throw ConfigError("wall_fraction must be in [0, 1]");
  if (yaw_symmetry < 0) throw ConfigError("yaw_symmetry must be >= 0 (0: round)");
  if (yaw_symmetry > 0 && !(yaw_reference.cross(assembly_axis).norm() > 1e-6 * assembly_axis.norm())) {
    throw ConfigError("yaw_reference must not be parallel to the assembly axis");
  }
  if (!(k_yaw >= 0 && d_yaw >= 0)) throw ConfigError("k_yaw and d_yaw must be >= 0");
}

Vector7 joint_limit_wall(const robot_model::JointLimits& limits, const Vector7& q, const Vector7& dq,
                         const Vector7& m_diag, double zone, double fraction) noexcept {
  Vector7 tau = Vector7::Zero();
  if (!(zone > 0)) return tau;
  for (int j = 0; j < robot_model::kDof; ++j) {
    const double k = fraction * limits.tau_max[j] / zone;
    const double d = 2.0 * std::sqrt(k * std::max(m_diag[j], 0.0));
    const double p_lo = limits.q_min[j] + zone - q[j];  // depth into the lower zone
    const double p_hi = q[j] - (limits.q_max[j] - zone);
    if (p_lo > 0) tau[j] = k * p_lo - (dq[j] < 0 ? d * dq[j] : 0.0);
    if (p_hi > 0) tau[j] = -k * p_hi - (dq[j] > 0 ? d * dq[j] : 0.0);
  }
  return tau;
}

Eigen::Matrix3d frame_with_z(const Eigen::Vector3d& axis) {
  const Eigen::Vector3d z = axis.normalized();
  // Any x orthogonal to z; pick the base axis least aligned with z for conditioning.
  Eigen::Vector3d helper = std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d x = (helper - helper.dot(z) * z).normalized();
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;
  return R;
}

Eigen::Vector3d minimal_rotation_error(const Eigen::Vector3d& z_l, const Eigen::Vector3d& z_axis) noexcept {
  const Eigen::Vector3d a = z_l.normalized(), b = z_axis.normalized();
  const Eigen::Vector3d cross = a.cross(b);
  const double s = cross.norm();
  const double theta = std::acos(std::clamp(a.dot(b), -1.0, 1.0));
  if (s < 1e-12) {
    if (a.dot(b) > 0) return Eigen::Vector3d::Zero();
    // Antiparallel: any axis orthogonal to z_l; the fixture is meant for small tilts anyway.
    return theta * frame_with_z(a).col(0);
  }
  return theta * cross / s;
}

double symmetric_yaw_error(const Eigen::Matrix3d& R, const Eigen::Vector3d& axis, const Eigen::Vector3d& x_ref,
                           int n) noexcept {
  if (n <= 0) return 0.0;
  const Eigen::Vector3d a = axis.normalized();
  const Eigen::Vector3d x = R.col(0) - R.col(0).dot(a) * a;
  const Eigen::Vector3d r = x_ref - x_ref.dot(a) * a;
  if (x.norm() < 1e-9 || r.norm() < 1e-9) return 0.0;
  const double psi = std::atan2(a.dot(x.cross(r)), x.dot(r));
  const double period = 2.0 * std::numbers::pi / n;
  double reduced = psi - period * std::round(psi / period);
  if (reduced <= -0.5 * period) reduced += period;  // (-pi/n, pi/n]
  return reduced;
}

LeaderController::LeaderController(const robot_model::RobotModel& model, LeaderConfig config)
    : model_(model), config_(config), tdpa_(config.tdpa), limiter_(model.limits()) {
  config_.validate();
  if (config_.mode == teleop::Mode::unilateral) config_.tdpa.enabled = false;
  tdpa_ = teleop::LeaderPassivity(config_.tdpa);
  R_OA_ = frame_with_z(config_.assembly_axis);
}

void LeaderController::step(const LeaderInput& in, LeaderOutput& out) noexcept {
  const double dt = in.dt;
  model_.update(in.q, in.dq, data_);
  if (first_) {
    limiter_.reset(data_.g + data_.c);
    first_ = false;
  }
  out.O_T_EE = data_.O_T[robot_model::kDof + 1];
  out.ee_velocity_O = data_.J_O * in.dq;
  const Eigen::Vector3d z_l = out.O_T_EE.linear().col(2);
  out.tilt_rad = std::acos(std::clamp(z_l.dot(config_.assembly_axis.normalized()), -1.0, 1.0));

  // Feedback: accept finite samples, drop everything once it is older than the timeout.
  if (in.feedback_new) {
    if (teleop::all_finite(in.tau_feedback.data(), 7) && teleop::all_finite(in.follower_E_in.data(), 7)) {
      last_feedback_ = in.tau_feedback;
      last_E_in_ = in.follower_E_in;
      feedback_age_s_ = 0.0;
      had_feedback_ = true;
    } else {
      ++rejected_;
    }
  }
  out.feedback_fresh = had_feedback_ && feedback_age_s_ <= config_.feedback_timeout_s;
  if (had_feedback_ && !out.feedback_fresh && feedback_age_s_ - dt <= config_.feedback_timeout_s) ++feedback_losses_;
  feedback_age_s_ += dt;

  Vector7 tau = data_.g + data_.c;
  out.tau_feedback_applied.setZero();
  if (config_.mode != teleop::Mode::unilateral && out.feedback_fresh) {
    out.tau_feedback_applied = tdpa_.step(last_feedback_, in.dq, last_E_in_, dt);
    tau += out.tau_feedback_applied;
  }

  out.fixture_wrench_O.setZero();
  if (config_.mode == teleop::Mode::shared) {
    // Orientation error: the minimal rotation onto the axis (the position target is the
    // current position: no position error). Gains and selection act in the assembly frame A
    // (z_A = assembly axis).
    const Eigen::Matrix3d R_AO = R_OA_.transpose();
    const Eigen::Vector3d e_rot_A = R_AO * minimal_rotation_error(z_l, config_.assembly_axis);
    Vector6 v_A;
    v_A << R_AO * out.ee_velocity_O.head<3>(), R_AO * out.ee_velocity_O.tail<3>();
    Vector6 w_A = -config_.d_c.cwiseProduct(v_A);
    w_A.tail<3>() += config_.k_rot.cwiseProduct(e_rot_A);
    w_A = config_.lambda1.cwiseProduct(w_A);
    if (config_.yaw_symmetry > 0) {
      out.yaw_error_rad = symmetric_yaw_error(out.O_T_EE.linear(), config_.assembly_axis, config_.yaw_reference,
                                              config_.yaw_symmetry);
      w_A[5] += config_.k_yaw * out.yaw_error_rad - config_.d_yaw * v_A[5];
    }
    out.fixture_wrench_O << R_OA_ * w_A.head<3>(), R_OA_ * w_A.tail<3>();
    tau += data_.J_O.transpose() * out.fixture_wrench_O;
  }
  out.tau_wall = joint_limit_wall(model_.limits(), in.q, in.dq, data_.M.diagonal(), config_.wall_zone,
                                  config_.wall_fraction);
  out.in_wall = !out.tau_wall.isZero(0.0);
  if (out.in_wall && !was_in_wall_) ++wall_entries_;
  was_in_wall_ = out.in_wall;
  tau += out.tau_wall;
  out.tau = limiter_.apply(tau, dt, out.saturated);
}

}  // namespace sa::leader_control
