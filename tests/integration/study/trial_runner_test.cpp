// One trial of the real graph in lockstep: determinism and the failure paths.
#include "sa/study/trial_runner.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace {

using sa::study::run_trial;
using sa::study::TrialSpec;

// The result without its one machine-dependent field.
nlohmann::json without_wall_time(const std::string& json) {
  nlohmann::json j = nlohmann::json::parse(json);
  j.erase("wall_time_s");
  return j;
}

TEST(TrialRunner, SameSeedSameResult) {
  TrialSpec s;
  s.task = "C";
  s.method = "shared";
  s.level = "intermediate";
  s.seed = 4;
  s.time_limit_s = 6.0;
  const auto a = run_trial(s);
  const auto b = run_trial(s);
  EXPECT_EQ(without_wall_time(a.json), without_wall_time(b.json));
  s.seed = 5;
  const auto c = run_trial(s);
  EXPECT_NE(without_wall_time(a.json), without_wall_time(c.json)) << "the seed matters";
  EXPECT_GT(a.sim_time_s, 0.0);
}

TEST(TrialRunner, ATimeoutOnTheSurfaceIsReportedAsNeverEntered) {
  TrialSpec s;
  s.task = "F";
  s.method = "unilateral";
  s.level = "novice";
  s.time_limit_s = 3.0;  // nobody inserts F in 3 s
  const auto r = run_trial(s);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.failure_reason, "never_entered");
  EXPECT_EQ(nlohmann::json::parse(r.json).at("entered_bore"), false) << r.json;
  EXPECT_DOUBLE_EQ(r.t_entire_s, 3.0);
  EXPECT_NEAR(r.sim_time_s, 3.0, 0.01);
}

TEST(TrialRunner, SafetyViolationIsReportedAsSuch) {
  TrialSpec s;
  s.task = "C";
  s.method = "bilateral";
  s.level = "novice";
  s.time_limit_s = 20.0;
  s.extra_vars["force_limit_n"] = "3";  // any firm press trips the follower's safety stop
  const auto r = run_trial(s);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.failure_reason, "safety_stop");
  EXPECT_EQ(nlohmann::json::parse(r.json).at("safety_cause"), "follower_stop") << r.json;
  EXPECT_LT(r.sim_time_s, 20.0);
  EXPECT_EQ(r.t_entire_s, 20.0) << "failed trials count as the time limit";
}

}  // namespace
