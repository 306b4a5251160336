// Episodes in a lockstep deployment: started/stopped/discarded by command, opened and closed
// by trial events; a discarded take leaves nothing behind and numbering stays contiguous;
// each committed episode has its tags and a health verdict that names what went wrong
// (stale input, a stream below its nominal rate), published live on sa/event.
#include "logger_test_util.hpp"
#include "sa/common/key_values.hpp"
#include "sa/logger/recording_info.hpp"
#include "sa/logger/recording_writer.hpp"
#include "sa/logger/sample_codec.hpp"

namespace sa::logger_test {
namespace {

constexpr int64_t kMs = 1'000'000;

struct Recorded {
  std::map<std::string, std::vector<Msg>> topics;
  std::vector<logger::EpisodeSummary> episodes;
  std::vector<sa_msg_Event> events;
};

Recorded record_scenario(const fs::path& file) {
  run_lockstep("name: episodes\nexecutor: lockstep\ndomain: " + std::to_string(test::unique_domain()) +
                   "\nprocesses:\n  - name: all\n    components:\n"
                   "      - type: logger_test_source\n        rate_hz: 1000\n"
                   "        params:\n"
                   "          topics: [follower_joint_state, follower_ee_wrench]\n"
                   "          pause: {follower_joint_state: [1.8, 2.0]}\n"
                   "          commands:\n"
                   "            - {t: 0.2, args: \"start operator=alice task=A\"}\n"
                   "            - {t: 0.7, args: \"stop outcome=success\"}\n"
                   "            - {t: 0.8, args: \"start operator=bob\"}\n"
                   "            - {t: 1.0, args: \"discard\"}\n"
                   "            - {t: 1.7, args: \"start\", target: rec}\n"
                   "            - {t: 1.75, args: \"start\", target: somebody_else}\n"
                   "            - {t: 2.2, args: \"stop\", target: \"*\"}\n"
                   "            - {t: 2.3, args: \"stop\"}\n"
                   "          events:\n"
                   "            - {t: 1.1, kind: trial_start, source: trial_monitor,\n"
                   "               detail: \"task=C method=shared operator=expert participant=3 seed=9\"}\n"
                   "            - {t: 1.25, kind: first_contact, source: state_understanding}\n"
                   "            - {t: 1.3, kind: stale_input, source: follower_control, detail: \"topic=sa/leader/joint_state\"}\n"
                   "            - {t: 1.6, kind: trial_end, source: trial_monitor, detail: \"outcome=success t_entire_s=0.5\"}\n"
                   "      - type: logger\n        name: rec\n        rate_hz: 1000\n"
                   "        params: {out: \"" + file.string() + "\", compression: lz4}\n",
               2500);
  Recorded r;
  r.topics = read_topics(file);
  mcap::Reader rd(file);
  r.episodes = logger::read_episodes(rd);
  logger::SampleCodec codec;
  for (const auto& m : r.topics["sa/event"]) {
    sa_msg_Event e{};
    EXPECT_TRUE(codec.decode(&sa_msg_Event_desc, m.data, &e));
    r.events.push_back(e);
  }
  return r;
}

class Episodes : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = test::temp_dir("logger-ep");
    file_ = dir_ / "ep.mcap";
    rec_ = new Recorded(record_scenario(file_));
  }
  static void TearDownTestSuite() {
    delete rec_;
    fs::remove_all(dir_);
  }
  static fs::path dir_, file_;
  static Recorded* rec_;
};
fs::path Episodes::dir_, Episodes::file_;
Recorded* Episodes::rec_ = nullptr;

// Ticks (ms) of the follower joint state samples in the file.
std::vector<int64_t> ticks(const std::vector<Msg>& msgs) {
  std::vector<int64_t> t;
  for (const auto& m : msgs) t.push_back(static_cast<int64_t>(m.publish_time) / kMs);
  return t;
}

TEST_F(Episodes, NumberingIsContiguousAcrossADiscardedTake) {
  ASSERT_EQ(rec_->episodes.size(), 3u);
  for (uint32_t i = 0; i < 3; ++i) EXPECT_EQ(rec_->episodes[i].index, i);
  EXPECT_FALSE(fs::exists(logger::staging_path(file_)));
}

TEST_F(Episodes, DiscardedTakeLeavesNothingBehind) {
  // Stream ticks 0..2499 except the pause [1800, 2000) and the discarded take [800, 1000)
  // (the discard command comes with tick 1000: that tick's samples are after it).
  const auto t = ticks(rec_->topics.at("sa/follower/joint_state"));
  std::vector<int64_t> want;
  for (int64_t k = 0; k < 2500; ++k) {
    if ((k >= 800 && k < 1000) || (k >= 1800 && k < 2000)) continue;
    want.push_back(k);
  }
  EXPECT_EQ(t, want);
  // The wrench stream has the same hole, and nothing in the file has a log time inside it.
  for (const auto& [topic, msgs] : rec_->topics) {
    for (const auto& m : msgs) {
      EXPECT_FALSE(m.log_time >= 800 * kMs && m.log_time < 1000 * kMs) << topic << " at " << m.log_time;
    }
  }
}

TEST_F(Episodes, CommandEpisodeHasItsTagsRangeAndOkVerdict) {
  const auto& e = rec_->episodes[0];
  EXPECT_EQ(e.meta.at("source"), "command");
  EXPECT_EQ(e.meta.at("operator"), "alice");
  EXPECT_EQ(e.meta.at("task"), "A");
  EXPECT_EQ(e.outcome, "success");
  EXPECT_EQ(e.meta.at("end_reason"), "command");
  // Opened at the start command's tick, closed after the stop command's tick was taken.
  EXPECT_EQ(e.start_ns, 200u * kMs);
  EXPECT_EQ(e.end_ns, 700u * kMs);
  EXPECT_EQ(e.health, "ok") << e.meta.at("health");
  // Its messages are exactly the log-time range: 501 ticks of both streams, plus the start
  // command, the stop command and the logger's episode_start event.
  mcap::Reader rd(file_);
  mcap::ReadOptions ro;
  ro.start_time = e.start_ns;
  ro.end_time = e.end_ns;
  uint64_t n = 0, js = 0;
  rd.read_messages(ro, [&](const mcap::MessageView& m) {
    ++n;
    js += m.channel->topic == "sa/follower/joint_state" ? 1 : 0;
    return true;
  });
  EXPECT_EQ(js, 501u);
  EXPECT_EQ(n, e.messages);
}

TEST_F(Episodes, TrialEpisodeIsTaggedFromEventsAndBadForStaleInput) {
  const auto& e = rec_->episodes[1];
  EXPECT_EQ(e.meta.at("source"), "trial");
  EXPECT_EQ(e.meta.at("task"), "C");
  EXPECT_EQ(e.meta.at("method"), "shared");
  EXPECT_EQ(e.meta.at("operator"), "expert");
  EXPECT_EQ(e.meta.at("participant"), "3");
  EXPECT_EQ(e.meta.at("seed"), "9");
  EXPECT_EQ(e.outcome, "success");
  EXPECT_EQ(e.meta.at("t_entire_s"), "0.5");
  EXPECT_EQ(e.meta.at("t_first_contact_s"), "0.1500");
  EXPECT_EQ(e.meta.at("end_reason"), "trial_end");
  EXPECT_EQ(e.start_ns, 1100u * kMs);
  EXPECT_EQ(e.end_ns, 1600u * kMs);
  EXPECT_EQ(e.health, "bad: stale_input x1");
  EXPECT_EQ(e.meta.at("health_codes"), "stale_input:1");
}

TEST_F(Episodes, StreamBelowNominalRateMakesTheEpisodeBad) {
  const auto& e = rec_->episodes[2];
  EXPECT_EQ(e.start_ns, 1700u * kMs);
  EXPECT_EQ(e.end_ns, 2200u * kMs);
  // 301 samples (ticks 1700..2200 without the pause [1800, 2000)) in 0.5 s: 602 Hz < 900 Hz.
  EXPECT_NE(e.health.find("sa/follower/joint_state at 602.0 Hz < 90 % of 1000 Hz"), std::string::npos) << e.health;
  EXPECT_EQ(e.health.find("ee_wrench"), std::string::npos) << "the wrench kept its rate: " << e.health;
}

TEST_F(Episodes, VerdictsAndRefusalsArePublishedLive) {
  std::vector<KeyValues> health;
  int starts = 0, discards = 0, errors = 0;
  for (const auto& e : rec_->events) {
    const std::string kind = e.kind;
    if (std::string(e.header.source) != "rec") continue;
    if (kind == "episode_health") health.push_back(parse_key_values(e.detail));
    starts += kind == "episode_start";
    discards += kind == "episode_discarded";
    if (kind == "episode_error") {
      ++errors;
      EXPECT_NE(std::string(e.detail).find("error=no_open_episode"), std::string::npos) << e.detail;
      EXPECT_NE(std::string(e.detail).find("request_id=2300"), std::string::npos) << e.detail;
    }
  }
  EXPECT_EQ(starts, 3) << "the discarded take's episode_start went with it";
  EXPECT_EQ(discards, 1);
  EXPECT_EQ(errors, 1) << "the stop with no open episode";
  ASSERT_EQ(health.size(), 3u);
  EXPECT_EQ(health[0].at("verdict"), "ok");
  EXPECT_EQ(health[0].at("index"), "0");
  EXPECT_EQ(health[0].at("request_id"), "700");
  EXPECT_EQ(health[1].at("verdict"), "bad");
  EXPECT_EQ(health[1].at("reasons"), "stale_input:1");
  EXPECT_EQ(health[1].at("outcome"), "success");
  EXPECT_EQ(health[2].at("verdict"), "bad");
  EXPECT_EQ(health[2].at("reasons").rfind("rate:sa/follower/joint_state:602.0<900.0", 0), 0u) << health[2].at("reasons");
}

TEST_F(Episodes, CommandsForAnotherLoggerAreIgnored) {
  // The start at 1.75 s targets somebody_else: episode 2 is the one opened at 1.7 s.
  EXPECT_EQ(rec_->episodes[2].start_ns, 1700u * kMs);
  EXPECT_EQ(rec_->episodes[2].meta.at("end_reason"), "command");
}

}  // namespace
}  // namespace sa::logger_test
