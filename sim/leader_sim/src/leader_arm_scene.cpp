#include "sa/leader_sim/leader_arm_scene.hpp"

#include <algorithm>

#include "sa/common/error.hpp"

namespace sa::leader_sim {
namespace {
constexpr int kCoulombIterations = 30;  // PGS sweeps: residual below 1e-9 rad/s for the arm's M
}

LeaderArmScene::LeaderArmScene(const robot_model::RobotDescription& description, int substeps,
                               double control_period, const sim::JointFriction& friction)
    : model_(description), friction_(friction), substeps_(substeps), h_(control_period / substeps) {
  if (substeps < 1 || !(control_period > 0)) throw ConfigError("leader sim: substeps >= 1 and period > 0 required");
  set_q(Vector7::Zero());
}

void LeaderArmScene::set_q(const Vector7& q, const Vector7& dq) noexcept {
  q_ = q;
  dq_ = dq;
  model_.jacobians(q_, data_);
}

void LeaderArmScene::tick(const Vector7& tau, const Vector6& hand_wrench_O) noexcept {
  for (int i = 0; i < substeps_; ++i) substep(tau, hand_wrench_O);
}

void LeaderArmScene::substep(const Vector7& tau, const Vector6& hand_wrench_O) noexcept {
  // The hand grips the EE: its force acts at the EE origin, its moment on link 7.
  Vector7 t = tau + data_.J_O.transpose() * hand_wrench_O;
  if (friction_.enabled) t -= friction_.viscous.cwiseProduct(dq_);
  dq_ += h_ * model_.forward_dynamics(q_, dq_, t, data_);
  if (friction_.enabled && (friction_.coulomb.array() > 0.0).any()) apply_coulomb(data_.M);
  q_ += h_ * dq_;
  model_.jacobians(q_, data_);
}

void LeaderArmScene::apply_coulomb(const robot_model::Matrix7& M) noexcept {
  // dq+ = dq + A lambda, |lambda_i| <= f_c,i: the impulse that stops a joint if it can, else
  // slides it against the full friction torque.
  const robot_model::Matrix7 A = h_ * Eigen::LLT<robot_model::Matrix7>(M).solve(robot_model::Matrix7::Identity());
  Vector7 lambda = Vector7::Zero();
  Vector7 v = dq_;
  for (int it = 0; it < kCoulombIterations; ++it) {
    for (int i = 0; i < robot_model::kDof; ++i) {
      const double f = friction_.coulomb[i];
      if (!(f > 0.0)) continue;
      const double next = std::clamp(lambda[i] - v[i] / A(i, i), -f, f);
      v += A.col(i) * (next - lambda[i]);
      lambda[i] = next;
    }
  }
  dq_ = v;
}

}  // namespace sa::leader_sim
