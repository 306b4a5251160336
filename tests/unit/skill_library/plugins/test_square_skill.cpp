// A third-party skill as a plugin would write it: only sa/skill_library/skill.hpp, built
// as a MODULE library named libsa_skill_test_square.so.
//
// test_square: a square-wave torque about EE rx, f_rx = a sign(sin(2 pi f t)), plus a
// constant offset on ry that proves parameters reach the plugin.
#include <cmath>
#include <numbers>

#include "sa/skill_library/skill.hpp"

namespace {

using sa::skill_library::ParamView;
using sa::skill_library::Skill;
using sa::skill_library::SkillInput;
using sa::skill_library::Wrench6;

class TestSquare final : public Skill {
 public:
  std::string check(const ParamView& p) const override {
    if (p.get("offset_ry") > p.get("a")) return "offset_ry must not exceed a";
    return {};
  }
  void set_params(const ParamView& p) noexcept override {
    a_ = p.get("a");
    f_ = p.get("f");
    offset_ = p.get("offset_ry");
  }
  void evaluate(const SkillInput& in, Wrench6& f_ff) noexcept override {
    const double s = std::sin(2.0 * std::numbers::pi * f_ * in.t);
    f_ff = {0.0, 0.0, 0.0, s >= 0.0 ? a_ : -a_, offset_, 0.0};
  }

 private:
  double a_ = 0.5, f_ = 2.0, offset_ = 0.0;
};

void register_test_square(sa::skill_library::SkillSink& sink) {
  sink.add({"test_square", "0.1.0", "test plugin: square-wave torque about rx", "rx,ry",
            {{"a", 0.5, 0.0, 2.0, "Nm", "square-wave amplitude"},
             {"f", 2.0, 0.1, 10.0, "Hz", "square-wave frequency"},
             {"offset_ry", 0.0, 0.0, 2.0, "Nm", "constant torque about ry (<= a)"}},
            [] { return std::make_unique<TestSquare>(); }});
}

}  // namespace

SA_SKILL_PLUGIN(register_test_square)
