#pragma once
// Simulated human operators: skill levels as distributions, participants as samples.
// Parameter values and their sources: docs/operator_model.md.
#include <cstdint>
#include <random>
#include <string>
#include <string_view>

namespace sa::operator_model {

enum class Level { novice, intermediate, expert };
std::string_view to_string(Level l);
Level level_from_string(std::string_view s);  // throws ConfigError

// One participant: every quantity the model uses, fixed for all of their trials.
struct Participant {
  Level level = Level::expert;
  uint32_t id = 0;
  // Perception (through the stereo camera views). Per-trial bias ~ N(0, bias), per-frame
  // noise ~ N(0, noise); depth (along the hole axis) is worse than lateral.
  double lateral_bias_m = 0.2e-3, lateral_noise_m = 0.1e-3;
  double depth_bias_m = 0.5e-3, depth_noise_m = 0.3e-3;
  double tilt_perception_rad = 0.005;  // how well a tilt is seen (bias sd)
  double reaction_delay_s = 0.20;      // visual reaction delay
  double camera_rate_hz = 30.0;        // perception updates at the camera rate
  // Motor side.
  double tremor_amplitude_m = 30e-6;   // physiological tremor at the hand, 8-12 Hz
  double tremor_freq_hz = 10.0;
  double orientation_error_rad = 0.006;  // sd of the orientation-holding error (OU process)
  double orientation_tau_s = 2.0;        // its correlation time
  double hand_stiffness = 400.0;         // N/m, arm impedance at the grip (translation)
  double hand_damping = 30.0;            // N s/m
  double hand_rot_stiffness = 3.0;       // Nm/rad
  double hand_rot_damping = 0.15;        // Nm s/rad
  double move_speed = 0.04;              // m/s, approach speed
  double visual_gain = 4.0;              // 1/s, visual servo gain on the perceived offset
  double push_force_n = 10.0;            // intended insertion force
  double push_force_cv = 0.10;           // force regulation: relative sd of the force held
  double unilateral_press_m = 2.0e-3;    // without feedback: how far past contact the hand goes
  double max_hand_force_n = 40.0;        // the most the hand pushes with (its force saturates here)
  double reflex_latency_s = 0.075;       // felt force spike or sudden give -> easing off
  // Strategy.
  double patience_s = 1.5;               // not advancing this long: react
  double hand_wiggle_nm = 0.3;           // rocking torque when wiggling by hand
  double realign_gain = 0.6;             // fraction of the orientation error removed when realigning
};

// Draws a participant of `level` (seeded): each parameter from its level's distribution.
Participant sample_participant(Level level, uint32_t id, uint64_t seed);

}  // namespace sa::operator_model
