// Crash safety end to end: `sa record` takes a 1 kHz stream over DDS (another process,
// loopback) and is SIGKILLed; the file's completed chunks are all readable, and
// `sa recording recover` rewrites it into a valid file holding every message of those
// chunks (at least all the recorder had reported flushed). Killed during an episode, the
// episode's staging file is merged in as a crashed episode.
#include <atomic>
#include <cstdio>
#include <thread>

#include <nlohmann/json.hpp>

#include "logger_test_util.hpp"
#include "sa/dds/endpoint.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/logger/recording_info.hpp"
#include "sa/logger/recording_writer.hpp"

namespace sa::logger_test {
namespace {

// Publishes follower and leader joint state at 1 kHz (wall clock) until stopped.
class Publisher {
 public:
  explicit Publisher(uint32_t domain) : p_(dds::default_domain_config(domain)) {
    thread_ = std::thread([this] { run(); });
  }
  ~Publisher() {
    stop_ = true;
    thread_.join();
  }
  uint64_t published() const { return n_; }

 private:
  void run() {
    dds::Writer<sa_msg_JointState> f(p_, dds::topics::follower_joint_state(), {}, "follower_control");
    dds::Writer<sa_msg_JointState> l(p_, dds::topics::leader_joint_state(), {}, "leader_control");
    int64_t next = monotonic_now_ns();
    while (!stop_) {
      sa_msg_JointState s{};
      s.q[0] = static_cast<double>(n_);
      f.publish(s, wall_now_ns());
      l.publish(s, wall_now_ns());
      n_ += 2;
      next += kNsPerMs;
      timespec ts{static_cast<time_t>(next / kNsPerSec), static_cast<long>(next % kNsPerSec)};
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    }
  }
  dds::Participant p_;
  std::atomic<bool> stop_{false};
  std::atomic<uint64_t> n_{0};
  std::thread thread_;
};

// The last progress line of `sa record --progress-json` (or "").
std::string last_line(const fs::path& out) {
  const std::string s = slurp(out);
  const size_t end = s.rfind('\n');
  if (end == std::string::npos) return {};
  const size_t start = s.rfind('\n', end - 1);
  return s.substr(start == std::string::npos ? 0 : start + 1, end - (start == std::string::npos ? 0 : start + 1));
}

// A count of a JSON object (a progress line, recover --json); 0 if absent or unreadable.
uint64_t field(const std::string& json, const std::string& key) {
  const nlohmann::json j = nlohmann::json::parse(json, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || !j.contains(key) || !j[key].is_number_unsigned()) return 0;
  return j[key].get<uint64_t>();
}

// Messages in the complete chunks of a file without a summary (what a crash left).
uint64_t messages_in_complete_chunks(const fs::path& f) {
  mcap::Reader r(f);
  EXPECT_FALSE(r.has_summary()) << "a killed recorder cannot have written the summary";
  mcap::ReadOptions o;
  o.use_summary = false;
  o.allow_truncated = true;
  return r.read_messages(o, [](const mcap::MessageView&) { return true; });
}

struct Recording {
  fs::path dir, file, progress;
  uint32_t domain;
  std::unique_ptr<test::Background> rec;
  explicit Recording(const std::string& tag) : dir(test::temp_dir(tag)), domain(test::unique_domain()) {
    file = dir / "crash.mcap";
    progress = dir / "progress.jsonl";
    rec = std::make_unique<test::Background>(
        test::sa_bin() + " record --topics sa/follower/joint_state,sa/leader/joint_state --episodes commands" +
            " --domain " + std::to_string(domain) + " --out " + quote(file) +
            " --flush 0.2 --progress-json --report-interval 0.05",
        progress.string());
  }
  // Waits until the recorder reports `key` >= n.
  bool wait(const std::string& key, uint64_t n, double timeout_s) {
    return test::wait_for([&] { return field(last_line(progress), key) >= n; }, timeout_s);
  }
};

TEST(LoggerCrash, SigkillLeavesCompletedChunksAndRecoverRebuildsTheFile) {
  Recording r("logger-crash");
  Publisher pub(r.domain);
  ASSERT_TRUE(r.wait("flushed", 1500, 60)) << "recorder never flushed 1500 messages: " << slurp(r.progress);
  const uint64_t flushed = field(last_line(r.progress), "flushed");
  EXPECT_EQ(r.rec->stop(SIGKILL, 10), -SIGKILL);
  const uint64_t in_chunks = messages_in_complete_chunks(r.file);
  EXPECT_GE(in_chunks, flushed) << "every message reported flushed is in a complete chunk";

  const fs::path fixed = r.dir / "fixed.mcap";
  const auto out = test::run_command(test::sa_bin() + " recording recover " + quote(r.file) + " --out " +
                                         quote(fixed) + " --json",
                                     120, false);
  ASSERT_EQ(out.exit_code, 0) << out.output;
  EXPECT_EQ(field(out.output, "messages"), in_chunks) << out.output;
  mcap::Reader fx(fixed);
  ASSERT_TRUE(fx.has_summary()) << fx.summary_problem();
  EXPECT_TRUE(fx.verify().ok()) << fx.verify().to_string();
  EXPECT_EQ(fx.statistics()->message_count, in_chunks);
  // The human form says how many were saved.
  const auto human = test::run_command(test::sa_bin() + " recording recover " + quote(r.file) + " --out " +
                                           quote(r.dir / "fixed2.mcap"),
                                       120);
  EXPECT_NE(human.output.find("recovered " + std::to_string(in_chunks) + " messages"), std::string::npos)
      << human.output;
  const auto info = test::run_command(test::sa_bin() + " recording info " + quote(fixed), 60);
  EXPECT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("sa/follower/joint_state"), std::string::npos) << info.output;
  fs::remove_all(r.dir);
}

TEST(LoggerCrash, KilledDuringAnEpisodeRecoversTheEpisodeInPlace) {
  Recording r("logger-crash-ep");
  Publisher pub(r.domain);
  ASSERT_TRUE(r.wait("flushed", 300, 60)) << slurp(r.progress);
  const auto start = test::run_command(test::sa_bin() + " record episode start operator=carol --domain " +
                                           std::to_string(r.domain) + " --timeout 20",
                                       60);
  ASSERT_EQ(start.exit_code, 0) << start.output;
  EXPECT_NE(start.output.find("episode 0 started"), std::string::npos) << start.output;
  ASSERT_TRUE(r.wait("staged_flushed", 1000, 60)) << last_line(r.progress);
  const uint64_t flushed = field(last_line(r.progress), "flushed");
  const uint64_t staged = field(last_line(r.progress), "staged_flushed");
  EXPECT_EQ(r.rec->stop(SIGKILL, 10), -SIGKILL);
  ASSERT_TRUE(fs::exists(logger::staging_path(r.file)));

  const auto out = test::run_command(test::sa_bin() + " recording recover " + quote(r.file) + " --json", 120, false);
  ASSERT_EQ(out.exit_code, 0) << out.output;
  EXPECT_GE(field(out.output, "messages"), flushed + staged) << out.output;
  EXPECT_GE(field(out.output, "staged_messages"), staged) << out.output;
  EXPECT_TRUE(fs::exists(r.file.string() + ".bak")) << "the damaged original is kept";
  EXPECT_FALSE(fs::exists(logger::staging_path(r.file)));
  const auto s = logger::summarize_recording(r.file);
  ASSERT_TRUE(s.has_summary);
  ASSERT_EQ(s.episodes.size(), 1u);
  EXPECT_EQ(s.episodes[0].meta.at("operator"), "carol");
  EXPECT_EQ(s.episodes[0].meta.at("end_reason"), "logger_crash");
  EXPECT_GE(s.episodes[0].messages, staged);
  fs::remove_all(r.dir);
}

}  // namespace
}  // namespace sa::logger_test
