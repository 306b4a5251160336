// Sensing model: noise statistics, bias, the low-pass filter's time constant, the wrench
// inferred from joint torques, determinism by seed.
#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "sa/common/error.hpp"
#include "sa/sim/sensing.hpp"

namespace sa::sim {
namespace {

namespace rm = robot_model;

SensingInput still_input() {
  SensingInput in;
  in.q = rm::Vector7::Constant(0.3);
  in.dq = rm::Vector7::Zero();
  in.tau_J = rm::Vector7::Constant(1.0);
  in.tau_ext = rm::Vector7::Zero();
  std::mt19937 rng(2);
  std::normal_distribution<double> n;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 7; ++j) in.J_EE(i, j) = n(rng);
  }
  return in;
}

TEST(Sensing, NoiseHasTheConfiguredStandardDeviationAndBiasTheConfiguredMean) {
  SensingConfig c = SensingConfig::noiseless();
  c.q_noise = rm::Vector7::Constant(1e-4);
  c.q_bias = rm::Vector7::LinSpaced(-3e-4, 3e-4);
  c.tau_ext_noise = rm::Vector7::Constant(0.2);
  c.tau_ext_bias = rm::Vector7::Constant(0.5);
  SensingModel s(c, 1e-3);
  const SensingInput in = still_input();
  SensingOutput out;
  const int n = 20000;
  rm::Vector7 sum_q = rm::Vector7::Zero(), sum_q2 = rm::Vector7::Zero(), sum_t = rm::Vector7::Zero(),
              sum_t2 = rm::Vector7::Zero();
  for (int k = 0; k < n; ++k) {
    s.update(in, out);
    const rm::Vector7 eq = out.q - in.q, et = out.tau_ext - in.tau_ext;
    sum_q += eq;
    sum_q2 += eq.cwiseProduct(eq);
    sum_t += et;
    sum_t2 += et.cwiseProduct(et);
  }
  for (int i = 0; i < 7; ++i) {
    const double mq = sum_q[i] / n, sq = std::sqrt(sum_q2[i] / n - mq * mq);
    const double mt = sum_t[i] / n, st = std::sqrt(sum_t2[i] / n - mt * mt);
    EXPECT_NEAR(mq, c.q_bias[i], 4 * 1e-4 / std::sqrt(n));
    EXPECT_NEAR(sq, 1e-4, 0.03e-4);
    EXPECT_NEAR(mt, 0.5, 4 * 0.2 / std::sqrt(n));
    EXPECT_NEAR(st, 0.2, 0.006);
  }
}

TEST(Sensing, LowPassReachesSixtyThreePercentAfterOneTimeConstant) {
  SensingConfig c = SensingConfig::noiseless();
  c.tau_ext_cutoff_hz = 20.0;
  const double dt = 1e-3;
  SensingModel s(c, dt);
  SensingInput in = still_input();
  SensingOutput out;
  s.update(in, out);  // primes at 0
  in.tau_ext = rm::Vector7::Constant(2.0);
  const double tau_c = 1.0 / (2 * std::numbers::pi * 20.0);  // 7.96 ms
  const int k_tau = static_cast<int>(std::lround(tau_c / dt));
  for (int k = 0; k < k_tau; ++k) s.update(in, out);
  // Discrete first order: 1 - exp(-k dt / tau) after k samples.
  EXPECT_NEAR(out.tau_ext[0] / 2.0, 1.0 - std::exp(-k_tau * dt / tau_c), 1e-9);
  EXPECT_NEAR(out.tau_ext[0] / 2.0, 1.0 - std::exp(-1.0), 0.02);
  for (int k = 0; k < 20 * k_tau; ++k) s.update(in, out);
  EXPECT_NEAR(out.tau_ext[0], 2.0, 1e-6);
}

TEST(Sensing, WrenchIsRecoveredFromTheJointTorquesItCauses) {
  const SensingConfig c = SensingConfig::noiseless();
  SensingModel s(c, 1e-3);
  SensingInput in = still_input();
  rm::Vector6 F;
  F << 3.0, -2.0, 10.0, 0.2, -0.1, 0.05;
  in.tau_ext = in.J_EE.transpose() * F;
  SensingOutput out;
  s.update(in, out);
  EXPECT_LT((out.F_ext_K - F).norm(), 1e-4 * F.norm());  // only the damping's bias
}

TEST(Sensing, SameSeedSameStreamAndResetRestartsIt) {
  SensingConfig c;
  c.seed = 42;
  SensingModel a(c, 1e-3), b(c, 1e-3);
  const SensingInput in = still_input();
  SensingOutput oa, ob;
  for (int k = 0; k < 100; ++k) {
    a.update(in, oa);
    b.update(in, ob);
    ASSERT_EQ(oa.q, ob.q);
    ASSERT_EQ(oa.F_ext_K, ob.F_ext_K);
  }
  const rm::Vector7 q100 = oa.q;
  a.reset();
  a.update(in, oa);
  SensingModel fresh(c, 1e-3);
  fresh.update(in, ob);
  EXPECT_EQ(oa.q, ob.q);
  EXPECT_NE(oa.q, q100);
  c.seed = 43;
  SensingModel other(c, 1e-3);
  other.update(in, ob);
  EXPECT_NE(oa.q, ob.q);
}

TEST(Sensing, RejectsInvalidConfigurations) {
  SensingConfig c;
  c.tau_ext_noise[2] = -1.0;
  EXPECT_THROW(SensingModel(c, 1e-3), ConfigError);
  c = SensingConfig{};
  c.tau_ext_cutoff_hz = 600.0;  // above Nyquist at 1 kHz
  EXPECT_THROW(SensingModel(c, 1e-3), ConfigError);
  YAML::Node n = YAML::Load("tau_ext_noise_nm: 0.1\ntau_ext_cutoff_hz: 30\nseed: 7\n");
  Params p(n, "sensing");
  const SensingConfig f = SensingConfig::from_params(p);
  p.finish();
  EXPECT_EQ(f.tau_ext_noise, rm::Vector7::Constant(0.1));
  EXPECT_EQ(f.seed, 7u);
}

}  // namespace
}  // namespace sa::sim
