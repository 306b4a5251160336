#include "sa/sim/sensing.hpp"

#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "sa/common/error.hpp"

namespace sa::sim {
namespace {

using robot_model::Vector7;

double lpf_gain(double cutoff_hz, double dt) {
  return cutoff_hz > 0.0 ? 1.0 - std::exp(-2.0 * std::numbers::pi * cutoff_hz * dt) : 1.0;
}

}  // namespace

SensingConfig SensingConfig::noiseless() {
  SensingConfig c;
  c.q_noise.setZero();
  c.dq_noise.setZero();
  c.tau_J_noise.setZero();
  c.tau_ext_noise.setZero();
  c.tau_ext_cutoff_hz = 0.0;
  return c;
}

SensingConfig SensingConfig::from_params(Params& p) {
  SensingConfig c;
  c.q_noise = p.get_vector<7>("q_noise_rad", c.q_noise, 0.0, 1.0);
  c.q_bias = p.get_vector<7>("q_bias_rad", c.q_bias, -1.0, 1.0);
  c.dq_noise = p.get_vector<7>("dq_noise_rad_s", c.dq_noise, 0.0, 10.0);
  c.tau_J_noise = p.get_vector<7>("tau_j_noise_nm", c.tau_J_noise, 0.0, 100.0);
  c.tau_J_bias = p.get_vector<7>("tau_j_bias_nm", c.tau_J_bias, -100.0, 100.0);
  c.tau_ext_noise = p.get_vector<7>("tau_ext_noise_nm", c.tau_ext_noise, 0.0, 100.0);
  c.tau_ext_bias = p.get_vector<7>("tau_ext_bias_nm", c.tau_ext_bias, -100.0, 100.0);
  c.dq_cutoff_hz = p.get("dq_cutoff_hz", c.dq_cutoff_hz, 0.0, 1e6);
  c.tau_ext_cutoff_hz = p.get("tau_ext_cutoff_hz", c.tau_ext_cutoff_hz, 0.0, 1e6);
  c.wrench_damping = p.get("wrench_damping", c.wrench_damping, 0.0, 1.0);
  c.seed = static_cast<std::uint64_t>(p.get_int("seed", static_cast<int64_t>(c.seed), 0));
  return c;
}

SensingModel::SensingModel(const SensingConfig& config, double dt) : config_(config), rng_(config.seed) {
  auto nonneg = [](const Vector7& v, const char* name) {
    if (!((v.array() >= 0.0).all() && v.allFinite())) throw ConfigError(fmt::format("sensing: {} must be >= 0", name));
  };
  nonneg(config_.q_noise, "q_noise");
  nonneg(config_.dq_noise, "dq_noise");
  nonneg(config_.tau_J_noise, "tau_J_noise");
  nonneg(config_.tau_ext_noise, "tau_ext_noise");
  if (!(dt > 0.0)) throw ConfigError("sensing: sample period must be > 0");
  for (double fc : {config_.dq_cutoff_hz, config_.tau_ext_cutoff_hz}) {
    if (fc >= 0.5 / dt) {
      throw ConfigError(fmt::format("sensing: cutoff {} Hz must be below the Nyquist frequency {} Hz", fc, 0.5 / dt));
    }
  }
  a_dq_ = lpf_gain(config_.dq_cutoff_hz, dt);
  a_ext_ = lpf_gain(config_.tau_ext_cutoff_hz, dt);
}

void SensingModel::reset() {
  primed_ = false;
  rng_.seed(config_.seed);
  normal_.reset();
}

Vector7 SensingModel::noise(const Vector7& sigma) noexcept {
  Vector7 n;
  for (int i = 0; i < 7; ++i) n[i] = sigma[i] > 0.0 ? sigma[i] * normal_(rng_) : 0.0;
  return n;
}

void SensingModel::update(const SensingInput& in, SensingOutput& out) noexcept {
  const SensingConfig& c = config_;
  out.q = in.q + c.q_bias + noise(c.q_noise);
  const Vector7 dq_raw = in.dq + noise(c.dq_noise);
  out.tau_J = in.tau_J + c.tau_J_bias + noise(c.tau_J_noise);
  const Vector7 ext_raw = in.tau_ext + c.tau_ext_bias + noise(c.tau_ext_noise);
  if (!primed_) {
    dq_f_ = dq_raw;
    ext_f_ = ext_raw;
    primed_ = true;
  } else {
    dq_f_ += a_dq_ * (dq_raw - dq_f_);
    ext_f_ += a_ext_ * (ext_raw - ext_f_);
  }
  out.dq = dq_f_;
  out.tau_ext = ext_f_;
  // tau = J^T F  ->  F = (J J^T + lambda^2 I)^-1 J tau.
  const double l2 = c.wrench_damping * c.wrench_damping;
  const robot_model::Matrix6 A = in.J_EE * in.J_EE.transpose() + l2 * robot_model::Matrix6::Identity();
  out.F_ext_K = A.ldlt().solve(in.J_EE * out.tau_ext);
}

}  // namespace sa::sim
