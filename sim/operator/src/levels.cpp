#include "sa/operator/levels.hpp"

#include <algorithm>
#include <cmath>

#include "sa/common/error.hpp"

namespace sa::operator_model {

std::string_view to_string(Level l) {
  switch (l) {
    case Level::novice: return "novice";
    case Level::intermediate: return "intermediate";
    case Level::expert: return "expert";
  }
  return "?";
}

Level level_from_string(std::string_view s) {
  if (s == "novice") return Level::novice;
  if (s == "intermediate") return Level::intermediate;
  if (s == "expert") return Level::expert;
  throw ConfigError("operator level '" + std::string(s) + "' must be one of: novice, intermediate, expert");
}

namespace {

// Level means (novice, intermediate, expert); participants vary around them with a
// log-normal spread so that values stay positive. Sources: docs/operator_model.md.
struct Range {
  double novice, intermediate, expert;
  double at(Level l) const { return l == Level::novice ? novice : l == Level::intermediate ? intermediate : expert; }
};

}  // namespace

Participant sample_participant(Level level, uint32_t id, uint64_t seed) {
  // One stream per (seed, level, id): the same participant whatever else is in the study.
  std::seed_seq seq{static_cast<uint32_t>(seed), static_cast<uint32_t>(seed >> 32), static_cast<uint32_t>(level), id};
  std::mt19937_64 rng(seq);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double spread = 0.25;  // between-participant log-sd within a level
  auto draw = [&](const Range& r) { return r.at(level) * std::exp(spread * n01(rng) - 0.5 * spread * spread); };

  Participant p;
  p.level = level;
  p.id = id;
  p.lateral_bias_m = draw({0.45e-3, 0.30e-3, 0.18e-3});
  p.lateral_noise_m = draw({0.20e-3, 0.12e-3, 0.08e-3});
  p.depth_bias_m = draw({1.2e-3, 0.8e-3, 0.5e-3});
  p.depth_noise_m = draw({0.5e-3, 0.35e-3, 0.25e-3});
  p.tilt_perception_rad = draw({0.012, 0.008, 0.005});
  p.reaction_delay_s = draw({0.30, 0.25, 0.20});
  p.tremor_amplitude_m = draw({60e-6, 40e-6, 25e-6});
  p.tremor_freq_hz = std::clamp(10.0 + 1.0 * n01(rng), 8.0, 12.0);
  p.orientation_error_rad = draw({0.030, 0.018, 0.009});
  p.orientation_tau_s = draw({1.5, 2.0, 3.0});
  p.hand_stiffness = draw({600.0, 450.0, 350.0});  // novices grip tighter
  p.hand_damping = 2.0 * std::sqrt(p.hand_stiffness * 1.5);
  p.hand_rot_stiffness = draw({4.0, 3.0, 2.5});
  p.hand_rot_damping = 2.0 * std::sqrt(p.hand_rot_stiffness * 0.003);
  // One reach speed for every level: no source separates the levels' reach speed; practice
  // shortens reaches through fewer, better-aimed submovements, which the perception errors
  // already give (docs/operator_model.md). (Novice 50 / expert 35 mm/s had no source and made
  // experts' approach the slower one.)
  p.move_speed = draw({0.04, 0.04, 0.04});
  // People adapt their visual-correction gain to their own delay (McRuer & Jex 1967's
  // crossover model: the loop's crossover frequency times the delay stays near 1), so what a
  // participant draws is that product; the level means are those of 3 /s at 300 ms, 4 /s at
  // 250 ms and 5 /s at 200 ms. (Drawn apart, a slow eye with a high gain made a loop that
  // oscillated: an expert at 366 ms and 4.75 /s swung the peg 20 mm above the hole for 60 s.)
  p.visual_gain = draw({0.9, 1.0, 1.0}) / p.reaction_delay_s;
  p.push_force_n = draw({14.0, 11.0, 9.0});
  p.push_force_cv = draw({0.25, 0.15, 0.08});
  p.unilateral_press_m = draw({3.5e-3, 2.5e-3, 1.5e-3});
  p.patience_s = draw({2.5, 1.8, 1.2});
  p.hand_wiggle_nm = draw({0.15, 0.25, 0.35});
  p.realign_gain = std::clamp(draw({0.3, 0.5, 0.7}), 0.0, 0.95);
  // Drawn last, so that the participants' earlier parameters stay what they were.
  // One maximum and one reflex latency for every level: no source separates the levels.
  p.max_hand_force_n = draw({40.0, 40.0, 40.0});
  p.reflex_latency_s = std::clamp(draw({0.075, 0.075, 0.075}), 0.05, 0.10);
  return p;
}

}  // namespace sa::operator_model
