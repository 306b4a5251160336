// `sa` as a user runs it with wrong, out-of-range or hostile input: every usage error
// exits 2 at once with a message naming the option and what it accepts, before a study
// or a trial starts; an alias-bomb deployment is refused in under a second with its place;
// a study label with quotes and backslashes survives into summary.json.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <yaml-cpp/yaml.h>

#include "sa/study/metrics.hpp"
#include "sa/test/support.hpp"

namespace {

using sa::test::run_command;

bool contains(const std::string& s, const std::string& needle) { return s.find(needle) != std::string::npos; }

struct Timed {
  sa::test::CommandResult r;
  double seconds = 0;
};

Timed run_timed(const std::string& args, double timeout_s = 60) {
  const auto t0 = std::chrono::steady_clock::now();
  Timed t;
  t.r = run_command(sa::test::sa_bin() + " " + args, timeout_s);
  t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return t;
}

// Exit 2 within a few seconds (no trial ran: one trial takes longer), with `message`.
void expect_usage_error(const std::string& args, const std::string& message) {
  const Timed t = run_timed(args);
  EXPECT_EQ(t.r.exit_code, 2) << "sa " << args << "\n" << t.r.output;
  EXPECT_LT(t.seconds, 5.0) << "sa " << args;
  EXPECT_TRUE(contains(t.r.output, message)) << "sa " << args << ": missing '" << message << "' in\n" << t.r.output;
  EXPECT_FALSE(contains(t.r.output, "Traceback")) << t.r.output;
}

TEST(StrictCli, StudyNumbersTasksAndMethodsAreCheckedBeforeAnyTrial) {
  const std::string out = sa::test::temp_dir("strict-study");
  const std::string o = " --out " + out + "/run";
  expect_usage_error("study --reps 0" + o, "--reps: 0 is out of range 1..100");
  expect_usage_error("study --reps -3" + o, "--reps: -3 is out of range 1..100");
  expect_usage_error("study --jobs 0" + o, "--jobs: 0 is out of range 1..64");
  expect_usage_error("study --seed -1" + o, "--seed: '-1' is not a non-negative decimal integer");
  expect_usage_error("study --time-limit nan" + o, "--time-limit");
  expect_usage_error("study --participants novice:x" + o, "count must be a whole number");
  expect_usage_error("study --participants novice:0" + o, "needs at least one participant");
  expect_usage_error("study --tasks Z" + o, "unknown task 'Z' (tasks: A, B, C, D, E, F");
  expect_usage_error("study --methods unilateral,telepathy" + o,
                     "unknown method 'telepathy' (methods: unilateral, bilateral, shared)");
  expect_usage_error("study --nosuch" + o, "nosuch");
  // Nothing was started: no trials file, no output directory.
  EXPECT_FALSE(std::filesystem::exists(out + "/run"));
}

TEST(StrictCli, ReportOnlyOnAFolderWithoutTrialsIsAClearError) {
  const std::string dir = sa::test::temp_dir("strict-report");
  expect_usage_error("study --report-only --out " + dir, "holds no trials");
  EXPECT_FALSE(std::filesystem::exists(dir + "/report.md"));
}

TEST(StrictCli, TrialSeedsParticipantsAndTasksAreChecked) {
  // Was: -1 wrapped to 2^64-1 and the error blamed sim_trial.yaml:31.
  expect_usage_error("trial --seed -1", "--seed: '-1' is not a non-negative decimal integer");
  expect_usage_error("trial --seed 9223372036854775808", "out of range 0..9223372036854775807");
  expect_usage_error("trial --study-seed 0x10", "not a non-negative decimal integer");
  expect_usage_error("trial --participant 5000", "5000 is out of range 0..999");
  expect_usage_error("trial --task Z", "unknown task 'Z'");
  expect_usage_error("trial --task /nonexistent/t.yaml", "task file '/nonexistent/t.yaml' does not exist");
  expect_usage_error("trial --time-limit -1", "--time-limit");
  expect_usage_error("trial --method telepathy", "telepathy");
  const Timed help = run_timed("trial --help");
  EXPECT_EQ(help.r.exit_code, 0) << help.r.output;
}

TEST(StrictCli, LaunchDurationMustBePositiveAndFinite) {
  const std::string file = sa::test::source_dir() + "/deployment/sim_trial.yaml";
  for (const char* d : {"-5", "0", "nan", "inf"}) {
    expect_usage_error("launch " + file + " --duration " + d, "--duration");
  }
  expect_usage_error("graph --domain 999", "--domain: 999 is out of range 0..232");
}

TEST(StrictCli, AnAliasBombDeploymentIsRefusedInUnderASecondWithItsPlace) {
  const std::string dir = sa::test::temp_dir("strict-bomb");
  std::string bomb = "a: &a [\"lol\",\"lol\",\"lol\",\"lol\",\"lol\",\"lol\",\"lol\",\"lol\",\"lol\"]\n";
  for (char c = 'b'; c <= 'i'; ++c) {
    bomb += std::string(1, c) + ": &" + c + " [";
    for (int k = 0; k < 9; ++k) bomb += std::string(k ? "," : "") + "*" + static_cast<char>(c - 1);
    bomb += "]\n";
  }
  std::ofstream(dir + "/bomb.yaml") << bomb;
  const Timed t = run_timed("launch " + dir + "/bomb.yaml --duration 1", 30);
  EXPECT_EQ(t.r.exit_code, 2) << t.r.output;
  EXPECT_LT(t.seconds, 1.0) << t.r.output;
  EXPECT_TRUE(contains(t.r.output, dir + "/bomb.yaml:6:")) << t.r.output;
  EXPECT_TRUE(contains(t.r.output, "YAML aliases expand this document to more than 100000 nodes")) << t.r.output;
  std::printf("sa launch on the %zu-byte alias bomb: exit %d after %.3f s\n", bomb.size(), t.r.exit_code, t.seconds);
}

TEST(StrictCli, AStudyLabelWithQuotesAndBackslashesSurvivesIntoSummaryJson) {
  const std::string dir = sa::test::temp_dir("strict-label");
  const std::string task = "my \"odd\" task\\v2";  // a task given by a strange name
  {
    std::ofstream csv(dir + "/trials.csv");
    csv << sa::study::csv_header() << "\n";
    for (int p = 0; p < 2; ++p) {
      sa::study::TrialRow r;
      r.participant = p;
      r.level = "novice";
      r.task = task;
      r.method = "shared";
      r.seed = 1;
      r.success = p == 0;
      r.failure_reason = p == 0 ? "" : "jammed";
      r.t_move_s = 5;
      r.t_insert_s = p == 0 ? 10 : -1;
      r.t_entire_s = p == 0 ? 15 : 60;
      csv << sa::study::to_csv(r) << "\n";
    }
  }
  const auto r = run_command(sa::test::sa_bin() + " study --report-only --out " + dir, 120);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const YAML::Node s = YAML::LoadFile(dir + "/summary.json");  // JSON is YAML: a second, independent parser
  const YAML::Node g = s["by_task_method"][task + "|shared"];
  ASSERT_TRUE(g) << sa::test::read_file(dir + "/summary.json");
  EXPECT_EQ(g["n"].as<int>(), 2);
  EXPECT_EQ(g["successes"].as<int>(), 1);
  EXPECT_DOUBLE_EQ(g["success_rate"].as<double>(), 0.5);
  EXPECT_EQ(s["trials"].as<int>(), 2);
}

}  // namespace
