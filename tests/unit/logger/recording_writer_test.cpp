// The recording writer against the project's MCAP reader: exact bytes and times, schemas
// and channels as specified, episode staging (commit copies, discard leaves nothing),
// periodic flushing, queue limits, and recovery after a SIGKILL in and out of episodes.
#include "sa/logger/recording_writer.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <random>
#include <thread>

#include "sa/logger/recording_info.hpp"
#include "sa/logger/recording_recover.hpp"
#include "sa/mcap/reader.hpp"
#include "sa/mcap/recover.hpp"
#include "sa/mcap/writer.hpp"

namespace sa::logger {
namespace {

namespace fs = std::filesystem;

struct TempDir {
  fs::path path;
  TempDir() {
    char tmpl[] = "/tmp/sa-logger-writer-XXXXXX";
    path = mkdtemp(tmpl);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

const char* kIdl = "module sa { module msg { @final struct A { double x; }; @final struct B { uint32 n; }; }; };";

std::vector<std::byte> payload(uint64_t k, size_t n) {
  std::vector<std::byte> b(n);
  for (size_t i = 0; i < n; ++i) b[i] = std::byte(static_cast<uint8_t>(k * 31 + i));
  return b;
}

struct Msg {
  std::string topic;
  uint32_t seq;
  uint64_t log, pub;
  std::vector<std::byte> data;
  bool operator==(const Msg&) const = default;
};

std::vector<Msg> read_all(const fs::path& f) {
  std::vector<Msg> v;
  mcap::Reader r(f);
  r.read_messages({}, [&](const mcap::MessageView& m) {
    v.push_back({m.channel->topic, m.sequence, m.log_time, m.publish_time, {m.data.begin(), m.data.end()}});
    return true;
  });
  return v;
}

bool wait_for(const std::function<bool()>& pred, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return pred();
}

RecordingOptions options(const fs::path& out) {
  RecordingOptions o;
  o.out = out;
  o.schema_text = kIdl;
  o.chunk_size = 64 * 1024;
  o.block_bytes = 256 * 1024;
  o.flush_period_s = 0.05;
  o.block_when_full = true;
  return o;
}

TEST(RecordingWriter, EveryMessageComesBackExactlyWithOneSchemaPerType) {
  TempDir tmp;
  const auto file = tmp.path / "sub" / "run.mcap";  // the directory is created
  RecordingWriter w;
  w.open(options(file));
  const uint16_t a = w.add_stream({"sa/a", "sa::msg::A", {{"qos", "control"}}});
  const uint16_t b = w.add_stream({"sa/b", "sa::msg::B", {{"qos", "event"}}});
  const uint16_t c = w.add_stream({"sa/c", "sa::msg::A", {{"qos", "control"}}});
  const uint16_t unused = w.add_stream({"sa/unused", "sa::msg::B", {}});
  (void)unused;
  std::vector<Msg> sent;
  std::mt19937 rng(4);
  const char* names[] = {"sa/a", "sa/b", "sa/c"};
  for (uint64_t k = 0; k < 6000; ++k) {
    const uint16_t s = static_cast<uint16_t>(k % 3);
    // Mostly small; now and then a message larger than a queue block and than a chunk.
    const size_t n = k == 3000 ? 700 * 1024 : 8 + rng() % 600;
    Msg m{names[s], static_cast<uint32_t>(k * 3 + 1), 1'000'000 * k, 1'000'000 * k + 17, payload(k, n)};
    ASSERT_TRUE(w.write_message(s == 0 ? a : s == 1 ? b : c, m.seq, m.log, m.pub, m.data));
    sent.push_back(std::move(m));
    if (k % 100 == 0) w.handoff();
  }
  w.close({{"received", "6000"}});
  EXPECT_FALSE(fs::exists(staging_path(file)));
  EXPECT_EQ(read_all(file), sent);

  mcap::Reader r(file);
  ASSERT_TRUE(r.has_summary()) << r.summary_problem();
  EXPECT_TRUE(r.verify().ok()) << r.verify().to_string();
  ASSERT_EQ(r.schemas().size(), 2u) << "one schema per IDL type";
  for (const auto& [id, s] : r.schemas()) {
    EXPECT_EQ(s.encoding, "omgidl");
    EXPECT_EQ(std::string(reinterpret_cast<const char*>(s.data.data()), s.data.size()), kIdl);
  }
  ASSERT_EQ(r.channels().size(), 3u) << "channels are created on their first message";
  for (const auto& [id, ch] : r.channels()) {
    EXPECT_EQ(ch.message_encoding, "cdr");
    EXPECT_EQ(r.schemas().at(ch.schema_id).name, ch.topic == "sa/b" ? "sa::msg::B" : "sa::msg::A");
    EXPECT_EQ(ch.metadata.at("qos"), ch.topic == "sa/b" ? "event" : "control");
  }
  EXPECT_EQ(r.statistics()->message_count, 6000u);
  // The final "recording" record: the caller's counts plus what was written per topic.
  bool found = false;
  for (const auto& mi : r.metadata_indexes()) {
    if (mi.name != "recording") continue;
    const auto md = r.read_metadata(mi).metadata;
    EXPECT_EQ(md.at("received"), "6000");
    EXPECT_EQ(md.at("written"), "6000");
    EXPECT_EQ(md.at("written/sa/a"), "2000");
    found = true;
  }
  EXPECT_TRUE(found);
  EXPECT_EQ(w.stats().messages_written, 6000u);
  EXPECT_EQ(w.stats().dropped, 0u);
}

TEST(RecordingWriter, CommittedEpisodesAreCopiedAndDiscardedOnesLeaveNothing) {
  TempDir tmp;
  const auto file = tmp.path / "ep.mcap";
  RecordingWriter w;
  w.open(options(file));
  const uint16_t a = w.add_stream({"sa/a", "sa::msg::A", {}});
  std::vector<Msg> expect;
  uint64_t t = 0;
  auto put = [&](uint16_t s, const char* topic, bool keep) {
    ++t;
    const auto d = payload(t, 40);
    ASSERT_TRUE(w.write_message(s, static_cast<uint32_t>(t), t, t, d));
    if (keep) expect.push_back({topic, static_cast<uint32_t>(t), t, t, d});
  };
  for (int i = 0; i < 100; ++i) put(a, "sa/a", true);                 // outside: kept
  w.begin_episode({{"task", "C"}, {"opened_ns", "101"}});
  uint16_t b = 0;
  for (int i = 0; i < 300; ++i) {
    if (i == 150) b = w.add_stream({"sa/b", "sa::msg::B", {}});      // first seen during the episode
    put(i >= 150 && i % 2 ? b : a, i >= 150 && i % 2 ? "sa/b" : "sa/a", true);
  }
  ASSERT_TRUE(wait_for([&] { w.handoff(); return fs::exists(staging_path(file)); }, 5));
  w.commit_episode({{"index", "0"}, {"outcome", "success"}});
  for (int i = 0; i < 50; ++i) put(a, "sa/a", true);                  // between episodes: kept
  w.begin_episode({{"task", "D"}});
  for (int i = 0; i < 200; ++i) put(i % 2 ? a : b, i % 2 ? "sa/a" : "sa/b", false);
  w.discard_episode();                                                  // leaves nothing
  for (int i = 0; i < 50; ++i) put(b, "sa/b", true);
  w.close();
  EXPECT_FALSE(fs::exists(staging_path(file)));
  EXPECT_EQ(read_all(file), expect);
  const auto stats = w.stats();
  EXPECT_EQ(stats.episodes_committed, 1u);
  EXPECT_EQ(stats.episodes_discarded, 1u);
  EXPECT_EQ(stats.discarded_messages, 200u);

  mcap::Reader r(file);
  const auto eps = read_episodes(r);
  ASSERT_EQ(eps.size(), 1u);
  EXPECT_EQ(eps[0].index, 0u);
  EXPECT_EQ(eps[0].messages, 300u);
  EXPECT_EQ(eps[0].start_ns, 101u) << "log time of the episode's first message";
  EXPECT_EQ(eps[0].end_ns, 400u);
  EXPECT_EQ(eps[0].outcome, "success");
  EXPECT_EQ(eps[0].meta.at("task"), "C");
  // The episode's messages are exactly those with log times in [start_ns, end_ns].
  mcap::ReadOptions ro;
  ro.start_time = eps[0].start_ns;
  ro.end_time = eps[0].end_ns;
  EXPECT_EQ(r.read_messages(ro, [](const mcap::MessageView&) { return true; }), 300u);
}

TEST(RecordingWriter, FlushesWithinTheFlushPeriodSoACopyOfTheOpenFileRecovers) {
  TempDir tmp;
  const auto file = tmp.path / "open.mcap";
  RecordingWriter w;
  auto o = options(file);
  o.chunk_size = 1 << 20;  // nothing fills a chunk: only the timer flushes
  o.flush_period_s = 0.1;
  w.open(o);
  const uint16_t a = w.add_stream({"sa/a", "sa::msg::A", {}});
  for (uint64_t k = 1; k <= 250; ++k) w.write_message(a, static_cast<uint32_t>(k), k, k, payload(k, 100));
  w.handoff();
  ASSERT_TRUE(wait_for([&] { return w.stats().flushed_messages == 250; }, 10)) << w.stats().flushed_messages;
  // What is on disk now, without a footer, is what a crash would leave.
  const auto copy = tmp.path / "copy.mcap";
  fs::copy_file(file, copy);
  const auto rep = mcap::recover(copy, tmp.path / "fixed.mcap");
  EXPECT_EQ(rep.messages, 250u) << rep.stop_reason;
  w.close();
}

TEST(RecordingWriter, DropsAreCountedWhenTheQueueIsFull) {
  TempDir tmp;
  const auto file = tmp.path / "full.mcap";
  RecordingWriter w;
  auto o = options(file);
  o.block_bytes = 128 * 1024;
  o.queue_bytes = 256 * 1024;
  o.block_when_full = false;
  o.compression = mcap::Compression::zstd;
  o.zstd_level = 19;  // slow consumer
  w.open(o);
  const uint16_t a = w.add_stream({"sa/a", "sa::msg::A", {}});
  uint64_t accepted = 0;
  const uint64_t pushed = 4000;
  for (uint64_t k = 1; k <= pushed; ++k) {
    if (w.write_message(a, static_cast<uint32_t>(k), k, k, payload(k, 20000))) ++accepted;
  }
  w.close();
  const auto s = w.stats();
  EXPECT_EQ(s.dropped, pushed - accepted);
  EXPECT_EQ(s.messages_written, accepted);
  EXPECT_EQ(read_all(file).size(), accepted);
}

// Runs `body` in a child process, as the logger would run, and SIGKILLs it once the body
// calls `ready()`. ready() tells the parent and then blocks until the kill, so the body's
// writer is alive when the SIGKILL lands whatever the scheduling: a body that could return
// after signalling would destroy its writer, whose close() commits the open episode and
// removes the staging file, racing the parent's kill (the cause of the flaky "staging file
// missing" failures under load). A child that never gets ready is ended by an alarm, which
// fails the test instead of hanging it.
using Ready = std::function<void()>;

void run_and_kill(const std::function<void(const Ready& ready)>& body) {
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(fds[0]);
    alarm(60);
    const int fd = fds[1];
    try {
      body([fd] {
        const char ok = 1;
        (void)!write(fd, &ok, 1);
        for (;;) pause();
      });
    } catch (...) {
    }
    _exit(3);  // returned or threw without ready(): the parent reads EOF and fails, the child runs no other test
  }
  close(fds[1]);
  char c = 0;
  ASSERT_EQ(read(fds[0], &c, 1), 1) << "child did not get ready";
  kill(child, SIGKILL);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "status " << status;
  close(fds[0]);
}

TEST(RecordingWriter, KilledOutsideAnEpisodeKeepsEveryFlushedMessage) {
  TempDir tmp;
  const auto file = tmp.path / "killed.mcap";
  run_and_kill([&](const Ready& ready) {
    RecordingWriter w;
    w.open(options(file));
    const uint16_t a = w.add_stream({"sa/a", "sa::msg::A", {}});
    for (uint64_t k = 1; k <= 3000; ++k) w.write_message(a, static_cast<uint32_t>(k), k, k, payload(k, 64));
    w.handoff();
    while (w.stats().flushed_messages < 3000) usleep(1000);
    ready();
  });
  const auto out = tmp.path / "fixed.mcap";
  const auto rep = recover_recording(file, out);
  EXPECT_EQ(rep.messages, 3000u);
  EXPECT_FALSE(rep.staging);
  const auto msgs = read_all(out);
  ASSERT_EQ(msgs.size(), 3000u);
  for (size_t i = 0; i < msgs.size(); ++i) ASSERT_EQ(msgs[i].seq, i + 1);
  mcap::Reader r(out);
  EXPECT_TRUE(r.verify().ok());
}

TEST(RecordingWriter, KilledDuringAnEpisodeRecoversItAsACrashedEpisode) {
  TempDir tmp;
  const auto file = tmp.path / "killed_ep.mcap";
  run_and_kill([&](const Ready& ready) {
    RecordingWriter w;
    w.open(options(file));
    const uint16_t a = w.add_stream({"sa/a", "sa::msg::A", {}});
    for (uint64_t k = 1; k <= 1000; ++k) w.write_message(a, static_cast<uint32_t>(k), k, k, payload(k, 64));
    w.begin_episode({{"task", "C"}, {"operator", "alice"}, {"opened_ns", "1001"}});
    const uint16_t b = w.add_stream({"sa/b", "sa::msg::B", {}});
    for (uint64_t k = 1001; k <= 3000; ++k) {
      w.write_message(k % 2 ? a : b, static_cast<uint32_t>(k), k, k, payload(k, 64));
    }
    w.handoff();
    while (w.stats().flushed_messages < 1000 || w.stats().staged_flushed < 2000) usleep(1000);
    ready();
  });
  ASSERT_TRUE(fs::exists(staging_path(file))) << "staging file missing: the episode was closed before the kill";
  const auto out = tmp.path / "fixed.mcap";
  const auto rep = recover_recording(file, out);
  EXPECT_EQ(rep.messages, 3000u);
  EXPECT_EQ(rep.staged_messages, 2000u);
  EXPECT_EQ(rep.dropped_partial, 0u);
  const auto msgs = read_all(out);
  ASSERT_EQ(msgs.size(), 3000u);
  for (size_t i = 0; i < msgs.size(); ++i) ASSERT_EQ(msgs[i].seq, i + 1);
  mcap::Reader r(out);
  EXPECT_TRUE(r.verify().ok());
  const auto eps = read_episodes(r);
  ASSERT_EQ(eps.size(), 1u);
  EXPECT_EQ(eps[0].index, 0u);
  EXPECT_EQ(eps[0].meta.at("end_reason"), "logger_crash");
  EXPECT_EQ(eps[0].meta.at("operator"), "alice");
  EXPECT_EQ(eps[0].messages, 2000u);
  EXPECT_EQ(eps[0].start_ns, 1001u);
  EXPECT_EQ(eps[0].end_ns, 3000u);
  EXPECT_NE(eps[0].health.find("bad"), std::string::npos);
}

TEST(RecordingRecover, InterruptedCommitIsReplacedByTheStagingCopy) {
  // A main file that holds the first part of a commit copy when the logger died, and the
  // staging file of that episode: the recovered file has each message exactly once.
  TempDir tmp;
  const auto main_open = tmp.path / "main_open.mcap";
  const auto staging_open = tmp.path / "staging_open.mcap";
  const auto file = tmp.path / "crashed.mcap";
  {
    mcap::Writer m, s;
    mcap::WriterOptions o;
    o.chunk_size = 4096;
    m.open(main_open, o);
    s.open(staging_open, o);
    const auto sm = m.add_schema("sa::msg::A", "omgidl", std::string_view(kIdl));
    const auto cm = m.add_channel(sm, "sa/a", "cdr");
    s.add_schema(mcap::Schema{sm, "sa::msg::A", "omgidl", {}});
    s.add_channel(mcap::Channel{cm, sm, "sa/a", "cdr", {}});
    s.add_metadata("episode_open", {{"task", "X"}});
    for (uint64_t k = 1; k <= 500; ++k) m.write_message(cm, static_cast<uint32_t>(k), k, k, payload(k, 32));
    for (uint64_t k = 501; k <= 900; ++k) s.write_message(cm, static_cast<uint32_t>(k), k, k, payload(k, 32));
    for (uint64_t k = 501; k <= 700; ++k) m.write_message(cm, static_cast<uint32_t>(k), k, k, payload(k, 32));
    ASSERT_TRUE(m.flush());
    ASSERT_TRUE(s.flush());
    fs::copy_file(main_open, file);
    fs::copy_file(staging_open, staging_path(file));
  }
  const auto out = tmp.path / "fixed.mcap";
  const auto rep = recover_recording(file, out);
  EXPECT_EQ(rep.dropped_partial, 200u);
  EXPECT_EQ(rep.staged_messages, 400u);
  EXPECT_EQ(rep.messages, 900u);
  const auto msgs = read_all(out);
  ASSERT_EQ(msgs.size(), 900u);
  for (size_t i = 0; i < msgs.size(); ++i) {
    ASSERT_EQ(msgs[i].seq, i + 1);
    ASSERT_EQ(msgs[i].data, payload(i + 1, 32));
  }
  // In place, too.
  const auto rep2 = recover_recording(file, file);
  EXPECT_EQ(rep2.messages, 900u);
  mcap::Reader r(file);
  EXPECT_TRUE(r.has_summary());
  EXPECT_EQ(read_episodes(r).size(), 1u);
}

// A recording as the logger writes it: messages outside episodes, episode 0 (600 messages
// on sa/a and sa/b), more outside, episode 1 (400); both committed with health ok.
void write_two_episodes(const fs::path& file, mcap::Compression c) {
  RecordingWriter w;
  auto o = options(file);
  o.compression = c;
  o.chunk_size = 8 * 1024;
  w.open(o);
  const uint16_t a = w.add_stream({"sa/a", "sa::msg::A", {}});
  const uint16_t b = w.add_stream({"sa/b", "sa::msg::B", {}});
  uint64_t t = 0;
  auto put = [&](int n) {
    for (int i = 0; i < n; ++i, ++t) {
      w.write_message(t % 3 ? a : b, static_cast<uint32_t>(t), 1000 + t, t, payload(t, 64));
    }
  };
  put(200);
  w.begin_episode({{"task", "C"}});
  put(600);
  w.commit_episode({{"index", "0"}, {"health", "ok"}, {"health_codes", "ok"}});
  put(200);
  w.begin_episode({{"task", "D"}});
  put(400);
  w.commit_episode({{"index", "1"}, {"health", "ok"}, {"health_codes", "ok"}});
  w.close();
}

// A chunk in the middle of episode 0, and the messages it holds (from the intact file).
struct ChunkInEpisode {
  mcap::ChunkIndex index;
  std::vector<Msg> messages;
  std::map<std::string, uint64_t> per_topic;
  uint64_t first = UINT64_MAX, last = 0;
};

ChunkInEpisode chunk_in_episode_0(const fs::path& file) {
  mcap::Reader r(file);
  const auto eps = read_episodes(r);
  std::vector<mcap::ChunkIndex> inside;
  for (const auto& ci : r.chunk_indexes()) {
    if (ci.message_start_time >= eps.at(0).start_ns && ci.message_end_time <= eps.at(0).end_ns) inside.push_back(ci);
  }
  EXPECT_GE(inside.size(), 3u);
  ChunkInEpisode c;
  c.index = inside.at(inside.size() / 2);
  r.read_messages({}, [&](const mcap::MessageView& m) {
    if (m.chunk_offset != c.index.chunk_start_offset) return true;
    c.messages.push_back({m.channel->topic, m.sequence, m.log_time, m.publish_time, {m.data.begin(), m.data.end()}});
    ++c.per_topic[m.channel->topic];
    c.first = std::min<uint64_t>(c.first, m.log_time);
    c.last = std::max<uint64_t>(c.last, m.log_time);
    return true;
  });
  return c;
}

std::vector<std::byte> file_bytes(const fs::path& p) {
  std::vector<std::byte> b(fs::file_size(p));
  std::FILE* f = std::fopen(p.c_str(), "rb");
  EXPECT_EQ(std::fread(b.data(), 1, b.size(), f), b.size());
  std::fclose(f);
  return b;
}

void put_file(const fs::path& p, const std::vector<std::byte>& b) {
  std::FILE* f = std::fopen(p.c_str(), "wb");
  EXPECT_EQ(std::fwrite(b.data(), 1, b.size(), f), b.size());
  std::fclose(f);
}

TEST(RecordingRecover, ADamagedChunkMakesItsEpisodeBadWithTheLossPerTopicAndSpan) {
  for (mcap::Compression c : {mcap::Compression::none, mcap::Compression::zstd}) {
    SCOPED_TRACE(std::string(mcap::compression_name(c)));
    TempDir tmp;
    const auto file = tmp.path / "rec.mcap";
    write_two_episodes(file, c);
    const auto chunk = chunk_in_episode_0(file);
    ASSERT_FALSE(chunk.messages.empty());
    std::vector<Msg> want;
    for (const auto& m : read_all(file)) {
      if (std::find(chunk.messages.begin(), chunk.messages.end(), m) == chunk.messages.end()) want.push_back(m);
    }
    auto bytes = file_bytes(file);
    bytes[chunk.index.chunk_start_offset + chunk.index.chunk_length / 2] ^= std::byte{0x10};
    const auto damaged = tmp.path / "damaged.mcap";
    put_file(damaged, bytes);

    // info's verification finds it and names the topics whose counts disagree.
    const auto info = summarize_recording(damaged, true);
    ASSERT_FALSE(info.problems.empty());
    EXPECT_NE(info.problems[0].find("@ byte " + std::to_string(chunk.index.chunk_start_offset)), std::string::npos)
        << info.problems[0];
    EXPECT_TRUE(summarize_recording(damaged, false).problems.empty()) << "--fast reads the summary only";

    const auto out = tmp.path / "fixed.mcap";
    const auto rep = recover_recording(damaged, out);
    EXPECT_TRUE(rep.data_lost());
    EXPECT_EQ(rep.main.bad_chunks, 1u);
    EXPECT_EQ(rep.main.lost_messages(), chunk.messages.size());
    EXPECT_EQ(read_all(out), want) << "everything but the damaged chunk, once, in order";
    ASSERT_EQ(rep.episode_losses.size(), 1u);
    EXPECT_EQ(rep.episode_losses[0].index, 0u);
    EXPECT_EQ(rep.episode_losses[0].lost_per_topic, chunk.per_topic);

    mcap::Reader r(out);
    EXPECT_TRUE(r.verify().ok()) << r.verify().to_string();
    const auto eps = read_episodes(r);
    ASSERT_EQ(eps.size(), 2u);
    const uint64_t n = chunk.messages.size();
    std::string per;
    for (const auto& [topic, k] : chunk.per_topic) per += (per.empty() ? "" : ", ") + topic + " " + std::to_string(k);
    EXPECT_EQ(eps[0].health, "bad: recovery lost " + std::to_string(n) + " messages (" + per + ") in log time [" +
                                 std::to_string(chunk.first) + ", " + std::to_string(chunk.last) + "] ns");
    EXPECT_EQ(eps[0].meta.at("health_codes"), "recovery_lost:" + std::to_string(n));
    EXPECT_EQ(eps[0].meta.at("health_recorded"), "ok");
    EXPECT_EQ(eps[0].messages, 600u - n);
    EXPECT_EQ(eps[0].meta.at("messages_recorded"), "600");
    EXPECT_EQ(eps[1].health, "ok") << "episode 1 lost nothing";
    EXPECT_EQ(eps[1].messages, 400u);
  }
}

TEST(RecordingRecover, ARepeatedChunkIsRemovedAndTheEpisodesStayAsRecorded) {
  TempDir tmp;
  const auto file = tmp.path / "rec.mcap";
  write_two_episodes(file, mcap::Compression::zstd);
  const auto original = read_all(file);
  const auto chunk = chunk_in_episode_0(file);
  // The chunk and its message indexes written a second time right after themselves.
  auto bytes = file_bytes(file);
  const auto from = static_cast<std::ptrdiff_t>(chunk.index.chunk_start_offset);
  const auto to = from + static_cast<std::ptrdiff_t>(chunk.index.chunk_length + chunk.index.message_index_length);
  const std::vector<std::byte> copy(bytes.begin() + from, bytes.begin() + to);
  bytes.insert(bytes.begin() + to, copy.begin(), copy.end());
  const auto damaged = tmp.path / "repeated.mcap";
  put_file(damaged, bytes);

  const auto info = summarize_recording(damaged, true);
  bool named = false;
  for (const auto& p : info.problems) named = named || p.find("duplicate chunk @ byte " + std::to_string(to)) == 0;
  EXPECT_TRUE(named) << (info.problems.empty() ? "no problems" : info.problems[0]);

  const auto out = tmp.path / "fixed.mcap";
  const auto rep = recover_recording(damaged, out);
  ASSERT_EQ(rep.main.duplicate_chunks.size(), 1u);
  EXPECT_EQ(rep.main.duplicate_chunks[0].offset, static_cast<uint64_t>(to));
  EXPECT_EQ(rep.main.duplicate_messages, chunk.messages.size());
  EXPECT_FALSE(rep.data_lost()) << rep.main.damage_text();
  EXPECT_TRUE(rep.episode_losses.empty());
  EXPECT_EQ(read_all(out), original) << "each message exactly once";
  mcap::Reader r(out);
  const auto eps = read_episodes(r);
  ASSERT_EQ(eps.size(), 2u);
  EXPECT_EQ(eps[0].health, "ok");
  EXPECT_EQ(eps[0].messages, 600u);
  EXPECT_TRUE(summarize_recording(out, true).problems.empty());
}

TEST(RecordingInfo, SummaryTableAndJsonNameEveryTopicAndEpisode) {
  TempDir tmp;
  const auto file = tmp.path / "info.mcap";
  RecordingWriter w;
  w.open(options(file));
  const uint16_t a = w.add_stream({"sa/follower/joint_state", "sa::msg::A", {{"qos", "control"}}});
  const uint16_t b = w.add_stream({"sa/event", "sa::msg::B", {{"qos", "event"}}});
  for (uint64_t k = 0; k <= 2000; ++k) w.write_message(a, 1, 1'000'000 * k, 0, payload(k, 10));
  w.begin_episode({{"task", "C"}});
  for (uint64_t k = 2001; k <= 3000; ++k) w.write_message(b, 1, 1'000'000 * k, 0, payload(k, 10));
  w.commit_episode({{"index", "0"}, {"outcome", "success"}, {"health", "ok"}});
  w.close({{"received", "3001"}, {"lost", "0"}, {"lost/sa/event", "0"}, {"received/sa/event", "1000"}});
  const auto s = summarize_recording(file);
  ASSERT_TRUE(s.has_summary);
  EXPECT_EQ(s.messages, 3001u);
  EXPECT_NEAR(s.duration_s, 3.0, 1e-9);
  ASSERT_EQ(s.topics.size(), 2u);
  EXPECT_EQ(s.topics[0].topic, "sa/event");
  EXPECT_EQ(s.topics[0].messages, 1000u);
  EXPECT_EQ(s.topics[0].qos, "event");
  ASSERT_TRUE(s.topics[0].lost);
  EXPECT_EQ(*s.topics[0].lost, 0u);
  EXPECT_EQ(s.topics[1].messages, 2001u);
  ASSERT_EQ(s.episodes.size(), 1u);
  EXPECT_EQ(s.episodes[0].outcome, "success");
  EXPECT_EQ(s.episodes[0].messages, 1000u);
  const std::string table = format_table(s);
  EXPECT_NE(table.find("sa/follower/joint_state"), std::string::npos);
  EXPECT_NE(table.find("success"), std::string::npos);
  const std::string json = format_json(s);
  EXPECT_NE(json.find("\"outcome\": \"success\""), std::string::npos);
  EXPECT_NE(json.find("\"messages\": 2001"), std::string::npos);
}

}  // namespace
}  // namespace sa::logger
