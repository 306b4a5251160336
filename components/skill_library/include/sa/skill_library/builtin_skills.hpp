#pragma once
// The built-in skills. All wrenches are in the follower EE frame (N, Nm), t is the time
// since the skill became active (s). See skill.hpp for the interface.
//
// wiggle (default, SPEC §3): per EE axis j in {x, y, z, rx, ry, rz}
//     f_ff,j(t) = a_j sin(2 pi f_j t + phi_j)
//   Defaults: a_rx = a_ry = 1 Nm, f_rx = 1.5 Hz, f_ry = 2.0 Hz, phi_ry = pi/2, every other
//   a_j = 0: the two torques trace a Lissajous figure (f_ry / f_rx = 4/3, period 2 s).
//   A constant push along z is a_z with f_z = 0, phi_z = pi/2.
//
// spiral_search: a lateral force along an Archimedean spiral plus a constant axial push,
//   to find the hole mouth under position uncertainty. With omega = 2 pi rev_per_s,
//     theta(t) = phase0 + omega t
//     rho(t)   = r0 + pitch rev_per_s t, folded back and forth into [r0, r_max]
//                (out to r_max, back in to r0, out again, ...)
//     F(t)     = min(stiffness rho(t), f_lat_max)
//     f_ff     = (F cos theta, F sin theta, f_push, 0, 0, 0)
//   rho is the set-point offset the lateral force would produce against a lateral
//   stiffness `stiffness`: the radius grows by `pitch` per revolution, one revolution
//   takes 1 / rev_per_s. Once the contact state shows the peg in the hole (phase
//   inserting or inserted, or depth >= found_depth) the lateral force fades linearly to 0
//   over fade_s and only the push remains (latched until the skill is reset).
//
// push: f_ff = (0, 0, force min(1, t / ramp_s), 0, 0, 0)   (ramp_s = 0: a step)
//
// none: f_ff = 0.
#include <array>

#include "sa/skill_library/skill.hpp"

namespace sa::skill_library {

class Wiggle final : public Skill {
 public:
  // Parameter order: a_x..a_rz (0-5), f_x..f_rz (6-11), phi_x..phi_rz (12-17).
  static SkillDescriptor descriptor();
  void set_params(const ParamView& p) noexcept override;
  void evaluate(const SkillInput& in, Wrench6& f_ff) noexcept override;

 private:
  std::array<double, 6> a_{}, f_{}, phi_{};
};

class SpiralSearch final : public Skill {
 public:
  static SkillDescriptor descriptor();
  std::string check(const ParamView& p) const override;
  void set_params(const ParamView& p) noexcept override;
  void reset() noexcept override;
  void evaluate(const SkillInput& in, Wrench6& f_ff) noexcept override;
  // The folded spiral radius rho(t), m (exposed for tests and plots).
  double radius(double t) const noexcept;
  bool found() const noexcept { return found_; }

 private:
  double pitch_ = 0.5e-3, rev_per_s_ = 1.0, r0_ = 0.0, r_max_ = 3e-3, stiffness_ = 2000.0;
  double f_lat_max_ = 10.0, f_push_ = 8.0, found_depth_ = 2e-3, fade_s_ = 0.1, phase0_ = 0.0;
  bool found_ = false;
  double found_t_ = 0.0;
};

class Push final : public Skill {
 public:
  static SkillDescriptor descriptor();
  void set_params(const ParamView& p) noexcept override;
  void evaluate(const SkillInput& in, Wrench6& f_ff) noexcept override;

 private:
  double force_ = 10.0, ramp_s_ = 0.0;
};

class NoSkill final : public Skill {
 public:
  static SkillDescriptor descriptor();
  void set_params(const ParamView&) noexcept override {}
  void evaluate(const SkillInput&, Wrench6& f_ff) noexcept override { f_ff.fill(0.0); }
};

// Adds wiggle, spiral_search, push and none (in that order).
void add_builtin_skills(SkillSink& sink);

inline constexpr const char* kDefaultSkill = "wiggle";

}  // namespace sa::skill_library
