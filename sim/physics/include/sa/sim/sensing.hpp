#pragma once
// What a torque-sensing arm reports, made from the simulator's true quantities (pure class:
// no ODE, no clock; seeded, deterministic).
//
//   q_m      = q + b_q + n_q                       n ~ N(0, sigma^2) per joint and tick
//   dq_m     = LPF_dq(dq + n_dq)
//   tau_J_m  = tau_J + b_tauJ + n_tauJ
//   tau_ext  = LPF_ext(tau_ext_true + b_ext + n_ext)      (the arm's external-torque estimate)
//   F_ext_K  = (J_EE J_EE^T + lambda^2 I)^-1 J_EE tau_ext (the wrench the arm infers from it,
//                                                         damped least squares, EE frame)
// LPF: first-order low-pass, y += a (x - y), a = 1 - exp(-2 pi f_c dt); f_c <= 0 disables it.
// The wrench is derived from the torque estimate, as the real arm does, so its noise is the
// joint noise mapped through the Jacobian.
#include <cstdint>
#include <random>

#include "sa/common/params.hpp"
#include "sa/robot_model/robot_description.hpp"

namespace sa::sim {

struct SensingConfig {
  robot_model::Vector7 q_noise = robot_model::Vector7::Constant(1e-5);        // rad (std)
  robot_model::Vector7 q_bias = robot_model::Vector7::Zero();                 // rad
  robot_model::Vector7 dq_noise = robot_model::Vector7::Constant(5e-4);       // rad/s (std)
  robot_model::Vector7 tau_J_noise = robot_model::Vector7::Constant(0.02);    // Nm (std)
  robot_model::Vector7 tau_J_bias = robot_model::Vector7::Zero();             // Nm
  robot_model::Vector7 tau_ext_noise = robot_model::Vector7::Constant(0.05);  // Nm (std)
  robot_model::Vector7 tau_ext_bias = robot_model::Vector7::Zero();           // Nm
  double dq_cutoff_hz = 0.0;        // low-pass on dq, 0 = off
  double tau_ext_cutoff_hz = 100.0;  // low-pass on the external-torque estimate, 0 = off
  double wrench_damping = 1e-3;     // lambda of the damped pseudo-inverse (m or rad scale)
  std::uint64_t seed = 1;

  static SensingConfig noiseless();
  // Keys (all optional): q_noise_rad, q_bias_rad, dq_noise_rad_s, tau_j_noise_nm, tau_j_bias_nm,
  // tau_ext_noise_nm, tau_ext_bias_nm (scalar or 7-list), dq_cutoff_hz, tau_ext_cutoff_hz,
  // wrench_damping, seed. Throws sa::ConfigError naming file:line.
  static SensingConfig from_params(Params& p);
};

struct SensingInput {
  robot_model::Vector7 q, dq, tau_J, tau_ext;  // true values
  robot_model::Jacobian J_EE;                  // EE body Jacobian (EE frame)
};

struct SensingOutput {
  robot_model::Vector7 q = robot_model::Vector7::Zero();
  robot_model::Vector7 dq = robot_model::Vector7::Zero();
  robot_model::Vector7 tau_J = robot_model::Vector7::Zero();
  robot_model::Vector7 tau_ext = robot_model::Vector7::Zero();
  robot_model::Vector6 F_ext_K = robot_model::Vector6::Zero();  // EE frame (N, Nm)
};

class SensingModel {
 public:
  // dt: sample period (s). Throws sa::ConfigError for negative noise, dt <= 0 or a cutoff
  // at or above the Nyquist frequency.
  SensingModel(const SensingConfig& config, double dt);
  // Restarts the filters (from the next input) and the random stream.
  void reset();
  void update(const SensingInput& in, SensingOutput& out) noexcept;
  const SensingConfig& config() const { return config_; }

 private:
  robot_model::Vector7 noise(const robot_model::Vector7& sigma) noexcept;

  SensingConfig config_;
  double a_dq_ = 1.0, a_ext_ = 1.0;
  bool primed_ = false;
  robot_model::Vector7 dq_f_ = robot_model::Vector7::Zero(), ext_f_ = robot_model::Vector7::Zero();
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace sa::sim
