// Reader: CRC failure detection, summary fallback, log-time ordering across
// interleaved chunks, filters, a hand-built unchunked file, and robustness
// against empty, short, garbage and randomly damaged files.
#include "sa/mcap/reader.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "mcap_test_support.hpp"
#include "sa/mcap/writer.hpp"

namespace sa::mcap {
namespace {

using test::TempDir;
using test::Written;

std::vector<Written> read_all(Reader& r, const ReadOptions& o = {}) {
  std::vector<Written> out;
  r.read_messages(o, [&](const MessageView& v) {
    out.push_back(Written{v.channel->id, v.sequence, v.log_time, v.publish_time,
                          std::vector<std::byte>(v.data.begin(), v.data.end())});
    return true;
  });
  return out;
}

bool same(const Written& a, const Written& b) {
  return a.channel == b.channel && a.sequence == b.sequence && a.log_time == b.log_time &&
         a.publish_time == b.publish_time && a.data == b.data;
}

void expect_same(const std::vector<Written>& got, const std::vector<Written>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) ASSERT_TRUE(same(got[i], want[i])) << "message " << i;
}

bool has_failure(const VerifyReport& r, const std::string& what, std::uint64_t offset) {
  return std::any_of(r.failures.begin(), r.failures.end(),
                     [&](const auto& f) { return f.what == what && f.offset == offset; });
}

// ---- CRCs -------------------------------------------------------------------

TEST(Reader, FlippedByteInsideAChunkIsReported) {
  for (Compression c : {Compression::none, Compression::zstd, Compression::lz4}) {
    SCOPED_TRACE(std::string(compression_name(c)));
    TempDir dir;
    const auto path = dir / "c.mcap";
    WriterOptions o;
    o.chunk_size = 4096;
    o.compression = c;
    test::write_recording(path, o, 200, 3, 3000);
    std::uint64_t chunk_at = 0, chunk_len = 0;
    {
      Reader r(path);
      ASSERT_TRUE(r.verify().ok()) << r.verify().to_string();
      ASSERT_GT(r.chunk_indexes().size(), 3u);
      chunk_at = r.chunk_indexes()[2].chunk_start_offset;
      chunk_len = r.chunk_indexes()[2].chunk_length;
    }
    auto b = test::read_bytes(path);
    b[chunk_at + chunk_len - 20] ^= std::byte{0x10};  // inside the (compressed) records
    test::write_bytes(path, b);

    Reader r(path);
    EXPECT_TRUE(r.has_summary()) << "the summary itself is intact";
    const VerifyReport rep = r.verify();
    EXPECT_FALSE(rep.ok());
    EXPECT_TRUE(has_failure(rep, "chunk CRC", chunk_at) || has_failure(rep, "chunk decompression", chunk_at))
        << rep.to_string();
    EXPECT_TRUE(rep.data_section_crc_checked);
    EXPECT_TRUE(std::any_of(rep.failures.begin(), rep.failures.end(), [](const auto& f) {
      return f.what == "data section CRC";
    })) << rep.to_string();
    try {
      read_all(r);
      FAIL() << "reading the damaged chunk must throw";
    } catch (const Error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
      EXPECT_NE(msg.find("@ byte " + std::to_string(chunk_at)), std::string::npos) << msg;
    }
  }
}

TEST(Reader, WithoutCrcCheckADamagedPayloadGoesUnnoticed) {
  // Shows the CRC check is what catches the damage above (uncompressed chunk).
  TempDir dir;
  const auto path = dir / "c.mcap";
  WriterOptions o;
  o.compression = Compression::none;
  const auto rec = test::write_recording(path, o, 50, 4, 100);
  std::uint64_t at = 0;
  {
    Reader r(path);
    at = r.chunk_indexes()[0].chunk_start_offset + r.chunk_indexes()[0].chunk_length - 1;  // last payload byte
  }
  auto b = test::read_bytes(path);
  b[at] ^= std::byte{0x01};
  test::write_bytes(path, b);
  Reader r(path);
  ReadOptions no_check;
  no_check.verify_crc = false;
  const auto got = read_all(r, no_check);
  ASSERT_EQ(got.size(), rec.messages.size());
  EXPECT_NE(got.back().data, rec.messages.back().data);
  EXPECT_THROW(read_all(r), Error);
}

TEST(Reader, DamagedSummaryFallsBackToLinearScan) {
  TempDir dir;
  const auto path = dir / "s.mcap";
  WriterOptions o;
  o.chunk_size = 4096;
  const auto rec = test::write_recording(path, o, 300, 5);
  std::uint64_t summary_start = 0;
  {
    Reader r(path);
    summary_start = r.footer()->summary_start;
  }
  auto b = test::read_bytes(path);
  b[summary_start + 20] ^= std::byte{0x40};
  test::write_bytes(path, b);

  Reader r(path);
  EXPECT_FALSE(r.has_summary());
  EXPECT_NE(r.summary_problem().find("summary CRC mismatch"), std::string::npos) << r.summary_problem();
  const VerifyReport rep = r.verify();
  EXPECT_TRUE(has_failure(rep, "summary CRC", summary_start)) << rep.to_string();
  EXPECT_GT(rep.chunks_checked, 5u);
  expect_same(read_all(r), rec.messages);  // file order works from the data section
  EXPECT_EQ(r.channels().size(), 5u) << "four met in chunks, the unused one after them";
  ReadOptions lt;
  lt.order = ReadOrder::log_time;
  EXPECT_THROW(read_all(r, lt), Error);
}

TEST(Reader, AChunkListedTwiceInTheSummaryIsNotReadTwice) {
  // A summary without a CRC (Footer.summary_crc 0 means "not computed") whose first
  // ChunkIndex record appears twice: reading through it would deliver that chunk twice.
  TempDir dir;
  const auto path = dir / "twice.mcap";
  WriterOptions o;
  o.chunk_size = 4096;
  const auto rec = test::write_recording(path, o, 300, 8);
  auto b = test::read_bytes(path);
  const std::size_t footer_at = b.size() - 8 - 29;
  const std::size_t summary_start = test::le(b, footer_at + 9, 8);
  const auto records = test::walk(b, summary_start, footer_at);
  const auto ci = std::find_if(records.begin(), records.end(), [](const auto& r) { return r.opcode == 0x08; });
  ASSERT_NE(ci, records.end());
  const std::vector<std::byte> copy(b.begin() + static_cast<std::ptrdiff_t>(ci->offset),
                                    b.begin() + static_cast<std::ptrdiff_t>(ci->offset + 9 + ci->content_size));
  b.insert(b.begin() + static_cast<std::ptrdiff_t>(ci->offset), copy.begin(), copy.end());
  const std::size_t new_footer = footer_at + copy.size();
  const std::uint64_t offsets_start = test::le(b, new_footer + 9 + 8, 8) + copy.size();
  for (int i = 0; i < 8; ++i) b[new_footer + 9 + 8 + i] = std::byte(offsets_start >> (8 * i));
  for (int i = 0; i < 4; ++i) b[new_footer + 9 + 16 + i] = std::byte{0};
  test::write_bytes(path, b);

  Reader r(path);
  EXPECT_FALSE(r.has_summary());
  EXPECT_NE(r.summary_problem().find("overlap"), std::string::npos) << r.summary_problem();
  expect_same(read_all(r), rec.messages);  // the data section, once
}

TEST(Reader, DamagedHeaderBreaksTheDataSectionCrc) {
  TempDir dir;
  const auto path = dir / "h.mcap";
  test::write_recording(path, {}, 20, 6);
  auto b = test::read_bytes(path);
  b[8 + 9 + 4 + 4 + 2] ^= std::byte{0x01};  // a character of Header.library (profile is "")
  test::write_bytes(path, b);
  Reader r(path);
  const auto rep = r.verify();
  ASSERT_EQ(rep.failures.size(), 1u) << rep.to_string();
  EXPECT_EQ(rep.failures[0].what, "data section CRC");
}

// ---- ordering and filters -----------------------------------------------------

// Two channels written in bursts that go back in time, so consecutive chunks
// overlap; duplicate timestamps test the tie rule (file order).
std::vector<Written> write_interleaved(const std::filesystem::path& path, Compression c) {
  Writer w;
  WriterOptions o;
  o.chunk_size = 1500;
  o.compression = c;
  w.open(path, o);
  const std::uint16_t a = w.add_channel(0, "/a", "raw");
  const std::uint16_t b = w.add_channel(0, "/b", "raw");
  const std::uint16_t d = w.add_channel(0, "/d", "raw");
  std::mt19937_64 rng(11);
  std::vector<Written> all;
  std::uint32_t seq = 0;
  auto put = [&](std::uint16_t ch, Timestamp t) {
    Written m{ch, ++seq, t, t + 1, test::random_payload(rng, rng() % 120)};
    EXPECT_TRUE(w.write_message(m.channel, m.sequence, m.log_time, m.publish_time, m.data));
    all.push_back(std::move(m));
  };
  for (int k = 0; k < 30; ++k) {
    const Timestamp base = 1'000'000 + static_cast<Timestamp>(k) * 1000;
    for (int i = 0; i < 15; ++i) put(a, base + static_cast<Timestamp>(i) * 10);
    for (int i = 0; i < 15; ++i) put(b, base - 700 + static_cast<Timestamp>(i) * 37);
    put(d, base);                         // same time as the first /a message of the burst
    if (k % 5 == 0) put(d, base - 5000);  // far in the past
  }
  w.close();
  return all;
}

std::vector<Written> log_time_sorted(std::vector<Written> v) {
  std::stable_sort(v.begin(), v.end(), [](const Written& x, const Written& y) { return x.log_time < y.log_time; });
  return v;
}

TEST(Reader, LogTimeOrderAcrossInterleavedChunks) {
  for (Compression c : {Compression::none, Compression::zstd, Compression::lz4}) {
    TempDir dir;
    const auto path = dir / "i.mcap";
    const auto all = write_interleaved(path, c);
    Reader r(path);
    ASSERT_TRUE(r.has_summary());
    const auto& cis = r.chunk_indexes();
    std::size_t overlaps = 0;
    for (std::size_t i = 1; i < cis.size(); ++i) overlaps += cis[i].message_start_time <= cis[i - 1].message_end_time;
    ASSERT_GT(overlaps, 10u) << "the test needs chunks overlapping in time";

    ReadOptions o;
    o.order = ReadOrder::log_time;
    expect_same(read_all(r, o), log_time_sorted(all));
    expect_same(read_all(r), all);  // file order is write order
  }
}

TEST(Reader, TopicAndTimeFiltersInBothOrders) {
  TempDir dir;
  const auto path = dir / "f.mcap";
  const auto all = write_interleaved(path, Compression::zstd);
  Reader r(path);
  const Timestamp t0 = 1'005'000, t1 = 1'012'345;
  std::vector<Written> want;
  for (const auto& m : all) {
    const std::string& topic = r.channels().at(m.channel).topic;
    if ((topic == "/b" || topic == "/d") && m.log_time >= t0 && m.log_time <= t1) want.push_back(m);
  }
  ASSERT_GT(want.size(), 50u);
  ReadOptions o;
  o.topics = {"/b", "/d", "/nonexistent"};
  o.start_time = t0;
  o.end_time = t1;
  expect_same(read_all(r, o), want);
  o.order = ReadOrder::log_time;
  expect_same(read_all(r, o), log_time_sorted(want));
  o.order = ReadOrder::file;
  o.use_summary = false;  // linear scan applies the same filters
  expect_same(read_all(r, o), want);
}

TEST(Reader, CallbackCanStopEarly) {
  TempDir dir;
  const auto path = dir / "e.mcap";
  write_interleaved(path, Compression::lz4);
  Reader r(path);
  for (ReadOrder order : {ReadOrder::file, ReadOrder::log_time}) {
    int calls = 0;
    ReadOptions o;
    o.order = order;
    const auto n = r.read_messages(o, [&](const MessageView&) { return ++calls < 17; });
    EXPECT_EQ(calls, 17);
    EXPECT_EQ(n, 17u);
  }
}

// ---- a file not written by our writer -----------------------------------------

// Builds records by hand from the spec: unchunked Schema/Channel/Message records,
// DataEnd without CRC, a Footer without summary.
struct Raw {
  std::vector<std::byte> b;
  void u8(std::uint8_t v) { b.push_back(std::byte{v}); }
  void le(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) b.push_back(std::byte(v >> (8 * i)));
  }
  void str(std::string_view s) {
    le(s.size(), 4);
    for (char ch : s) b.push_back(std::byte(static_cast<unsigned char>(ch)));
  }
  void record(std::uint8_t op, const Raw& content) {
    u8(op);
    le(content.b.size(), 8);
    b.insert(b.end(), content.b.begin(), content.b.end());
  }
};

TEST(Reader, ReadsAnUnchunkedFileWithoutSummary) {
  Raw f;
  for (unsigned char ch : kMagic) f.u8(ch);
  Raw h;
  h.str("");
  h.str("hand");
  f.record(0x01, h);
  Raw s;
  s.le(1, 2);
  s.str("S");
  s.str("jsonschema");
  s.str("{}");
  f.record(0x03, s);
  Raw c;
  c.le(3, 2);
  c.le(1, 2);
  c.str("/hand");
  c.str("json");
  c.le(0, 4);
  f.record(0x04, c);
  for (std::uint32_t i = 0; i < 3; ++i) {
    Raw m;
    m.le(3, 2);
    m.le(i, 4);
    m.le(100 - i, 8);  // decreasing log time
    m.le(50, 8);
    m.str("xy");  // 6 payload bytes: 02 00 00 00 'x' 'y'
    f.record(0x05, m);
  }
  Raw de;
  de.le(0, 4);
  f.record(0x0F, de);
  Raw ft;
  ft.le(0, 8);
  ft.le(0, 8);
  ft.le(0, 4);
  f.record(0x02, ft);
  for (unsigned char ch : kMagic) f.u8(ch);

  TempDir dir;
  const auto path = dir / "hand.mcap";
  test::write_bytes(path, f.b);
  Reader r(path);
  EXPECT_FALSE(r.has_summary());
  EXPECT_EQ(r.header().library, "hand");
  std::vector<Timestamp> times;
  const auto n = r.read_messages({}, [&](const MessageView& v) {
    EXPECT_EQ(v.channel->topic, "/hand");
    EXPECT_EQ(v.schema->name, "S");
    EXPECT_EQ(v.data.size(), 6u);
    EXPECT_EQ(v.chunk_offset, 0u);
    times.push_back(v.log_time);
    return true;
  });
  EXPECT_EQ(n, 3u);
  EXPECT_EQ(times, (std::vector<Timestamp>{100, 99, 98}));
  const auto rep = r.verify();
  // Only the missing summary is reported: DataEnd has no CRC to check.
  ASSERT_EQ(rep.failures.size(), 1u) << rep.to_string();
  EXPECT_EQ(rep.failures[0].what, "summary");
  EXPECT_FALSE(rep.data_section_crc_checked);
}

// ---- truncated, empty, garbage ------------------------------------------------

TEST(Reader, TruncatedFileNeedsAllowTruncated) {
  TempDir dir;
  const auto path = dir / "t.mcap";
  WriterOptions o;
  o.chunk_size = 4096;
  const auto rec = test::write_recording(path, o, 300, 8);
  std::uint64_t cut = 0;
  std::size_t expected = 0;
  {
    Reader r(path);
    const auto& ci = r.chunk_indexes()[4];
    cut = ci.chunk_start_offset + ci.chunk_length / 2;  // mid-chunk 5
    std::size_t count = 0;                              // messages in the four complete chunks before the cut
    r.read_messages({}, [&](const MessageView& v) {
      if (v.chunk_offset < ci.chunk_start_offset) ++count;
      return true;
    });
    expected = count;
  }
  std::filesystem::resize_file(path, cut);
  Reader r(path);
  EXPECT_FALSE(r.has_summary());
  try {
    read_all(r);
    FAIL() << "expected Error for the truncated record";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
  ReadOptions lenient;
  lenient.allow_truncated = true;
  const auto got = read_all(r, lenient);
  ASSERT_EQ(got.size(), expected);
  for (std::size_t i = 0; i < got.size(); ++i) ASSERT_TRUE(same(got[i], rec.messages[i]));
}

TEST(Reader, EmptyShortAndGarbageFilesThrowError) {
  TempDir dir;
  EXPECT_THROW(Reader(dir / "missing.mcap"), Error);
  EXPECT_THROW(Reader(dir.path()), Error) << "a directory";
  std::mt19937_64 rng(1);
  std::vector<std::vector<std::byte>> cases;
  cases.emplace_back();  // empty
  for (std::size_t n = 1; n <= 8; ++n) {
    cases.emplace_back(reinterpret_cast<const std::byte*>(kMagic), reinterpret_cast<const std::byte*>(kMagic) + n);
  }
  for (int i = 0; i < 20; ++i) cases.push_back(test::random_payload(rng, rng() % 200));
  std::vector<std::byte> magic_garbage(reinterpret_cast<const std::byte*>(kMagic),
                                       reinterpret_cast<const std::byte*>(kMagic) + 8);
  for (int i = 0; i < 50; ++i) magic_garbage.push_back(std::byte(static_cast<std::uint8_t>(rng())));
  cases.push_back(magic_garbage);
  std::vector<std::byte> huge_header(reinterpret_cast<const std::byte*>(kMagic),
                                     reinterpret_cast<const std::byte*>(kMagic) + 8);
  huge_header.push_back(std::byte{0x01});
  for (int i = 0; i < 8; ++i) huge_header.push_back(std::byte{0xFF});  // length 2^64-1
  cases.push_back(huge_header);
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const auto p = dir / ("g" + std::to_string(i));
    test::write_bytes(p, cases[i]);
    EXPECT_THROW(Reader{p}, Error) << "case " << i << " (" << cases[i].size() << " bytes)";
  }
  // A valid file under a wrong magic.
  const auto good = dir / "good.mcap";
  test::write_recording(good, {}, 10, 1);
  auto b = test::read_bytes(good);
  b[4] = std::byte{'X'};
  test::write_bytes(good, b);
  EXPECT_THROW(Reader{good}, Error);
}

TEST(Reader, RandomDamageNeverCrashes) {
  // Every outcome must be success or sa::mcap::Error; anything else fails the test.
  TempDir dir;
  std::mt19937_64 rng(99);
  for (Compression c : {Compression::none, Compression::zstd, Compression::lz4}) {
    const auto src = dir / "src.mcap";
    WriterOptions o;
    o.chunk_size = 700;
    o.compression = c;
    test::write_recording(src, o, 40, 2, 800);
    const auto orig = test::read_bytes(src);
    int opened = 0, detected = 0;
    for (int it = 0; it < 300; ++it) {
      auto b = orig;
      switch (it % 3) {
        case 0:
          for (int k = 0; k < 1 + it % 4; ++k)
            b[rng() % b.size()] ^= std::byte(static_cast<std::uint8_t>(1 + rng() % 255));
          break;
        case 1:
          b.resize(rng() % b.size());
          break;
        case 2:
          b[rng() % b.size()] = std::byte{0xFF};
          for (int k = 0; k < 30; ++k) b.push_back(std::byte(static_cast<std::uint8_t>(rng())));
          break;
      }
      const auto p = dir / ("fuzz" + std::to_string(it) + ".mcap");  // fresh name: no ext4 flush on truncate
      test::write_bytes(p, b);
      struct Remove {
        std::filesystem::path p;
        ~Remove() { std::filesystem::remove(p); }
      } remove_after{p};
      try {
        Reader r(p);
        ++opened;
        // Every byte is covered by a CRC, the structure or the magic.
        if (!r.verify().ok()) ++detected;
        ReadOptions lenient;
        lenient.allow_truncated = true;
        try {
          read_all(r, lenient);
        } catch (const Error&) {
        }
        if (r.has_summary()) {
          ReadOptions lt;
          lt.order = ReadOrder::log_time;
          try {
            read_all(r, lt);
          } catch (const Error&) {
          }
          for (const auto& ai : r.attachment_indexes()) {
            try {
              (void)r.read_attachment(ai);
            } catch (const Error&) {
            }
          }
        }
      } catch (const Error&) {
        ++detected;  // refused at open
      }
    }
    EXPECT_GT(opened, 50);
    EXPECT_EQ(detected, 300) << "every damaged file must be refused or fail verify()";
  }
}

}  // namespace
}  // namespace sa::mcap
