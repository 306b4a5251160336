#include "sa/skill_library/builtin_skills.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace sa::skill_library {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// The wiggle's parameter names per axis (x, y, z, rx, ry, rz): the descriptor declares them,
// set_params reads them back by name.
constexpr const char* kWiggleAmplitude[6] = {"a_x", "a_y", "a_z", "angle_rx", "angle_ry", "a_rz"};
constexpr const char* kWiggleFrequency[6] = {"f_x", "f_y", "f_z", "f_rx", "f_ry", "f_rz"};
constexpr const char* kWigglePhase[6] = {"phi_x", "phi_y", "phi_z", "phi_rx", "phi_ry", "phi_rz"};

}  // namespace

// ---------------------------------------------------------------------------- wiggle

SkillDescriptor Wiggle::descriptor() {
  SkillDescriptor d;
  d.name = "wiggle";
  d.version = "2.0.0";
  d.description = "rocking by an angle about EE rx/ry (Lissajous), through the tip's rotational stiffness; "
                  "optional sinusoidal forces and rz torque";
  d.uses_axes = "rx,ry";  // the defaults; x, y, z, rz with a_j > 0
  // Force amplitudes up to 30 N, the rz torque up to 5 Nm (Panda joints 5-7 well inside
  // their 12 Nm limit at the default lever arms); angles up to 5 deg.
  for (int j = 0; j < 6; ++j) {
    if (j == kRx || j == kRy) {
      d.params.push_back({kWiggleAmplitude[j], -1.0, -1.0, 5.0, "deg",
                          std::string("rocking amplitude about EE ") + kAxisNames[j - 3] +
                              " (-1: from the task's clearance)"});
    } else if (j == kRz) {
      d.params.push_back({kWiggleAmplitude[j], 0.0, 0.0, 5.0, "Nm", "torque amplitude about EE z"});
    } else {
      d.params.push_back({kWiggleAmplitude[j], 0.0, 0.0, 30.0, "N",
                          std::string("force amplitude along EE ") + kAxisNames[j]});
    }
  }
  for (int j = 0; j < 6; ++j) {
    const double f = j == kRx ? 1.5 : (j == kRy ? 2.0 : 1.0);
    d.params.push_back({kWiggleFrequency[j], f, 0.0, 20.0, "Hz",
                        std::string("frequency on ") + kAxisNames[j]});
  }
  for (int j = 0; j < 6; ++j) {
    const double phi = j == kRy ? std::numbers::pi / 2.0 : 0.0;
    d.params.push_back({kWigglePhase[j], phi, -kTwoPi, kTwoPi, "rad",
                        std::string("phase on ") + kAxisNames[j]});
  }
  d.make = [] { return std::make_unique<Wiggle>(); };
  return d;
}

std::string Wiggle::check(const ParamView& p) const {
  for (const char* name : {kWiggleAmplitude[kRx], kWiggleAmplitude[kRy]}) {
    const double a = p.get(name);
    if (a < 0.0 && a != -1.0) {
      char buf[128];
      std::snprintf(buf, sizeof(buf), "%s = %g deg: an angle >= 0, or -1 for the task's", name, a);
      return buf;
    }
  }
  return {};
}

void Wiggle::set_params(const ParamView& p) noexcept {
  for (size_t j = 0; j < 6; ++j) {
    a_[j] = p.get(kWiggleAmplitude[j]);
    f_[j] = p.get(kWiggleFrequency[j]);
    phi_[j] = p.get(kWigglePhase[j]);
  }
}

double Wiggle::task_angle(const TaskInput& task) noexcept {
  constexpr double kDeg = std::numbers::pi / 180.0;
  const double wedge_engagement = task.friction * task.peg_size;  // m, Whitney's l < mu D
  if (!task.valid || !(task.clearance > 0.0) || !(wedge_engagement > 0.0)) return kWiggleMinAngleDeg * kDeg;
  return std::clamp(task.clearance / wedge_engagement, kWiggleMinAngleDeg * kDeg, kWiggleMaxAngleDeg * kDeg);
}

void Wiggle::evaluate(const SkillInput& in, Wrench6& f_ff) noexcept {
  constexpr double kDeg = std::numbers::pi / 180.0;
  for (size_t j : {0u, 1u, 2u, 5u}) {
    f_ff[j] = a_[j] == 0.0 ? 0.0 : a_[j] * std::sin(kTwoPi * f_[j] * in.t + phi_[j]);
  }
  double theta[2];
  for (size_t i = 0; i < 2; ++i) {
    const double amplitude = a_[3 + i] < 0.0 ? task_angle(in.task) : a_[3 + i] * kDeg;
    theta[i] = amplitude * std::sin(kTwoPi * f_[3 + i] * in.t + phi_[3 + i]);
  }
  const auto& k = in.tip_rot_stiffness;
  f_ff[kRx] = k[0] * theta[0] + k[1] * theta[1];
  f_ff[kRy] = k[2] * theta[0] + k[3] * theta[1];
}

// ---------------------------------------------------------------------------- spiral_search

SkillDescriptor SpiralSearch::descriptor() {
  SkillDescriptor d;
  d.name = "spiral_search";
  d.version = "1.0.0";
  d.description =
      "lateral force along an Archimedean spiral (F = stiffness * radius) with an axial push; "
      "lateral force fades once the peg is in the hole";
  d.uses_axes = "x,y,z";
  d.params = {
      {"pitch", 0.5e-3, 0.0, 5e-3, "m", "radius growth per revolution"},
      {"rev_per_s", 1.0, 0.01, 5.0, "1/s", "revolutions per second"},
      {"r0", 0.0, 0.0, 0.02, "m", "start radius"},
      {"r_max", 3e-3, 0.0, 0.02, "m", "largest radius; the spiral then winds back in to r0"},
      {"stiffness", 2000.0, 0.0, 20000.0, "N/m", "lateral stiffness converting the radius into force"},
      {"f_lat_max", 10.0, 0.0, 30.0, "N", "lateral force limit"},
      {"f_push", 8.0, 0.0, 40.0, "N", "axial push along +z_EE (into the hole)"},
      {"found_depth", 2e-3, 1e-4, 0.05, "m", "depth at which the hole counts as found"},
      {"fade_s", 0.1, 0.0, 2.0, "s", "lateral force fade-out time once found"},
      {"phase0", 0.0, -kTwoPi, kTwoPi, "rad", "start angle of the spiral in the EE x-y plane"},
  };
  d.make = [] { return std::make_unique<SpiralSearch>(); };
  return d;
}

std::string SpiralSearch::check(const ParamView& p) const {
  const double r0 = p.get("r0"), r_max = p.get("r_max");
  if (r0 > r_max) {
    char buf[128];
    std::snprintf(buf, sizeof(buf), "r0 = %g m must not exceed r_max = %g m", r0, r_max);
    return buf;
  }
  return {};
}

void SpiralSearch::set_params(const ParamView& p) noexcept {
  pitch_ = p.get("pitch");
  rev_per_s_ = p.get("rev_per_s");
  r0_ = p.get("r0");
  r_max_ = p.get("r_max");
  stiffness_ = p.get("stiffness");
  f_lat_max_ = p.get("f_lat_max");
  f_push_ = p.get("f_push");
  found_depth_ = p.get("found_depth");
  fade_s_ = p.get("fade_s");
  phase0_ = p.get("phase0");
}

void SpiralSearch::reset() noexcept {
  found_ = false;
  found_t_ = 0.0;
}

double SpiralSearch::radius(double t) const noexcept {
  const double span = r_max_ - r0_;
  const double travel = pitch_ * rev_per_s_ * std::max(t, 0.0);  // unfolded growth, m
  if (span <= 0.0) return r0_;
  const double u = std::fmod(travel, 2.0 * span);  // out and back is one period
  return r0_ + (u <= span ? u : 2.0 * span - u);
}

void SpiralSearch::evaluate(const SkillInput& in, Wrench6& f_ff) noexcept {
  const ContactInput& c = in.contact;
  if (!found_ && c.valid &&
      (c.phase == ContactPhase::inserting || c.phase == ContactPhase::inserted || c.depth >= found_depth_)) {
    found_ = true;
    found_t_ = in.t;
  }
  double scale = 1.0;
  if (found_) scale = fade_s_ > 0.0 ? std::clamp(1.0 - (in.t - found_t_) / fade_s_, 0.0, 1.0) : 0.0;
  const double theta = phase0_ + kTwoPi * rev_per_s_ * in.t;
  const double force = scale * std::min(stiffness_ * radius(in.t), f_lat_max_);
  f_ff = {force * std::cos(theta), force * std::sin(theta), f_push_, 0.0, 0.0, 0.0};
}

// ---------------------------------------------------------------------------- push

SkillDescriptor Push::descriptor() {
  SkillDescriptor d;
  d.name = "push";
  d.version = "1.0.0";
  d.description = "constant axial force along +z_EE (into the hole), optional linear ramp-in";
  d.uses_axes = "z";
  d.params = {
      {"force", 10.0, 0.0, 40.0, "N", "axial force along +z_EE"},
      {"ramp_s", 0.0, 0.0, 5.0, "s", "ramp-in time from activation (0: step)"},
  };
  d.make = [] { return std::make_unique<Push>(); };
  return d;
}

void Push::set_params(const ParamView& p) noexcept {
  force_ = p.get("force");
  ramp_s_ = p.get("ramp_s");
}

void Push::evaluate(const SkillInput& in, Wrench6& f_ff) noexcept {
  const double s = ramp_s_ > 0.0 ? std::clamp(in.t / ramp_s_, 0.0, 1.0) : 1.0;
  f_ff = {0.0, 0.0, s * force_, 0.0, 0.0, 0.0};
}

// ---------------------------------------------------------------------------- none

SkillDescriptor NoSkill::descriptor() {
  SkillDescriptor d;
  d.name = "none";
  d.version = "1.0.0";
  d.description = "no feedforward wrench (f_ff = 0)";
  d.uses_axes = "";
  d.make = [] { return std::make_unique<NoSkill>(); };
  return d;
}

void add_builtin_skills(SkillSink& sink) {
  sink.add(Wiggle::descriptor());
  sink.add(SpiralSearch::descriptor());
  sink.add(Push::descriptor());
  sink.add(NoSkill::descriptor());
}

}  // namespace sa::skill_library
