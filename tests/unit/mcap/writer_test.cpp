// Writer: round trip through the Reader, statistics against what the test wrote,
// file structure and CRCs checked with an independent walker and zlib, chunk
// self-description, flush durability and error latching.
#include "sa/mcap/writer.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <zlib.h>

#include <algorithm>
#include <map>
#include <set>

#include "mcap_test_support.hpp"
#include "sa/mcap/reader.hpp"
#include "sa/mcap/recover.hpp"

namespace sa::mcap {
namespace {

using test::RawRecord;
using test::TempDir;

std::uint32_t zlib_crc(std::span<const std::byte> b) {
  return static_cast<std::uint32_t>(::crc32_z(0, reinterpret_cast<const Bytef*>(b.data()), b.size()));
}

struct Param {
  Compression compression;
  bool background;
};

std::string param_name(const testing::TestParamInfo<Param>& p) {
  std::string c =
      p.param.compression == Compression::none ? "none" : std::string(compression_name(p.param.compression));
  return c + (p.param.background ? "_background" : "_inline");
}

class WriterRoundTrip : public testing::TestWithParam<Param> {};

TEST_P(WriterRoundTrip, MessagesStatisticsAndStructure) {
  TempDir dir;
  const auto path = dir / "rt.mcap";
  WriterOptions o;
  o.chunk_size = 4096;
  o.compression = GetParam().compression;
  o.background_compression = GetParam().background;
  o.profile = "sa";
  const auto rec = test::write_recording(path, o, 700, 42);

  Reader r(path);
  ASSERT_TRUE(r.has_summary()) << r.summary_problem();
  EXPECT_EQ(r.header().profile, "sa");
  EXPECT_EQ(r.header().library, o.library);

  // Every message comes back, in write order, byte-identical.
  std::vector<test::Written> got;
  const auto n = r.read_messages({}, [&](const MessageView& v) {
    got.push_back(test::Written{v.channel->id, v.sequence, v.log_time, v.publish_time,
                                std::vector<std::byte>(v.data.begin(), v.data.end())});
    return true;
  });
  ASSERT_EQ(n, rec.messages.size());
  ASSERT_EQ(got.size(), rec.messages.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_EQ(got[i].channel, rec.messages[i].channel) << i;
    ASSERT_EQ(got[i].sequence, rec.messages[i].sequence) << i;
    ASSERT_EQ(got[i].log_time, rec.messages[i].log_time) << i;
    ASSERT_EQ(got[i].publish_time, rec.messages[i].publish_time) << i;
    ASSERT_TRUE(got[i].data == rec.messages[i].data) << "payload " << i << " differs";
  }
  // The payload mix really covered the edge cases.
  EXPECT_TRUE(std::any_of(rec.messages.begin(), rec.messages.end(), [](const auto& m) { return m.data.empty(); }));
  EXPECT_TRUE(std::any_of(rec.messages.begin(), rec.messages.end(),
                          [&](const auto& m) { return m.data.size() > o.chunk_size; }));

  // Schemas and channels as registered.
  ASSERT_EQ(r.schemas().size(), rec.schemas.size());
  for (const auto& s : rec.schemas) EXPECT_EQ(r.schemas().at(s.id), s);
  ASSERT_EQ(r.channels().size(), rec.channels.size());
  for (const auto& c : rec.channels) EXPECT_EQ(r.channels().at(c.id), c);

  // Statistics against counts computed here from what was written.
  ASSERT_TRUE(r.statistics().has_value());
  const Statistics& s = *r.statistics();
  EXPECT_EQ(s.message_count, rec.messages.size());
  EXPECT_EQ(s.schema_count, 2u);
  EXPECT_EQ(s.channel_count, 5u);
  EXPECT_EQ(s.attachment_count, 0u);
  EXPECT_EQ(s.metadata_count, 0u);
  EXPECT_EQ(s.chunk_count, r.chunk_indexes().size());
  Timestamp lo = ~Timestamp{0}, hi = 0;
  std::map<std::uint16_t, std::uint64_t> counts;
  for (const auto& c : rec.channels) counts[c.id] = 0;
  for (const auto& m : rec.messages) {
    lo = std::min(lo, m.log_time);
    hi = std::max(hi, m.log_time);
    ++counts[m.channel];
  }
  EXPECT_EQ(s.message_start_time, lo);
  EXPECT_EQ(s.message_end_time, hi);
  EXPECT_EQ(s.channel_message_counts, counts);

  // Chunks close at chunk_size: all but the last reach it; none is far beyond it.
  const auto& cis = r.chunk_indexes();
  ASSERT_GT(cis.size(), 10u);
  std::size_t largest = 0;
  for (const auto& m : rec.messages) largest = std::max(largest, m.data.size());
  for (std::size_t i = 0; i < cis.size(); ++i) {
    EXPECT_EQ(cis[i].compression, compression_name(o.compression));
    if (i + 1 < cis.size()) {
      EXPECT_GE(cis[i].uncompressed_size, o.chunk_size) << i;
    }
    EXPECT_LT(cis[i].uncompressed_size, o.chunk_size + largest + 1024) << i;
    if (o.compression == Compression::none) {
      EXPECT_EQ(cis[i].compressed_size, cis[i].uncompressed_size);
    } else {
      EXPECT_LT(cis[i].compressed_size, cis[i].uncompressed_size);
    }
  }
  const auto report = r.verify();
  EXPECT_EQ(report.to_string(), "ok");
  EXPECT_TRUE(report.data_section_crc_checked && report.summary_crc_checked);

  // Independent structure check of the raw bytes.
  const auto b = test::read_bytes(path);
  ASSERT_GE(b.size(), 16u);
  EXPECT_EQ(std::memcmp(b.data(), kMagic, 8), 0);
  EXPECT_EQ(std::memcmp(b.data() + b.size() - 8, kMagic, 8), 0);
  const auto recs = test::walk(b, 8, b.size() - 8);
  ASSERT_FALSE(recs.empty());
  EXPECT_EQ(recs.front().opcode, 0x01);
  EXPECT_EQ(recs.back().opcode, 0x02);
  EXPECT_EQ(recs.back().offset + 9 + recs.back().content_size, b.size() - 8) << "records must tile the file";
  // Data section: Header, then chunks each followed by >= 1 MessageIndex, then DataEnd.
  std::size_t i = 1;
  std::size_t chunks = 0;
  while (recs[i].opcode == 0x06) {
    EXPECT_EQ(recs[i].offset, cis[chunks].chunk_start_offset);
    ++chunks;
    ++i;
    ASSERT_EQ(recs[i].opcode, 0x07) << "a MessageIndex follows every chunk";
    while (recs[i].opcode == 0x07) ++i;
  }
  EXPECT_EQ(chunks, cis.size());
  // The channel without messages never went into a chunk: its record follows the chunks.
  ASSERT_EQ(recs[i].opcode, 0x04);
  EXPECT_EQ(test::le(b, recs[i].offset + 9, 2), rec.channels.back().id);
  ++i;
  ASSERT_EQ(recs[i].opcode, 0x0F);
  ASSERT_EQ(recs[i].content_size, 4u);
  const std::uint32_t data_crc = static_cast<std::uint32_t>(test::le(b, recs[i].offset + 9, 4));
  EXPECT_EQ(data_crc, zlib_crc(std::span(b).first(recs[i].offset)));
  const std::size_t summary_start = recs[i].offset + 13;
  ++i;
  // Summary grouped by opcode in this order; Channels before Statistics (spec).
  std::vector<std::uint8_t> order;
  for (; recs[i].opcode != 0x02; ++i) {
    if (order.empty() || order.back() != recs[i].opcode) order.push_back(recs[i].opcode);
  }
  EXPECT_EQ(order, (std::vector<std::uint8_t>{0x03, 0x04, 0x0B, 0x08, 0x0E}));
  const std::size_t footer = recs.back().offset;
  EXPECT_EQ(test::le(b, footer + 9, 8), summary_start);
  const std::uint32_t summary_crc = static_cast<std::uint32_t>(test::le(b, footer + 25, 4));
  EXPECT_EQ(summary_crc, zlib_crc(std::span(b).subspan(summary_start, footer + 25 - summary_start)));
}

INSTANTIATE_TEST_SUITE_P(AllCompressions, WriterRoundTrip,
                         testing::Values(Param{Compression::none, false}, Param{Compression::zstd, false},
                                         Param{Compression::lz4, false}, Param{Compression::zstd, true},
                                         Param{Compression::lz4, true}),
                         param_name);

TEST(Writer, EveryChunkDefinesItsSchemasAndChannelsBeforeUse) {
  TempDir dir;
  const auto path = dir / "self.mcap";
  WriterOptions o;
  o.chunk_size = 2048;
  o.compression = Compression::none;  // raw records readable without a decoder
  const auto rec = test::write_recording(path, o, 300, 7);
  std::map<std::uint16_t, std::uint16_t> schema_of;
  for (const auto& c : rec.channels) schema_of[c.id] = c.schema_id;

  const auto b = test::read_bytes(path);
  std::size_t chunks = 0;
  for (const RawRecord& r : test::walk(b, 8, b.size() - 8)) {
    if (r.opcode != 0x06) continue;
    ++chunks;
    // Chunk content: start u64, end u64, usize u64, crc u32, compression string, records u64 + bytes.
    std::size_t p = r.offset + 9 + 28;
    const std::size_t name_len = static_cast<std::size_t>(test::le(b, p, 4));
    ASSERT_EQ(name_len, 0u);
    p += 4;
    const std::size_t records_len = static_cast<std::size_t>(test::le(b, p, 8));
    p += 8;
    std::set<std::uint16_t> schemas_seen, channels_seen;
    for (const RawRecord& in : test::walk(b, p, p + records_len)) {
      const auto id = static_cast<std::uint16_t>(test::le(b, in.offset + 9, 2));
      if (in.opcode == 0x03) schemas_seen.insert(id);
      if (in.opcode == 0x04) {
        const auto sid = static_cast<std::uint16_t>(test::le(b, in.offset + 11, 2));
        EXPECT_TRUE(sid == 0 || schemas_seen.count(sid)) << "Channel " << id << " before its Schema";
        channels_seen.insert(id);
      }
      if (in.opcode == 0x05) {
        EXPECT_TRUE(channels_seen.count(id)) << "Message on channel " << id << " before its Channel in the chunk";
        EXPECT_TRUE(schema_of[id] == 0 || schemas_seen.count(schema_of[id]));
      }
    }
  }
  EXPECT_GT(chunks, 5u);
}

TEST(Writer, FlushPutsTheChunkInTheFileAtOnce) {
  for (bool background : {false, true}) {
    TempDir dir;
    const auto path = dir / "live.mcap";
    WriterOptions o;
    o.chunk_size = 1 << 20;  // never fills here: only flush() writes chunks
    o.background_compression = background;
    Writer w;
    w.open(path, o);
    const auto ch = w.add_channel(0, "/t", "raw");
    const std::vector<std::byte> payload(100, std::byte{7});
    for (std::uint32_t i = 0; i < 50; ++i) ASSERT_TRUE(w.write_message(ch, i, 1000 + i, 1000 + i, payload));
    const auto before = std::filesystem::file_size(path);
    ASSERT_TRUE(w.flush());
    const auto after = std::filesystem::file_size(path);
    EXPECT_GT(after, before + 1000) << "flush() must write the chunk";
    EXPECT_EQ(w.bytes_written(), after);
    // What a SIGKILL now would leave behind: the flushed chunk is recoverable.
    std::filesystem::copy_file(path, dir / "snapshot.mcap");
    for (std::uint32_t i = 50; i < 80; ++i) ASSERT_TRUE(w.write_message(ch, i, 1000 + i, 1000 + i, payload));
    EXPECT_EQ(std::filesystem::file_size(path), after) << "unflushed messages stay in memory";
    const auto rep = recover(dir / "snapshot.mcap", dir / "snapshot_fixed.mcap");
    EXPECT_EQ(rep.messages, 50u);
    EXPECT_EQ(rep.chunks, 1u);
    EXPECT_FALSE(rep.data_end_found);
    w.close();
    Reader r(path);
    EXPECT_EQ(r.statistics()->message_count, 80u);
    EXPECT_EQ(r.statistics()->chunk_count, 2u);
  }
}

TEST(Writer, FullChunksAreWrittenWithoutFlush) {
  TempDir dir;
  const auto path = dir / "auto.mcap";
  WriterOptions o;
  o.chunk_size = 1000;
  Writer w;
  w.open(path, o);
  const auto ch = w.add_channel(0, "/t", "raw");
  const std::vector<std::byte> payload(300, std::byte{1});
  const auto start = w.bytes_written();
  for (std::uint32_t i = 0; i < 3; ++i) ASSERT_TRUE(w.write_message(ch, i, i, i, payload));
  // 3 * (9 + 22 + 300) + channel record >= 1000: the chunk closed by itself.
  EXPECT_GT(w.bytes_written(), start);
  EXPECT_EQ(w.statistics().chunk_count, 1u);
  w.close();
}

TEST(Writer, RejectsUnknownChannelWithoutFailing) {
  TempDir dir;
  Writer w;
  w.open(dir / "x.mcap");
  const auto ch = w.add_channel(0, "/t", "raw");
  const std::vector<std::byte> p(4);
  EXPECT_FALSE(w.write_message(static_cast<std::uint16_t>(ch + 1), 0, 0, 0, p));
  EXPECT_TRUE(w.ok());
  EXPECT_TRUE(w.write_message(ch, 0, 0, 0, p));
  EXPECT_EQ(w.statistics().message_count, 1u);
  w.close();
  EXPECT_FALSE(w.write_message(ch, 0, 0, 0, p)) << "closed writer";
}

TEST(Writer, RegistrationChecks) {
  TempDir dir;
  Writer w;
  EXPECT_THROW(w.add_channel(0, "/t", "raw"), Error) << "not open";
  w.open(dir / "x.mcap");
  EXPECT_THROW(w.add_channel(5, "/t", "cdr"), Error) << "unknown schema";
  const auto s = w.add_schema("a", "omgidl", std::string_view("struct A {};"));
  EXPECT_EQ(s, 1);
  EXPECT_THROW(w.add_schema(Schema{1, "a", "omgidl", {}}), Error) << "same id, different data";
  Schema same{1, "a", "omgidl", {}};
  const std::string_view idl = "struct A {};";
  same.data.assign(test::as_bytes(idl).begin(), test::as_bytes(idl).end());
  EXPECT_NO_THROW(w.add_schema(same)) << "identical re-registration is fine";
  EXPECT_THROW(w.add_schema(Schema{0, "zero", "", {}}), Error);
  Channel c{7, s, "/t", "cdr", {}};
  w.add_channel(c);
  EXPECT_NO_THROW(w.add_channel(c));
  c.topic = "/other";
  EXPECT_THROW(w.add_channel(c), Error);
  EXPECT_EQ(w.add_channel(s, "/next", "cdr"), 8) << "auto ids continue after explicit ones";
  w.close();
}

TEST(Writer, OpenErrorsNameTheFile) {
  Writer w;
  try {
    w.open("/nonexistent_dir_sa_mcap/x.mcap");
    FAIL() << "expected Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent_dir_sa_mcap/x.mcap"), std::string::npos) << e.what();
  }
  if (std::filesystem::exists("/dev/full")) {
    try {
      w.open("/dev/full");
      FAIL() << "expected Error writing to /dev/full";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("/dev/full"), std::string::npos) << e.what();
    }
  }
  TempDir dir;
  WriterOptions bad;
  bad.chunk_size = 0;
  EXPECT_THROW(w.open(dir / "a.mcap", bad), Error);
  bad.chunk_size = 100;
  bad.zstd_level = 0;
  EXPECT_THROW(w.open(dir / "a.mcap", bad), Error);
  EXPECT_FALSE(w.is_open());
}

TEST(Writer, EmptyFileIsValid) {
  TempDir dir;
  {
    Writer w;
    w.open(dir / "e.mcap");
    w.close();
  }
  Reader r(dir / "e.mcap");
  ASSERT_TRUE(r.has_summary()) << r.summary_problem();
  EXPECT_EQ(r.statistics()->message_count, 0u);
  EXPECT_EQ(r.statistics()->message_start_time, 0u);
  EXPECT_TRUE(r.chunk_indexes().empty());
  EXPECT_EQ(r.read_messages({}, [](const MessageView&) { return true; }), 0u);
  const auto rep = r.verify();
  EXPECT_TRUE(rep.ok()) << rep.to_string();
  EXPECT_TRUE(rep.data_section_crc_checked && rep.summary_crc_checked) << "CRCs must be written, not 0";
}

TEST(Writer, AttachmentsAndMetadataRoundTrip) {
  TempDir dir;
  const auto path = dir / "am.mcap";
  Attachment a;
  a.log_time = 5;
  a.create_time = 3;
  a.name = "calibration.yaml";
  a.media_type = "application/yaml";
  a.data.assign(test::as_bytes("k: 1\n").begin(), test::as_bytes("k: 1\n").end());
  {
    Writer w;
    WriterOptions o;
    o.chunk_size = 512;
    w.open(path, o);
    const auto ch = w.add_channel(0, "/t", "raw");
    const std::vector<std::byte> p(200, std::byte{3});
    for (std::uint32_t i = 0; i < 10; ++i) ASSERT_TRUE(w.write_message(ch, i, i, i, p));
    w.add_attachment(a);
    w.add_metadata("run", {{"operator", "op1"}, {"task", "peg_0.05mm"}});
    for (std::uint32_t i = 10; i < 20; ++i) ASSERT_TRUE(w.write_message(ch, i, i, i, p));
    w.add_metadata("empty", {});
    w.close();
  }
  Reader r(path);
  ASSERT_TRUE(r.has_summary()) << r.summary_problem();
  EXPECT_EQ(r.statistics()->attachment_count, 1u);
  EXPECT_EQ(r.statistics()->metadata_count, 2u);
  ASSERT_EQ(r.attachment_indexes().size(), 1u);
  EXPECT_EQ(r.attachment_indexes()[0].name, a.name);
  EXPECT_EQ(r.attachment_indexes()[0].data_size, a.data.size());
  EXPECT_EQ(r.read_attachment(r.attachment_indexes()[0]), a);
  ASSERT_EQ(r.metadata_indexes().size(), 2u);
  const Metadata m = r.read_metadata(r.metadata_indexes()[0]);
  EXPECT_EQ(m.name, "run");
  EXPECT_EQ(m.metadata, (KeyValueMap{{"operator", "op1"}, {"task", "peg_0.05mm"}}));
  EXPECT_EQ(r.read_metadata(r.metadata_indexes()[1]), (Metadata{"empty", {}}));
  EXPECT_EQ(r.read_messages({}, [](const MessageView&) { return true; }), 20u);
  EXPECT_TRUE(r.verify().ok()) << r.verify().to_string();
}

TEST(Writer, IoErrorLatchesAndCloseReports) {
  // A file-size limit makes write(2) fail with EFBIG once the file is 64 KiB.
  TempDir dir;
  const auto path = dir / "limited.mcap";
  struct rlimit old {};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
  auto* old_handler = signal(SIGXFSZ, SIG_IGN);
  struct rlimit lim = old;
  lim.rlim_cur = 64 * 1024;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &lim), 0);
  bool failed = false;
  std::string message;
  {
    Writer w;
    WriterOptions o;
    o.chunk_size = 4096;
    o.compression = Compression::none;
    w.open(path, o);
    const auto ch = w.add_channel(0, "/t", "raw");
    const std::vector<std::byte> p(1000, std::byte{9});
    for (std::uint32_t i = 0; i < 1000 && !failed; ++i) failed = !w.write_message(ch, i, i, i, p);
    EXPECT_FALSE(w.ok());
    message = w.error();
    EXPECT_FALSE(w.write_message(ch, 0, 0, 0, p)) << "error stays latched";
    EXPECT_THROW(w.close(), Error);
  }
  setrlimit(RLIMIT_FSIZE, &old);
  signal(SIGXFSZ, old_handler);
  EXPECT_TRUE(failed);
  EXPECT_NE(message.find(path.string()), std::string::npos) << message;
}

}  // namespace
}  // namespace sa::mcap
