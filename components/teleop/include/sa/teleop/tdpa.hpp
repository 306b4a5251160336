#pragma once
// Time-domain passivity for the position-force channel, one port per side and per
// joint (Hannaford & Ryu 2002; Ryu, Kwon & Hannaford 2004; Artigas et al. 2011).
//
// Per joint, with sample time T, the power flowing into the channel at a port is P;
// each side accumulates its input and output energy
//   E_in(n)  = E_in(n-1)  + T max(0,  P(n))
//   E_out(n) = E_out(n-1) + T max(0, -P(n))
// and sends E_in with its packets. A side may release at most the energy the other
// side put in: W(n) = E_in,remote(n - delay) - E_out,local(n) >= 0.
//
// Leader port (impedance type: velocity dq_l in, force tau_l out). P_L = -tau_l dq_l,
// tau_l the torque the channel applies to the leader. When releasing tau_l would make
// W_L negative, damping is added: tau_l' = tau_l - alpha dq_l with the alpha that makes
// W_L exactly 0.
//
// Follower port (admittance type: force tau_f in, velocity dq_d out). P_S = tau_f dq_d,
// tau_f the measured external torque sent back (sign: torque of the environment on the
// follower). When the commanded velocity would make W_S negative, it is reduced:
// dq_d' = dq_d + beta tau_f with the beta that makes W_S exactly 0; the resulting
// position offset is integrated and bled back while energy is available.
#include "sa/robot_model/robot_description.hpp"

namespace sa::teleop {

using robot_model::Vector7;

struct TdpaConfig {
  bool enabled = true;
  double velocity_epsilon = 1e-4;  // rad/s: below this no damping can be injected
  double force_epsilon = 1e-3;     // Nm: below this no admittance correction
  double max_alpha = 50.0;         // Nm s/rad, saturation of the injected damping
  double max_beta = 5.0;           // rad/(s Nm), saturation of the admittance correction
  double drift_bleed_rate = 1.0;   // 1/s: how fast the follower's position offset is removed
};

struct TdpaPortState {
  Vector7 E_in = Vector7::Zero();
  Vector7 E_out = Vector7::Zero();
  Vector7 W = Vector7::Zero();            // observed energy after this step
  Vector7 correction = Vector7::Zero();   // alpha (leader) or beta (follower) this step
  Vector7 dissipated = Vector7::Zero();   // cumulative energy removed by the controller, J
};

// Leader side: returns the torque to display and updates the port state.
class LeaderPassivity {
 public:
  explicit LeaderPassivity(TdpaConfig c = {}) : c_(c) {}
  void reset() noexcept { s_ = {}; }
  // tau_fb: torque received for display; E_in_remote: follower's E_in from the same packet.
  Vector7 step(const Vector7& tau_fb, const Vector7& dq_l, const Vector7& E_in_remote, double T) noexcept;
  const TdpaPortState& state() const noexcept { return s_; }
  const TdpaConfig& config() const noexcept { return c_; }

 private:
  TdpaConfig c_;
  TdpaPortState s_;
};

// Follower side: returns the velocity setpoint to track and the position offset to
// add to the leader's position setpoint.
class FollowerPassivity {
 public:
  explicit FollowerPassivity(TdpaConfig c = {}) : c_(c) {}
  void reset() noexcept {
    s_ = {};
    offset_.setZero();
  }
  // dq_d: leader velocity received; tau_f: torque being sent back; E_in_remote: leader's E_in.
  Vector7 step(const Vector7& dq_d, const Vector7& tau_f, const Vector7& E_in_remote, double T) noexcept;
  const Vector7& position_offset() const noexcept { return offset_; }
  const TdpaPortState& state() const noexcept { return s_; }

 private:
  TdpaConfig c_;
  TdpaPortState s_;
  Vector7 offset_ = Vector7::Zero();
};

}  // namespace sa::teleop
