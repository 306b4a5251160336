// The trial judge on scripted tick sequences: what ends a trial, and the counts a
// reviewer reads from a failed one (entered the bore? jams? skill time outside the bore?).
#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include "sa/trial/trial_judge.hpp"

namespace {

using sa::trial::Outcome;
using sa::trial::TrialJudge;
using sa::trial::TrialLimits;
using sa::trial::TrialSample;

constexpr double kDt = 0.001;

// Runs `f(t, sample)` each tick from t = 0 until the trial ends or `t_end`.
template <class F>
void run(TrialJudge& judge, double t_end, F&& f) {
  for (int i = 0; i * kDt <= t_end; ++i) {
    TrialSample x;
    x.t = i * kDt;
    f(x.t, x);
    if (judge.update(x, kDt)) return;
  }
}

TrialLimits limits() {
  TrialLimits l;
  l.time_limit_s = 10.0;
  l.success_depth = 0.025;
  l.contact_force_limit_n = 80.0;
  return l;
}

TEST(TrialJudge, SuccessAtTheSuccessDepthWithStageTimes) {
  TrialJudge judge(limits());
  run(judge, 20.0, [](double t, TrialSample& x) {
    x.first_contact = t >= 2.0;
    x.depth = t < 2.0 ? -0.01 : 0.01 * (t - 2.0);  // 10 mm/s after first contact
    x.in_bore = x.depth > 0.002;
  });
  EXPECT_EQ(judge.state().outcome, Outcome::success);
  EXPECT_NEAR(judge.t_move(), 2.0, 1e-9);
  EXPECT_NEAR(judge.t_insert(), 2.5, 2e-3);
  EXPECT_NEAR(judge.t_entire(), 4.5, 2e-3);
  EXPECT_TRUE(judge.state().entered_bore);
}

TEST(TrialJudge, AnImpactAboveTheForceLimitDoesNotEndTheTrialButAHeldForceDoes) {
  TrialJudge judge(limits());
  run(judge, 20.0, [](double t, TrialSample& x) {
    const bool impact = t >= 1.0 && t < 1.02;   // 20 ms: shorter than force_hold_s
    const bool pressed = t >= 3.0;              // held
    x.contact_force = impact || pressed ? 120.0 : 5.0;
  });
  EXPECT_EQ(judge.state().outcome, Outcome::safety_stop);
  EXPECT_EQ(judge.state().safety_cause, sa::trial::SafetyCause::contact_force);
  EXPECT_NEAR(judge.state().t_end, 3.0 + limits().force_hold_s, 2e-3);
  EXPECT_DOUBLE_EQ(judge.state().max_contact_force, 120.0);
  EXPECT_DOUBLE_EQ(judge.t_entire(), limits().time_limit_s) << "a failure counts as the time limit";
}

TEST(TrialJudge, CountsJamEpisodesLongerThanTheMinimumOnly) {
  TrialJudge judge(limits());
  run(judge, 20.0, [](double t, TrialSample& x) {
    // 0.5 s jammed at 1 s, a 50 ms flicker at 3 s (not a jam), 1 s jammed at 5 s with a 1 ms
    // gap in it (a new episode: the count is of stretches, each at least jam_min_s).
    x.jammed = (t >= 1.0 && t < 1.5) || (t >= 3.0 && t < 3.05) || (t >= 5.0 && t < 5.5) || (t >= 5.501 && t < 6.0);
  });
  EXPECT_EQ(judge.state().outcome, Outcome::never_entered);
  EXPECT_EQ(judge.state().jam_count, 3);
  EXPECT_FALSE(judge.state().entered_bore);
}

TEST(TrialJudge, SkillTimeInsideAndOutsideTheBore) {
  TrialJudge judge(limits());
  run(judge, 20.0, [](double t, TrialSample& x) {
    x.eta = (t >= 2.0 && t < 6.0) ? 0.8 : 0.01;  // on for 4 s, below eta_active otherwise
    x.in_bore = t >= 3.0;                         // 1 s of it before the peg entered
    x.penetration = t >= 4.0 && t < 4.1 ? 2e-5 : 1e-6;
  });
  EXPECT_NEAR(judge.state().eta_active_s, 4.0, 2e-3);
  EXPECT_NEAR(judge.state().eta_active_outside_bore_s, 1.0, 2e-3);
  EXPECT_DOUBLE_EQ(judge.state().max_penetration, 2e-5);
  EXPECT_TRUE(judge.state().entered_bore);
}

TEST(TrialJudge, ASafetyStopEndsTheTrialAndNothingCountsAfter) {
  TrialJudge judge(limits());
  run(judge, 20.0, [](double t, TrialSample& x) {
    x.safety_stop = t >= 1.0 && t < 1.001;
    x.eta = 1.0;
  });
  EXPECT_EQ(judge.state().outcome, Outcome::safety_stop);
  EXPECT_EQ(judge.state().safety_cause, sa::trial::SafetyCause::follower_stop);
  EXPECT_NEAR(judge.state().eta_active_s, 1.0, 2e-3);
  TrialSample later;
  later.t = 2.0;
  later.depth = 0.03;
  EXPECT_FALSE(judge.update(later, kDt));
  EXPECT_EQ(judge.state().outcome, Outcome::safety_stop);
}

// At the time limit the reason says where the trial got stuck.
TEST(TrialJudge, AtTheTimeLimitTheFailureIsNeverEnteredJammedOrTooSlow) {
  struct Case {
    const char* name;
    bool enters, jammed_at_end;
    Outcome expected;
  };
  for (const Case& c : {Case{"on the surface", false, false, Outcome::never_entered},
                        Case{"wedged in the bore", true, true, Outcome::jammed},
                        Case{"advancing slowly", true, false, Outcome::too_slow}}) {
    TrialJudge judge(limits());
    run(judge, 20.0, [&](double t, TrialSample& x) {
      x.in_bore = c.enters && t > 2.0;
      x.depth = c.enters && t > 2.0 ? 0.002 + 0.001 * (t - 2.0) : -0.001;  // 1 mm/s: 10 mm at 10 s
      x.jammed = c.jammed_at_end ? t > 9.0 : (t > 4.0 && t < 5.0);       // a jam earlier is not the end
    });
    EXPECT_EQ(judge.state().outcome, c.expected) << c.name;
    EXPECT_DOUBLE_EQ(judge.t_entire(), limits().time_limit_s) << c.name;
  }
}

}  // namespace

namespace {

// The result JSON through yaml-cpp (JSON is YAML): an independent parser, not the writer's.
TEST(TrialResultJson, LabelsWithQuotesBackslashesAndControlCharactersRoundTrip) {
  TrialJudge judge(TrialLimits{});
  const std::map<std::string, std::string> labels{
      {"task", "/tmp/a \"quoted\" task\\with\\backslashes.yaml"},
      {"method", "shared"},
      {"operator", "tab\there, newline\nthere, brace {\"x\": 1}, é"},
      {"seed", ""}};
  const std::string text = sa::trial::result_json(judge, 1.25, labels);
  EXPECT_EQ(text.find('\n'), std::string::npos) << "one line, as the study reads it";
  const YAML::Node n = YAML::Load(text);
  ASSERT_TRUE(n.IsMap()) << text;
  EXPECT_EQ(n["task"].as<std::string>(), labels.at("task"));
  EXPECT_EQ(n["operator"].as<std::string>(), labels.at("operator"));
  EXPECT_EQ(n["method"].as<std::string>(), "shared");
  EXPECT_FALSE(n["seed"]) << "empty labels are left out";
  EXPECT_FALSE(n["success"].as<bool>());
  EXPECT_EQ(n["failure_reason"].as<std::string>(), "running");
  EXPECT_TRUE(n["t_move_s"].IsNull()) << "no contact yet";
  EXPECT_DOUBLE_EQ(n["wall_time_s"].as<double>(), 1.25);
  EXPECT_TRUE(n["safety_cause"].IsNull());
}

TEST(TrialResultJson, InvalidUtf8InALabelIsReplacedNotThrown) {
  TrialJudge judge(TrialLimits{});
  std::string text;
  EXPECT_NO_THROW(text = sa::trial::result_json(judge, 0.0, {{"task", std::string("bad\xff byte")}}));
  EXPECT_EQ(YAML::Load(text)["task"].as<std::string>(), "bad\xef\xbf\xbd byte");  // U+FFFD
}

}  // namespace
