// recover(): truncation at many byte offsets, garbage at the end, missing footer,
// a damaged chunk in the middle, and a writer process killed with SIGKILL.
// Chunk boundaries are known independently of the library: the test closes every
// chunk with flush() and takes the file size, and the MessageIndex records after
// a chunk have the spec's fixed size (15 + 16 n bytes per channel).
#include "sa/mcap/recover.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <map>
#include <set>

#include "mcap_test_support.hpp"
#include "sa/mcap/reader.hpp"
#include "sa/mcap/writer.hpp"

namespace sa::mcap {
namespace {

using test::TempDir;
using test::Written;

struct Groups {
  std::vector<Written> messages;
  std::vector<std::size_t> count;        // messages per group (= per chunk)
  std::vector<std::uint64_t> chunk_end;  // file offset just past the group's Chunk record
  std::vector<std::uint64_t> after;      // file size after the group's flush()
  std::uint64_t attachment_end = 0;      // file offset past the attachment
  std::size_t attachment_after_group = 0;
  std::uint64_t size = 0;
};

Groups write_groups(const std::filesystem::path& path, Compression c, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Groups g;
  Writer w;
  WriterOptions o;
  o.compression = c;
  o.chunk_size = 1 << 20;  // chunks end only at flush()
  w.open(path, o);
  const auto s = w.add_schema("sa::msg::A", "omgidl", std::string_view("struct A { long x; };"));
  const std::uint16_t ch[3] = {w.add_channel(s, "/a", "cdr"), w.add_channel(s, "/b", "cdr"),
                               w.add_channel(0, "/c", "raw")};
  std::uint32_t seq = 0;
  Timestamp t = 1000;
  for (int k = 0; k < 12; ++k) {
    const std::size_t n = 1 + rng() % 15;
    std::map<std::uint16_t, std::size_t> per_channel;
    for (std::size_t i = 0; i < n; ++i) {
      Written m{ch[rng() % 3], ++seq, t += 1 + rng() % 100, t, test::random_payload(rng, rng() % 200)};
      EXPECT_TRUE(w.write_message(m.channel, m.sequence, m.log_time, m.publish_time, m.data));
      ++per_channel[m.channel];
      g.messages.push_back(std::move(m));
    }
    EXPECT_TRUE(w.flush());
    const std::uint64_t size = std::filesystem::file_size(path);
    std::uint64_t index_bytes = 0;
    for (const auto& [id, count] : per_channel) index_bytes += 9 + 2 + 4 + 16 * count;
    g.count.push_back(n);
    g.after.push_back(size);
    g.chunk_end.push_back(size - index_bytes);
    if (k == 5) {
      Attachment a{t, 0, "notes.txt", "text/plain", test::random_payload(rng, 100)};
      w.add_attachment(a);
      g.attachment_end = std::filesystem::file_size(path);
      g.attachment_after_group = 5;
    }
  }
  w.close();
  g.size = std::filesystem::file_size(path);
  return g;
}

// Messages of the chunks complete within the first `len` bytes.
std::size_t expected_messages(const Groups& g, std::uint64_t len, std::size_t* chunks = nullptr) {
  std::size_t n = 0, k = 0;
  for (std::size_t i = 0; i < g.count.size(); ++i) {
    if (g.chunk_end[i] <= len) {
      n += g.count[i];
      ++k;
    }
  }
  if (chunks != nullptr) *chunks = k;
  return n;
}

void expect_recovered(const std::filesystem::path& out, const std::vector<Written>& want_prefix, std::size_t n) {
  Reader r(out);
  ASSERT_TRUE(r.has_summary()) << r.summary_problem();
  const auto rep = r.verify();
  ASSERT_TRUE(rep.ok()) << rep.to_string();
  std::size_t i = 0;
  r.read_messages({}, [&](const MessageView& v) {
    EXPECT_LT(i, n);
    if (i < n) {
      const Written& w = want_prefix[i];
      EXPECT_TRUE(v.channel->id == w.channel && v.sequence == w.sequence && v.log_time == w.log_time &&
                  std::equal(v.data.begin(), v.data.end(), w.data.begin(), w.data.end()))
          << "message " << i;
    }
    ++i;
    return true;
  });
  EXPECT_EQ(i, n);
}

TEST(Recover, TruncatedAtManyOffsets) {
  for (Compression c : {Compression::zstd, Compression::none, Compression::lz4}) {
    SCOPED_TRACE(std::string(compression_name(c)));
    TempDir dir;
    const auto full = dir / "full.mcap";
    const Groups g = write_groups(full, c, 17);
    const auto bytes = test::read_bytes(full);
    ASSERT_EQ(bytes.size(), g.size);
    const std::uint64_t summary_start = Reader(full).footer()->summary_start;

    std::set<std::uint64_t> cuts;
    for (std::uint64_t L = 0; L < 120; ++L) cuts.insert(L);  // magic and header region
    for (std::size_t k = 0; k < g.count.size(); ++k) {
      for (std::int64_t d = -25; d <= 25; ++d)
        cuts.insert(static_cast<std::uint64_t>(static_cast<std::int64_t>(g.chunk_end[k]) + d));
      for (std::int64_t d = -3; d <= 3; ++d)
        cuts.insert(static_cast<std::uint64_t>(static_cast<std::int64_t>(g.after[k]) + d));
    }
    for (std::uint64_t d = 0; d <= 60; ++d) cuts.insert(g.size - d);  // summary, footer, magic
    for (std::uint64_t L = 0; L < g.size; L += 61) cuts.insert(L);
    cuts.insert(g.attachment_end - 1);
    cuts.insert(g.attachment_end);

    std::size_t checked = 0;
    for (const std::uint64_t L : cuts) {
      if (L > g.size) continue;
      SCOPED_TRACE("cut at " + std::to_string(L) + " of " + std::to_string(g.size));
      // Fresh names: truncating an existing file makes ext4 write it back at close.
      const auto in = dir / ("cut" + std::to_string(L) + ".mcap");
      const auto out = dir / ("fixed" + std::to_string(L) + ".mcap");
      test::write_bytes(in, std::span(bytes).first(L));
      if (L < 8) {
        EXPECT_THROW(recover(in, out), Error);
        std::filesystem::remove(in);
        std::filesystem::remove(out);
        continue;
      }
      std::size_t chunks = 0;
      const std::size_t want = expected_messages(g, L, &chunks);
      const RecoverReport rep = recover(in, out);
      ASSERT_EQ(rep.messages, want) << rep.stop_reason;
      EXPECT_EQ(rep.chunks, chunks);
      EXPECT_EQ(rep.bad_chunks, 0u);
      EXPECT_EQ(rep.attachments, L >= g.attachment_end ? 1u : 0u);
      EXPECT_EQ(rep.input_size, L);
      EXPECT_LE(rep.valid_end, L);
      EXPECT_FALSE(rep.stop_reason.empty());
      // Channels that appear among the kept messages, and their one schema.
      std::set<std::uint16_t> channels;
      for (std::size_t i = 0; i < want; ++i) channels.insert(g.messages[i].channel);
      EXPECT_EQ(rep.channels, channels.size());
      EXPECT_EQ(rep.data_end_found, L >= summary_start) << "DataEnd is the 13 bytes before the summary";
      EXPECT_EQ(rep.truncated_bytes, rep.data_end_found ? 0 : L - rep.valid_end);
      // The cut tail of an unfinished file is what a crash leaves: reported, not a loss.
      EXPECT_FALSE(rep.data_lost()) << rep.damage_text();
      expect_recovered(out, g.messages, want);
      std::filesystem::remove(in);
      std::filesystem::remove(out);
      ++checked;
    }
    EXPECT_GT(checked, 1000u);
    RecordProperty("cuts_" + std::string(c == Compression::none ? "none" : compression_name(c)),
                   static_cast<int>(checked));
  }
}

TEST(Recover, GarbageAfterTheLastCompleteChunk) {
  TempDir dir;
  const auto full = dir / "full.mcap";
  const Groups g = write_groups(full, Compression::zstd, 5);
  const auto bytes = test::read_bytes(full);
  std::mt19937_64 rng(3);
  const std::size_t k = 7;  // keep chunks 0..7
  std::vector<std::vector<std::byte>> tails = {
      test::random_payload(rng, 5000),                   // random bytes
      std::vector<std::byte>(4096, std::byte{0}),        // preallocated zeros
      std::vector<std::byte>(300, std::byte{0xFF}),      // erased flash
      {std::byte{0x06}, std::byte{0x10}, std::byte{0}},  // a chunk opcode with a cut length
  };
  // A complete-looking chunk whose CRC is wrong.
  {
    std::vector<std::byte> fake(bytes.begin() + static_cast<std::ptrdiff_t>(g.after[0]),
                                bytes.begin() + static_cast<std::ptrdiff_t>(g.chunk_end[1]));
    fake[fake.size() - 3] ^= std::byte{0x55};
    tails.push_back(fake);
  }
  for (std::size_t t = 0; t < tails.size(); ++t) {
    SCOPED_TRACE("tail " + std::to_string(t));
    std::vector<std::byte> b(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(g.after[k]));
    b.insert(b.end(), tails[t].begin(), tails[t].end());
    const auto in = dir / "g.mcap";
    test::write_bytes(in, b);
    const auto rep = recover(in, dir / "g_fixed.mcap");
    std::size_t want = 0;
    for (std::size_t i = 0; i <= k; ++i) want += g.count[i];
    EXPECT_EQ(rep.messages, want) << rep.stop_reason;
    EXPECT_EQ(rep.chunks, k + 1);
    EXPECT_FALSE(rep.data_end_found);
    EXPECT_EQ(rep.bad_chunks, t == 4 ? 1u : 0u);
    expect_recovered(dir / "g_fixed.mcap", g.messages, want);
  }
}

TEST(Recover, MissingFooterOrSummaryKeepsEverything) {
  TempDir dir;
  const auto full = dir / "full.mcap";
  const Groups g = write_groups(full, Compression::lz4, 9);
  const auto bytes = test::read_bytes(full);
  std::uint64_t summary_start = 0;
  {
    Reader r(full);
    summary_start = r.footer()->summary_start;
  }
  for (const std::uint64_t L : {g.size - 8, g.size - 8 - 29, summary_start, summary_start + 1}) {
    const auto in = dir / "nf.mcap";
    test::write_bytes(in, std::span(bytes).first(L));
    const auto rep = recover(in, dir / "nf_fixed.mcap");
    EXPECT_TRUE(rep.data_end_found);
    EXPECT_EQ(rep.truncated_bytes, 0u);
    EXPECT_EQ(rep.messages, g.messages.size());
    EXPECT_EQ(rep.attachments, 1u);
    expect_recovered(dir / "nf_fixed.mcap", g.messages, g.messages.size());
  }
}

TEST(Recover, DamagedChunkInTheMiddleIsSkipped) {
  for (Compression c : {Compression::none, Compression::zstd}) {
    TempDir dir;
    const auto full = dir / "full.mcap";
    const Groups g = write_groups(full, c, 21);
    auto bytes = test::read_bytes(full);
    const std::size_t k = 3;
    bytes[g.chunk_end[k] - 2] ^= std::byte{0x01};  // inside chunk 3's records
    const auto in = dir / "d.mcap";
    test::write_bytes(in, bytes);
    const auto rep = recover(in, dir / "d_fixed.mcap");
    EXPECT_EQ(rep.bad_chunks, 1u);
    EXPECT_EQ(rep.chunks, g.count.size() - 1);
    EXPECT_EQ(rep.messages, g.messages.size() - g.count[k]);
    EXPECT_TRUE(rep.data_end_found);
    std::vector<Written> want;
    std::size_t first = 0;
    for (std::size_t i = 0; i < g.count.size(); ++i) {
      if (i != k)
        want.insert(want.end(), g.messages.begin() + static_cast<std::ptrdiff_t>(first),
                    g.messages.begin() + static_cast<std::ptrdiff_t>(first + g.count[i]));
      first += g.count[i];
    }
    expect_recovered(dir / "d_fixed.mcap", want, want.size());
  }
}

// Messages of group k per channel, with their log times, from what the test wrote.
std::map<std::uint16_t, std::vector<Timestamp>> group_times(const Groups& g, std::size_t k) {
  std::size_t first = 0;
  for (std::size_t i = 0; i < k; ++i) first += g.count[i];
  std::map<std::uint16_t, std::vector<Timestamp>> t;
  for (std::size_t i = first; i < first + g.count[k]; ++i) t[g.messages[i].channel].push_back(g.messages[i].log_time);
  return t;
}

TEST(Recover, ChunkWithABadCrcIsDroppedAndWhatItHeldIsReported) {
  TempDir dir;
  const auto full = dir / "full.mcap";
  const Groups g = write_groups(full, Compression::none, 33);
  auto bytes = test::read_bytes(full);
  const std::size_t k = 4;
  const std::uint64_t chunk_at = g.after[k - 1];
  bytes[g.chunk_end[k] - 2] ^= std::byte{0x40};  // a payload byte of the last message: only the CRC notices
  const auto in = dir / "crc.mcap";
  test::write_bytes(in, bytes);
  const auto rep = recover(in, dir / "crc_fixed.mcap");
  ASSERT_EQ(rep.dropped_chunks.size(), 1u);
  const DroppedChunk& d = rep.dropped_chunks[0];
  EXPECT_EQ(d.offset, chunk_at);
  EXPECT_NE(d.reason.find("CRC mismatch"), std::string::npos) << d.reason;
  // What the chunk held, from its MessageIndex records, against what the test wrote.
  const auto want = group_times(g, k);
  std::map<std::uint16_t, std::vector<Timestamp>> got = d.index_log_times;
  for (auto& [id, t] : got) std::sort(t.begin(), t.end());
  EXPECT_EQ(got, want);
  Timestamp lo = ~Timestamp{0}, hi = 0;
  for (const auto& [id, t] : want) {
    lo = std::min(lo, *std::min_element(t.begin(), t.end()));
    hi = std::max(hi, *std::max_element(t.begin(), t.end()));
  }
  EXPECT_EQ(d.start_time, lo);
  EXPECT_EQ(d.end_time, hi);
  // The input's summary is intact: the loss per channel is exact.
  ASSERT_TRUE(rep.summary_channel_messages) << rep.summary_problem;
  std::map<std::uint16_t, std::uint64_t> want_missing;
  for (const auto& [id, t] : want) want_missing[id] = t.size();
  EXPECT_EQ(rep.missing_per_channel(), want_missing);
  EXPECT_EQ(rep.lost_messages(), g.count[k]);
  EXPECT_EQ(rep.data_section_crc_ok, false);
  EXPECT_TRUE(rep.data_lost());
  EXPECT_NE(rep.damage_text().find("dropped the chunk @ byte " + std::to_string(chunk_at)), std::string::npos)
      << rep.damage_text();
  // verify() on the input names the chunk too.
  const auto v = Reader(in).verify();
  EXPECT_NE(v.to_string().find("chunk CRC @ byte " + std::to_string(chunk_at)), std::string::npos) << v.to_string();
}

TEST(Recover, RepeatedChunkIsKeptOnceAndTheRestStillChecksOut) {
  for (Compression c : {Compression::zstd, Compression::none}) {
    SCOPED_TRACE(std::string(compression_name(c)));
    TempDir dir;
    const auto full = dir / "full.mcap";
    const Groups g = write_groups(full, c, 41);
    const auto bytes = test::read_bytes(full);
    // Chunk 2 and its message indexes written twice in a row.
    const std::size_t k = 2;
    std::vector<std::byte> b(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(g.after[k]));
    b.insert(b.end(), bytes.begin() + static_cast<std::ptrdiff_t>(g.after[k - 1]),
             bytes.begin() + static_cast<std::ptrdiff_t>(g.after[k]));
    b.insert(b.end(), bytes.begin() + static_cast<std::ptrdiff_t>(g.after[k]), bytes.end());
    const auto in = dir / "dup.mcap";
    test::write_bytes(in, b);
    const auto v = Reader(in).verify();
    EXPECT_EQ(v.duplicate_chunks, 1u);
    EXPECT_NE(v.to_string().find("duplicate chunk @ byte " + std::to_string(g.after[k])), std::string::npos)
        << v.to_string();

    const auto rep = recover(in, dir / "dup_fixed.mcap");
    ASSERT_EQ(rep.duplicate_chunks.size(), 1u);
    EXPECT_EQ(rep.duplicate_chunks[0].offset, g.after[k]);
    EXPECT_EQ(rep.duplicate_chunks[0].original, g.after[k - 1]);
    EXPECT_EQ(rep.duplicate_messages, g.count[k]);
    EXPECT_EQ(rep.messages, g.messages.size());
    EXPECT_TRUE(rep.dropped_chunks.empty());
    // Without the repeat the bytes are the original ones: the DataEnd CRC still matches.
    EXPECT_EQ(rep.data_section_crc_ok, true);
    EXPECT_FALSE(rep.data_lost()) << rep.damage_text();
    EXPECT_NE(rep.damage_text().find("removed the duplicate chunk"), std::string::npos) << rep.damage_text();
    expect_recovered(dir / "dup_fixed.mcap", g.messages, g.messages.size());
  }
}

TEST(Recover, DamageInAFinishedFileIsALossNotACrashTail) {
  TempDir dir;
  const auto full = dir / "full.mcap";
  const Groups g = write_groups(full, Compression::zstd, 12);
  auto bytes = test::read_bytes(full);
  // Chunk 6's length field made huge: the scan cannot go past it.
  const std::size_t k = 6;
  const std::uint64_t at = k - 1 == g.attachment_after_group ? g.attachment_end : g.after[k - 1];
  ASSERT_EQ(bytes[at], std::byte{0x06}) << "a Chunk record starts here";
  bytes[at + 8] = std::byte{0x7f};
  const auto in = dir / "len.mcap";
  test::write_bytes(in, bytes);
  const auto rep = recover(in, dir / "len_fixed.mcap");
  EXPECT_TRUE(rep.closed);
  EXPECT_FALSE(rep.data_end_found);
  EXPECT_TRUE(rep.damaged_stop);
  EXPECT_TRUE(rep.data_lost());
  std::size_t after = 0;
  for (std::size_t i = k; i < g.count.size(); ++i) after += g.count[i];
  EXPECT_EQ(rep.lost_messages(), after);
  EXPECT_EQ(rep.messages, g.messages.size() - after);
}

TEST(Recover, RefusesNonMcapInputAndInPlaceOutput) {
  TempDir dir;
  test::write_bytes(dir / "empty", {});
  EXPECT_THROW(recover(dir / "empty", dir / "o.mcap"), Error);
  EXPECT_THROW(recover(dir / "missing", dir / "o.mcap"), Error);
  const std::string text = "hello, this is not an mcap file";
  test::write_bytes(dir / "text", test::as_bytes(text));
  EXPECT_THROW(recover(dir / "text", dir / "o.mcap"), Error);
  test::write_recording(dir / "ok.mcap", {}, 5, 1);
  EXPECT_THROW(recover(dir / "ok.mcap", dir / "ok.mcap"), Error);
  // Magic only: no header; the output is an empty but valid file.
  test::write_bytes(dir / "magic", std::span(reinterpret_cast<const std::byte*>(kMagic), 8));
  const auto rep = recover(dir / "magic", dir / "o.mcap");
  EXPECT_EQ(rep.messages, 0u);
  EXPECT_NE(rep.stop_reason.find("Header"), std::string::npos) << rep.stop_reason;
  EXPECT_TRUE(Reader(dir / "o.mcap").verify().ok());
}

TEST(Recover, WriterKilledWithSigkillLosesAtMostTheOpenChunk) {
  for (bool background : {false, true}) {
    SCOPED_TRACE(background ? "background" : "inline");
    TempDir dir;
    const auto path = dir / "killed.mcap";
    int fds[2];
    ASSERT_EQ(pipe(fds), 0);
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      // Child: a logger that flushes every 25 messages and reports the count.
      close(fds[0]);
      Writer w;
      WriterOptions o;
      o.chunk_size = 3000;
      o.background_compression = background;
      w.open(path, o);
      const auto ch = w.add_channel(0, "/t", "raw");
      std::vector<std::byte> payload(64, std::byte{5});
      for (std::uint32_t i = 1;; ++i) {
        if (!w.write_message(ch, i, i, i, payload)) _exit(2);
        if (i % 25 == 0) {
          if (!w.flush()) _exit(3);
          if (write(fds[1], &i, sizeof i) != static_cast<ssize_t>(sizeof i)) _exit(4);
        }
      }
    }
    close(fds[1]);
    std::uint32_t flushed = 0;
    while (flushed < 2000) {
      std::uint32_t v = 0;
      ASSERT_EQ(read(fds[0], &v, sizeof v), static_cast<ssize_t>(sizeof v)) << "child died early";
      flushed = v;
    }
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    close(fds[0]);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);

    const auto rep = recover(path, dir / "fixed.mcap");
    EXPECT_GE(rep.messages, flushed) << rep.stop_reason;
    EXPECT_FALSE(rep.data_end_found);
    Reader r(dir / "fixed.mcap");
    ASSERT_TRUE(r.verify().ok()) << r.verify().to_string();
    // Sequence numbers 1..n without gaps: nothing in the middle was lost.
    std::uint32_t expect_seq = 1;
    r.read_messages({}, [&](const MessageView& v) {
      EXPECT_EQ(v.sequence, expect_seq);
      ++expect_seq;
      return true;
    });
    EXPECT_EQ(expect_seq - 1, rep.messages);
  }
}

}  // namespace
}  // namespace sa::mcap
