// The recording CLIs: `sa recording info` (table and --json, verified by default),
// `sa recording recover` on damaged recordings (a chunk failing its CRC, a repeated chunk:
// exit codes, what was lost, the episode's health, the result read back by Foxglove's
// @mcap/core), `sa recording play` (republishes with the original timing, bytes unchanged,
// sa/command left out by default) and a smoke run of `sa bench record --json`.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include "logger_test_util.hpp"
#include "sa/dds/endpoint.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/logger/recording_info.hpp"

namespace sa::logger_test {
namespace {

class Cli : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = test::temp_dir("logger-cli");
    file_ = dir_ / "rec.mcap";
    run_lockstep("name: cli\nexecutor: lockstep\ndomain: " + std::to_string(test::unique_domain()) +
                     "\nprocesses:\n  - name: all\n    components:\n"
                     "      - type: logger_test_source\n        rate_hz: 1000\n"
                     "        params:\n          topics: [follower_joint_state, leader_joint_state]\n"
                     "          events: [{t: 0.01, kind: trial_start, detail: \"task=B method=bilateral\"},\n"
                     "                   {t: 0.25, kind: trial_end, detail: \"outcome=timeout t_entire_s=0.24\"}]\n"
                     "          commands: [{t: 0.1, args: \"start\", target: nobody}]\n"
                     "      - type: logger\n        rate_hz: 1000\n        params: {out: \"" + file_.string() +
                     "\", chunk_kb: 16}\n",
                 300);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static fs::path dir_, file_;
};
fs::path Cli::dir_, Cli::file_;

TEST_F(Cli, InfoListsTopicsCountsAndTheEpisodeWithItsOutcome) {
  const auto t = test::run_command(test::sa_bin() + " recording info " + quote(file_), 60, false);
  ASSERT_EQ(t.exit_code, 0) << t.output;
  for (const char* s : {"sa/follower/joint_state", "sa/leader/joint_state", "sa::msg::JointState", "control",
                        "episodes:  1", "timeout", "bilateral"}) {
    EXPECT_NE(t.output.find(s), std::string::npos) << s << "\n" << t.output;
  }
  const fs::path json = dir_ / "info.json";
  const auto j = test::run_command(test::sa_bin() + " recording info --json " + quote(file_) + " > " + quote(json), 60);
  ASSERT_EQ(j.exit_code, 0) << j.output;
  // Parsed by Python's json module: valid JSON with the right numbers.
  const auto py = test::run_command(
      python3() + " -c \"import json; d = json.load(open('" + json.string() +
          "')); t = {x['topic']: x for x in d['topics']}; "
          "assert t['sa/follower/joint_state']['messages'] == 300, t; "
          "assert t['sa/follower/joint_state']['lost'] == 0, t; "
          "assert t['sa/follower/joint_state']['type'] == 'sa::msg::JointState'; "
          "assert len(d['episodes']) == 1 and d['episodes'][0]['outcome'] == 'timeout', d['episodes']; "
          "assert d['episodes'][0]['tags']['method'] == 'bilateral'; "
          "assert d['has_summary'] is True and d['recording']['lost'] == '0'; print('ok')\"",
      60);
  EXPECT_EQ(py.exit_code, 0) << py.output;
}

TEST_F(Cli, InfoOnATruncatedFileSaysToRecover) {
  const fs::path cut = dir_ / "cut.mcap";
  fs::copy_file(file_, cut, fs::copy_options::overwrite_existing);
  fs::resize_file(cut, fs::file_size(cut) / 2);
  const auto t = test::run_command(test::sa_bin() + " recording info " + quote(cut), 60);
  EXPECT_EQ(t.exit_code, 1) << t.output;
  EXPECT_NE(t.output.find("sa recording recover"), std::string::npos) << t.output;
  const auto bad = test::run_command(test::sa_bin() + " recording info /etc/hostname", 60);
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("error"), std::string::npos) << bad.output;
}

// A chunk of the recording that lies inside its episode, and how many messages it holds
// (read from the intact file).
struct EpisodeChunk {
  mcap::ChunkIndex index;
  uint64_t messages = 0;
  uint64_t total = 0;  // messages in the whole file
};

EpisodeChunk chunk_inside_the_episode(const fs::path& file) {
  mcap::Reader r(file);
  const auto eps = logger::read_episodes(r);
  EXPECT_EQ(eps.size(), 1u);
  std::vector<mcap::ChunkIndex> inside;
  for (const auto& ci : r.chunk_indexes()) {
    if (ci.message_start_time >= eps.at(0).start_ns && ci.message_end_time <= eps.at(0).end_ns) inside.push_back(ci);
  }
  EXPECT_GE(inside.size(), 2u) << "chunk_kb 16 gives the episode several chunks";
  EpisodeChunk c;
  c.index = inside.at(inside.size() / 2);
  r.read_messages({}, [&](const mcap::MessageView& m) {
    ++c.total;
    if (m.chunk_offset == c.index.chunk_start_offset) ++c.messages;
    return true;
  });
  return c;
}

std::vector<char> bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_file(const fs::path& p, const std::vector<char>& b) {
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(b.data(), static_cast<std::streamsize>(b.size()));
}

// Foxglove's @mcap/core reads `file` and must count `messages`.
void expect_node_reads(const fs::path& file, uint64_t messages) {
  fs::path node_dir;
  const std::string err = prepare_node_dir(node_dir);
  ASSERT_TRUE(err.empty()) << err;
  const fs::path expect = file.string() + ".expect.json";
  std::ofstream(expect) << "{\"messageCount\": " << messages << "}\n";
  const auto v = test::run_command("node " + quote(node_dir / "validate.mjs") + " " + quote(file) + " --expect-json " +
                                       quote(expect),
                                   240, false);
  EXPECT_EQ(v.exit_code, 0) << v.output;
}

TEST_F(Cli, RecoverOnAChunkFailingItsCrcExitsWithTheLossAndTheEpisodeBad) {
  const auto chunk = chunk_inside_the_episode(file_);
  ASSERT_GT(chunk.messages, 0u);
  const fs::path damaged = dir_ / "crc.mcap";
  auto b = bytes_of(file_);
  b[chunk.index.chunk_start_offset + chunk.index.chunk_length / 2] ^= 0x10;
  write_file(damaged, b);

  // info verifies by default and names the chunk; --fast reads only the (intact) summary.
  const auto info = test::run_command(test::sa_bin() + " recording info " + quote(damaged), 60);
  EXPECT_EQ(info.exit_code, 3) << info.output;
  EXPECT_NE(info.output.find("DAMAGED"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("@ byte " + std::to_string(chunk.index.chunk_start_offset)), std::string::npos)
      << info.output;
  EXPECT_EQ(test::run_command(test::sa_bin() + " recording info --fast " + quote(damaged), 60).exit_code, 0);

  const fs::path fixed = dir_ / "crc_fixed.mcap";
  const auto r = test::run_command(test::sa_bin() + " recording recover " + quote(damaged) + " --out " + quote(fixed) +
                                       " --json",
                                   120, false);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  const fs::path json = dir_ / "recover.json";
  std::ofstream(json) << r.output;
  const auto py = test::run_command(
      python3() + " -c \"import json; d = json.load(open('" + json.string() + "')); "
                  "assert d['data_lost'] is True and d['dropped_chunks'] == 1, d; "
                  "assert d['lost_messages'] == " + std::to_string(chunk.messages) + ", d; "
                  "assert d['messages'] == " + std::to_string(chunk.total - chunk.messages) + ", d; "
                  "e = d['episodes_damaged']; assert len(e) == 1 and e[0]['index'] == 0, e; "
                  "assert e[0]['health'].startswith('bad: recovery lost " + std::to_string(chunk.messages) +
          " messages'), e; print('ok')\"",
      60);
  EXPECT_EQ(py.exit_code, 0) << py.output << "\n" << r.output;
  // The human form names the file and says what was lost.
  const auto human = test::run_command(test::sa_bin() + " recording recover " + quote(damaged) + " --out " +
                                           quote(dir_ / "crc_fixed2.mcap"),
                                       120);
  EXPECT_EQ(human.exit_code, 3);
  EXPECT_NE(human.output.find(damaged.string() + ": data lost: " + std::to_string(chunk.messages) + " messages"),
            std::string::npos)
      << human.output;
  EXPECT_NE(human.output.find("dropped the chunk @ byte " + std::to_string(chunk.index.chunk_start_offset)),
            std::string::npos)
      << human.output;

  // The recovered file is sound, its episode is not ok, and an independent reader agrees.
  const auto s = logger::summarize_recording(fixed, true);
  EXPECT_TRUE(s.problems.empty()) << s.problems.front();
  ASSERT_EQ(s.episodes.size(), 1u);
  EXPECT_EQ(s.episodes[0].health.rfind("bad: recovery lost " + std::to_string(chunk.messages) + " messages", 0), 0u)
      << s.episodes[0].health;
  EXPECT_EQ(test::run_command(test::sa_bin() + " recording info " + quote(fixed), 60).exit_code, 0);
  expect_node_reads(fixed, chunk.total - chunk.messages);
}

TEST_F(Cli, RecoverOnARepeatedChunkRemovesTheRepeatAndSaysSo) {
  const auto chunk = chunk_inside_the_episode(file_);
  const fs::path damaged = dir_ / "repeated.mcap";
  auto b = bytes_of(file_);
  const auto from = static_cast<std::ptrdiff_t>(chunk.index.chunk_start_offset);
  const auto to = from + static_cast<std::ptrdiff_t>(chunk.index.chunk_length + chunk.index.message_index_length);
  const std::vector<char> copy(b.begin() + from, b.begin() + to);
  b.insert(b.begin() + to, copy.begin(), copy.end());
  write_file(damaged, b);

  const auto info = test::run_command(test::sa_bin() + " recording info " + quote(damaged), 60);
  EXPECT_NE(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("duplicate chunk @ byte " + std::to_string(to)), std::string::npos) << info.output;

  const fs::path fixed = dir_ / "repeated_fixed.mcap";
  const auto r = test::run_command(test::sa_bin() + " recording recover " + quote(damaged) + " --out " + quote(fixed),
                                   120);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("removed the duplicate chunk @ byte " + std::to_string(to) + " (a copy of the chunk @ byte " +
                          std::to_string(from) + "): " + std::to_string(chunk.messages) + " messages kept once"),
            std::string::npos)
      << r.output;
  const auto s = logger::summarize_recording(fixed, true);
  EXPECT_TRUE(s.problems.empty());
  EXPECT_EQ(s.messages, chunk.total);
  ASSERT_EQ(s.episodes.size(), 1u);
  EXPECT_EQ(s.episodes[0].health, logger::summarize_recording(file_).episodes.at(0).health)
      << "nothing was lost: the recorded verdict stays";
  expect_node_reads(fixed, chunk.total);
}

struct Receiver {
  dds::Entity reader;
  std::vector<std::vector<std::byte>> bytes;
  std::vector<int64_t> source_ts;
  void take() {
    ddsi_serdata* sd[64];
    dds_sample_info_t si[64];
    for (;;) {
      const int n = dds_takecdr(reader.get(), sd, 64, si, DDS_ANY_STATE);
      if (n <= 0) return;
      for (int i = 0; i < n; ++i) {
        if (si[i].valid_data) {
          std::vector<std::byte> b(ddsi_serdata_size(sd[i]));
          ddsi_serdata_to_ser(sd[i], 0, b.size(), b.data());
          bytes.push_back(std::move(b));
          source_ts.push_back(si[i].source_timestamp);
        }
        ddsi_serdata_unref(sd[i]);
      }
    }
  }
};

TEST_F(Cli, PlayRepublishesTheBytesWithTheOriginalTiming) {
  const uint32_t domain = test::unique_domain() + 1;
  dds::Participant p(dds::default_domain_config(domain));
  std::map<std::string, Receiver> rx;
  for (const auto& name : {std::string("sa/follower/joint_state"), std::string("sa/leader/joint_state"),
                           std::string("sa/event"), std::string("sa/command")}) {
    const dds::TopicInfo* info = dds::find_topic(name);
    auto qos = dds::make_qos(info->qos, {});
    dds_qset_history(qos.get(), DDS_HISTORY_KEEP_ALL, 0);
    dds_qset_deadline(qos.get(), DDS_INFINITY);
    rx[name].reader = dds::Entity(dds_create_reader(p.handle(), p.topic(*info, name), qos.get(), nullptr));
  }
  const double rate = 2.0;
  test::Background play("exec " + test::sa_bin() + " recording play " + quote(file_) + " --domain " + std::to_string(domain) +
                        " --rate 2 --wait 2 --quiet");
  const auto rec = read_topics(file_);
  auto done = [&] {
    for (auto& [t, r] : rx) r.take();
    return rx["sa/follower/joint_state"].bytes.size() >= rec.at("sa/follower/joint_state").size();
  };
  EXPECT_TRUE(test::wait_for(done, 60));
  EXPECT_EQ(play.stop(SIGTERM, 30), 0);
  for (auto& [t, r] : rx) r.take();
  for (const char* topic : {"sa/follower/joint_state"}) {
    SCOPED_TRACE(topic);
    const auto& want = rec.at(topic);
    const auto& got = rx[topic];
    ASSERT_EQ(got.bytes.size(), want.size());
    for (size_t i = 0; i < want.size(); ++i) {
      ASSERT_EQ(got.bytes[i], want[i].data) << i;
      // Never earlier than the recording's spacing divided by the rate. Slack: the player
      // keeps its schedule from its start, so a first sample that went out late on a loaded
      // machine (1 ms and more in CI) shortens the spacing to the next ones by that much.
      const double due = static_cast<double>(want[i].log_time - want[0].log_time) / rate;
      ASSERT_GE(static_cast<double>(got.source_ts[i] - got.source_ts[0]), due - 5e6) << i;
    }
    // ... and not much later: the whole playback takes about duration / rate.
    const double span = static_cast<double>(got.source_ts.back() - got.source_ts.front()) * 1e-9;
    EXPECT_LT(span, static_cast<double>(want.back().log_time - want.front().log_time) * 1e-9 / rate + 0.5);
  }
  EXPECT_EQ(rx["sa/event"].bytes.size(), rec.at("sa/event").size()) << "events are played";
  EXPECT_TRUE(rx["sa/command"].bytes.empty()) << "commands are not replayed unless asked for";
  EXPECT_TRUE(rx["sa/leader/joint_state"].bytes.empty()) << "nor the follower's setpoint";
}

// The replay guard: command topics only on request, and then not where a follower controller runs.
TEST_F(Cli, PlayPlaysCommandTopicsOnlyOnRequestAndNotIntoALiveFollower) {
  const uint32_t domain = test::unique_domain() + 2;
  const std::string play = test::sa_bin() + " recording play " + quote(file_) + " --domain " + std::to_string(domain) +
                           " --wait 1 --quiet";
  auto r = test::run_command(play + " --topics sa/leader/joint_state", 60);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("refusing to play sa/leader/joint_state"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--allow-commands"), std::string::npos) << r.output;

  dds::Participant p(dds::default_domain_config(domain));
  const dds::TopicInfo* info = dds::find_topic("sa/leader/joint_state");
  auto qos = dds::make_qos(info->qos, {});
  dds_qset_history(qos.get(), DDS_HISTORY_KEEP_ALL, 0);
  dds_qset_deadline(qos.get(), DDS_INFINITY);
  Receiver rx;
  rx.reader = dds::Entity(dds_create_reader(p.handle(), p.topic(*info, "sa/leader/joint_state"), qos.get(), nullptr));
  const auto rec = read_topics(file_);
  r = test::run_command(play + " --topics sa/leader/joint_state --allow-commands --rate 4", 120);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  test::wait_for([&] {
    rx.take();
    return rx.bytes.size() >= rec.at("sa/leader/joint_state").size();
  }, 10);
  EXPECT_EQ(rx.bytes.size(), rec.at("sa/leader/joint_state").size()) << "played on request";

  // A follower controller on the domain (it writes the follower's torque command): refused.
  dds::Writer<sa_msg_JointTorque> follower(p, dds::topics::follower_torque_command(), {}, "follower_control");
  r = test::run_command(play + " --topics sa/leader/joint_state --allow-commands", 60);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("a follower controller runs there"), std::string::npos) << r.output;
}

TEST(BenchRecord, JsonSmokeRun) {
  const auto r = test::run_command(test::sa_bin() + " bench record --duration 1.5 --capacity 0.5 --json", 120, false);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto py = test::run_command(
      "echo '" + r.output + "' | " + python3() +
          " -c \"import json, sys; d = json.loads(sys.stdin.read()); "
          "assert d['published'] > 20000, d; assert d['recorded'] <= d['published']; "
          "assert d['messages_per_s'] > 0 and d['mb_per_s'] > 0 and d['capacity_messages_per_s'] > 0, d; "
          "assert d['control_topics'] >= 10 and d['cameras'] == 2, d; print('ok')\"",
      60);
  EXPECT_EQ(py.exit_code, 0) << py.output << "\n" << r.output;
}

}  // namespace
}  // namespace sa::logger_test
