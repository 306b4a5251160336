#include "sa/logger/episode.hpp"

#include <gtest/gtest.h>

namespace sa::logger {
namespace {

TEST(EpisodeCommands, ParseSubcommandAndTags) {
  std::string err;
  auto a = parse_episode_command("start task=C operator=alice", 42, 1000, err);
  ASSERT_TRUE(a) << err;
  EXPECT_EQ(a->command, EpisodeCommand::start);
  EXPECT_EQ(a->source, EpisodeSource::command);
  EXPECT_EQ(a->request_id, 42u);
  EXPECT_EQ(a->stamp_ns, 1000);
  EXPECT_EQ(a->tags.at("task"), "C");
  EXPECT_EQ(a->tags.at("operator"), "alice");
  auto s = parse_episode_command("  stop outcome=success", 0, 0, err);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->command, EpisodeCommand::stop);
  EXPECT_EQ(s->tags.at("outcome"), "success");
  auto d = parse_episode_command("discard", 0, 0, err);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->command, EpisodeCommand::discard);
  EXPECT_TRUE(d->tags.empty());
  EXPECT_FALSE(parse_episode_command("pause", 0, 0, err));
  EXPECT_NE(err.find("pause"), std::string::npos);
  EXPECT_FALSE(parse_episode_command("", 0, 0, err));
}

TEST(EpisodeCommands, TrialEventsOpenAndCloseEpisodes) {
  auto s = episode_action_from_event("trial_start", "task=C method=shared operator=expert participant=0 seed=1", 5);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->command, EpisodeCommand::start);
  EXPECT_EQ(s->source, EpisodeSource::trial);
  EXPECT_EQ(s->tags.at("method"), "shared");
  EXPECT_EQ(s->tags.at("seed"), "1");
  auto e = episode_action_from_event("trial_end", "task=C outcome=success t_entire_s=12.5", 6);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->command, EpisodeCommand::stop);
  EXPECT_EQ(e->tags.at("outcome"), "success");
  EXPECT_FALSE(episode_action_from_event("phase", "from=free to=rim", 7));
  EXPECT_FALSE(episode_action_from_event("first_contact", "", 7));
}

TEST(EpisodeCommands, TargetsAndHealthEvents) {
  EXPECT_TRUE(command_targets_logger("*", "rec1"));
  EXPECT_TRUE(command_targets_logger("logger", "rec1"));
  EXPECT_TRUE(command_targets_logger("rec1", "rec1"));
  EXPECT_FALSE(command_targets_logger("follower_control", "rec1"));
  for (const char* k : {"stale_input", "safety_stop", "input_rejected", "feedback_lost", "arm_braked", "link_watchdog"}) {
    EXPECT_TRUE(is_health_event(k)) << k;
  }
  for (const char* k : {"phase", "first_contact", "trial_start", "resumed", "skill_switch"}) {
    EXPECT_FALSE(is_health_event(k)) << k;
  }
}

HealthInput clean(double duration_s) {
  HealthInput h;
  h.duration_s = duration_s;
  // A 1 kHz stream that delivered exactly its nominal count.
  h.streams.push_back({"sa/follower/joint_state", static_cast<uint64_t>(1000 * duration_s), 0, 1000.0});
  h.streams.push_back({"sa/event", 3, 0, 0.0});
  return h;
}

TEST(Health, CleanEpisodeIsOk) {
  const HealthVerdict v = judge_health(clean(10.0));
  EXPECT_TRUE(v.ok);
  EXPECT_EQ(v.text(), "ok");
  EXPECT_EQ(v.compact(), "ok");
}

TEST(Health, EachProblemMakesItBadWithItsReason) {
  {
    HealthInput h = clean(10.0);
    h.streams[0].lost = 3;
    const HealthVerdict v = judge_health(h);
    EXPECT_FALSE(v.ok);
    EXPECT_EQ(v.lost, 3u);
    EXPECT_NE(v.text().find("lost 3 samples (sa/follower/joint_state 3)"), std::string::npos) << v.text();
    EXPECT_EQ(v.compact(), "lost:3");
  }
  {
    HealthInput h = clean(10.0);
    h.deadline_misses = 12;
    EXPECT_EQ(judge_health(h).compact(), "deadline_misses:12");
  }
  {
    HealthInput h = clean(10.0);
    h.events["stale_input"] = 2;
    h.events["safety_stop"] = 1;
    const HealthVerdict v = judge_health(h);
    EXPECT_EQ(v.compact(), "safety_stop:1,stale_input:2");
    EXPECT_NE(v.text().find("stale_input x2"), std::string::npos);
  }
  {
    HealthInput h = clean(10.0);
    h.logger_dropped = 5;
    EXPECT_EQ(judge_health(h).compact(), "dropped:5");
  }
}

TEST(Health, RateThresholdIsNinetyPercentOfNominal) {
  // 10 s at 1 kHz nominal: 9000 samples is exactly 90 %, one sample of slack below that.
  HealthInput h = clean(10.0);
  h.streams[0].messages = 8999;
  EXPECT_TRUE(judge_health(h).ok);
  h.streams[0].messages = 8998;
  const HealthVerdict v = judge_health(h);
  EXPECT_FALSE(v.ok);
  EXPECT_NE(v.text().find("sa/follower/joint_state at 899.8 Hz < 90 % of 1000 Hz"), std::string::npos) << v.text();
  EXPECT_EQ(v.compact(), "rate:sa/follower/joint_state:899.8<900.0");
  // Streams without a nominal rate are never judged on rate.
  h.streams[0].nominal_hz = 0;
  EXPECT_TRUE(judge_health(h).ok);
  // A stream that stopped altogether.
  HealthInput z = clean(2.0);
  z.streams[0].messages = 0;
  EXPECT_FALSE(judge_health(z).ok);
  // Too short to judge a rate.
  HealthInput s = clean(0.2);
  s.streams[0].messages = 0;
  EXPECT_TRUE(judge_health(s).ok);
}

TEST(Health, MetadataKeepsSystemKeysOverTags) {
  HealthInput h = clean(2.0);
  h.events["stale_input"] = 1;
  const HealthVerdict v = judge_health(h);
  KeyValues tags = {{"task", "C"}, {"index", "99"}, {"outcome", "success"}};
  const auto m = episode_metadata(4, EpisodeSource::trial, tags, 1'000'000'000, 3'500'000'000, "trial_end", v, h);
  EXPECT_EQ(m.at("index"), "4");
  EXPECT_EQ(m.at("task"), "C");
  EXPECT_EQ(m.at("outcome"), "success");
  EXPECT_EQ(m.at("source"), "trial");
  EXPECT_EQ(m.at("duration_s"), "2.500000");
  EXPECT_EQ(m.at("end_reason"), "trial_end");
  EXPECT_EQ(m.at("health"), "bad: stale_input x1");
  EXPECT_EQ(m.at("health_codes"), "stale_input:1");
  EXPECT_EQ(m.at("events"), "stale_input:1");
}

}  // namespace
}  // namespace sa::logger
