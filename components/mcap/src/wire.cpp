#include "wire.hpp"

#include <zlib.h>

#include <algorithm>
#include <limits>

#include "compression.hpp"

namespace sa::mcap::detail {

std::uint32_t crc32(std::span<const std::byte> data, std::uint32_t crc) noexcept {
  // zlib returns the initial value (0) for a null buffer, which an empty span may have.
  if (data.empty()) return crc;
  // zlib's crc32 is the MCAP CRC (IEEE 802.3 polynomial, reflected, inverted).
  return static_cast<std::uint32_t>(::crc32_z(crc, reinterpret_cast<const Bytef*>(data.data()), data.size()));
}

void Builder::string_map(const KeyValueMap& m) {
  const std::size_t at = size();
  u32(0);
  for (const auto& [k, v] : m) {
    string(k);
    string(v);
  }
  patch_u32(at, static_cast<std::uint32_t>(size() - at - 4));
}

void write_header(Builder& b, const Header& h) {
  auto r = b.begin_record(Opcode::header);
  b.string(h.profile);
  b.string(h.library);
  b.end_record(r);
}

void write_footer(Builder& b, const Footer& f) {
  auto r = b.begin_record(Opcode::footer);
  b.u64(f.summary_start);
  b.u64(f.summary_offset_start);
  b.u32(f.summary_crc);
  b.end_record(r);
}

void write_schema(Builder& b, const Schema& s) {
  auto r = b.begin_record(Opcode::schema);
  b.u16(s.id);
  b.string(s.name);
  b.string(s.encoding);
  b.bytes32(s.data);
  b.end_record(r);
}

void write_channel(Builder& b, const Channel& c) {
  auto r = b.begin_record(Opcode::channel);
  b.u16(c.id);
  b.u16(c.schema_id);
  b.string(c.topic);
  b.string(c.message_encoding);
  b.string_map(c.metadata);
  b.end_record(r);
}

void write_message_index(Builder& b, std::uint16_t channel_id, std::span<const MessageIndexEntry> entries) {
  auto r = b.begin_record(Opcode::message_index);
  b.u16(channel_id);
  b.u32(static_cast<std::uint32_t>(entries.size() * 16));
  for (const auto& e : entries) {
    b.u64(e.log_time);
    b.u64(e.offset);
  }
  b.end_record(r);
}

void write_chunk_index(Builder& b, const ChunkIndex& ci) {
  auto r = b.begin_record(Opcode::chunk_index);
  b.u64(ci.message_start_time);
  b.u64(ci.message_end_time);
  b.u64(ci.chunk_start_offset);
  b.u64(ci.chunk_length);
  b.u32(static_cast<std::uint32_t>(ci.message_index_offsets.size() * 10));
  for (const auto& [id, off] : ci.message_index_offsets) {
    b.u16(id);
    b.u64(off);
  }
  b.u64(ci.message_index_length);
  b.string(ci.compression);
  b.u64(ci.compressed_size);
  b.u64(ci.uncompressed_size);
  b.end_record(r);
}

void write_attachment(Builder& b, const Attachment& a) {
  auto r = b.begin_record(Opcode::attachment);
  const std::size_t fields_start = b.size();
  b.u64(a.log_time);
  b.u64(a.create_time);
  b.string(a.name);
  b.string(a.media_type);
  b.u64(a.data.size());
  b.raw(a.data);
  b.u32(crc32(b.view(fields_start)));  // over all preceding fields of the record
  b.end_record(r);
}

void write_attachment_index(Builder& b, const AttachmentIndex& ai) {
  auto r = b.begin_record(Opcode::attachment_index);
  b.u64(ai.offset);
  b.u64(ai.length);
  b.u64(ai.log_time);
  b.u64(ai.create_time);
  b.u64(ai.data_size);
  b.string(ai.name);
  b.string(ai.media_type);
  b.end_record(r);
}

void write_statistics(Builder& b, const Statistics& s) {
  auto r = b.begin_record(Opcode::statistics);
  b.u64(s.message_count);
  b.u16(s.schema_count);
  b.u32(s.channel_count);
  b.u32(s.attachment_count);
  b.u32(s.metadata_count);
  b.u32(s.chunk_count);
  b.u64(s.message_start_time);
  b.u64(s.message_end_time);
  b.u32(static_cast<std::uint32_t>(s.channel_message_counts.size() * 10));
  for (const auto& [id, n] : s.channel_message_counts) {
    b.u16(id);
    b.u64(n);
  }
  b.end_record(r);
}

void write_metadata(Builder& b, const Metadata& m) {
  auto r = b.begin_record(Opcode::metadata);
  b.string(m.name);
  b.string_map(m.metadata);
  b.end_record(r);
}

void write_metadata_index(Builder& b, const MetadataIndex& mi) {
  auto r = b.begin_record(Opcode::metadata_index);
  b.u64(mi.offset);
  b.u64(mi.length);
  b.string(mi.name);
  b.end_record(r);
}

void write_summary_offset(Builder& b, const SummaryOffset& so) {
  auto r = b.begin_record(Opcode::summary_offset);
  b.u8(so.group_opcode);
  b.u64(so.group_start);
  b.u64(so.group_length);
  b.end_record(r);
}

void write_data_end(Builder& b, std::uint32_t data_section_crc) {
  auto r = b.begin_record(Opcode::data_end);
  b.u32(data_section_crc);
  b.end_record(r);
}

// ---- reading ---------------------------------------------------------------

KeyValueMap Cursor::string_map() {
  Cursor m(take(u32()));
  KeyValueMap out;
  while (m.remaining() > 0) {
    std::string k = m.string();
    std::string v = m.string();
    out.insert_or_assign(std::move(k), std::move(v));
  }
  return out;
}

Header parse_header(std::span<const std::byte> content) {
  Cursor c(content);
  Header h;
  h.profile = c.string();
  h.library = c.string();
  return h;
}

Footer parse_footer(std::span<const std::byte> content) {
  // The Footer never gains fields (spec), so its size is exact.
  if (content.size() != kFooterContentSize) {
    throw ParseError("footer content is " + std::to_string(content.size()) + " bytes, expected 20");
  }
  Cursor c(content);
  Footer f;
  f.summary_start = c.u64();
  f.summary_offset_start = c.u64();
  f.summary_crc = c.u32();
  return f;
}

Schema parse_schema(std::span<const std::byte> content) {
  Cursor c(content);
  Schema s;
  s.id = c.u16();
  s.name = c.string();
  s.encoding = c.string();
  s.data = c.bytes32();
  return s;
}

Channel parse_channel(std::span<const std::byte> content) {
  Cursor c(content);
  Channel ch;
  ch.id = c.u16();
  ch.schema_id = c.u16();
  ch.topic = c.string();
  ch.message_encoding = c.string();
  ch.metadata = c.string_map();
  return ch;
}

MessageRecord parse_message(std::span<const std::byte> content) {
  Cursor c(content);
  MessageRecord m;
  m.channel_id = c.u16();
  m.sequence = c.u32();
  m.log_time = c.u64();
  m.publish_time = c.u64();
  m.data = c.rest();
  return m;
}

ChunkRecord parse_chunk(std::span<const std::byte> content) {
  Cursor c(content);
  ChunkRecord ch;
  ch.message_start_time = c.u64();
  ch.message_end_time = c.u64();
  ch.uncompressed_size = c.u64();
  ch.uncompressed_crc = c.u32();
  ch.compression = c.string();
  ch.records = c.take(c.u64());
  return ch;
}

std::uint16_t parse_message_index(std::span<const std::byte> content, std::vector<MessageIndexEntry>& entries) {
  Cursor c(content);
  const std::uint16_t id = c.u16();
  const std::uint32_t n = c.u32();
  if (n % 16 != 0) throw ParseError("message index array length " + std::to_string(n) + " is not a multiple of 16");
  Cursor a(c.take(n));
  entries.clear();
  entries.reserve(n / 16);
  while (a.remaining() > 0) {
    MessageIndexEntry e;
    e.log_time = a.u64();
    e.offset = a.u64();
    entries.push_back(e);
  }
  return id;
}

ChunkIndex parse_chunk_index(std::span<const std::byte> content) {
  Cursor c(content);
  ChunkIndex ci;
  ci.message_start_time = c.u64();
  ci.message_end_time = c.u64();
  ci.chunk_start_offset = c.u64();
  ci.chunk_length = c.u64();
  const std::uint32_t n = c.u32();
  if (n % 10 != 0) throw ParseError("chunk index offset map length " + std::to_string(n) + " is not a multiple of 10");
  Cursor m(c.take(n));
  while (m.remaining() > 0) {
    const std::uint16_t id = m.u16();
    ci.message_index_offsets[id] = m.u64();
  }
  ci.message_index_length = c.u64();
  ci.compression = c.string();
  ci.compressed_size = c.u64();
  ci.uncompressed_size = c.u64();
  return ci;
}

Attachment parse_attachment(std::span<const std::byte> content, bool* crc_ok) {
  Cursor c(content);
  Attachment a;
  a.log_time = c.u64();
  a.create_time = c.u64();
  a.name = c.string();
  a.media_type = c.string();
  auto data = c.take(c.u64());
  a.data.assign(data.begin(), data.end());
  const std::size_t crc_at = c.position();
  const std::uint32_t crc = c.u32();
  if (crc_ok != nullptr) {
    *crc_ok = crc == 0 || crc == crc32(content.first(crc_at));
  }
  return a;
}

AttachmentIndex parse_attachment_index(std::span<const std::byte> content) {
  Cursor c(content);
  AttachmentIndex ai;
  ai.offset = c.u64();
  ai.length = c.u64();
  ai.log_time = c.u64();
  ai.create_time = c.u64();
  ai.data_size = c.u64();
  ai.name = c.string();
  ai.media_type = c.string();
  return ai;
}

Statistics parse_statistics(std::span<const std::byte> content) {
  Cursor c(content);
  Statistics s;
  s.message_count = c.u64();
  s.schema_count = c.u16();
  s.channel_count = c.u32();
  s.attachment_count = c.u32();
  s.metadata_count = c.u32();
  s.chunk_count = c.u32();
  s.message_start_time = c.u64();
  s.message_end_time = c.u64();
  const std::uint32_t n = c.u32();
  if (n % 10 != 0)
    throw ParseError("channel message count map length " + std::to_string(n) + " is not a multiple of 10");
  Cursor m(c.take(n));
  while (m.remaining() > 0) {
    const std::uint16_t id = m.u16();
    s.channel_message_counts[id] = m.u64();
  }
  return s;
}

Metadata parse_metadata(std::span<const std::byte> content) {
  Cursor c(content);
  Metadata m;
  m.name = c.string();
  m.metadata = c.string_map();
  return m;
}

MetadataIndex parse_metadata_index(std::span<const std::byte> content) {
  Cursor c(content);
  MetadataIndex mi;
  mi.offset = c.u64();
  mi.length = c.u64();
  mi.name = c.string();
  return mi;
}

SummaryOffset parse_summary_offset(std::span<const std::byte> content) {
  Cursor c(content);
  SummaryOffset so;
  so.group_opcode = c.u8();
  so.group_start = c.u64();
  so.group_length = c.u64();
  return so;
}

std::uint32_t parse_data_end(std::span<const std::byte> content) {
  Cursor c(content);
  return c.u32();
}

std::span<const std::byte> chunk_records(const ChunkRecord& chunk, Bytes& scratch) {
  // A hostile length must not make us allocate without bound.
  constexpr std::uint64_t kMaxChunk = std::uint64_t{1} << 32;
  if (chunk.uncompressed_size > kMaxChunk) {
    throw ParseError("chunk uncompressed size " + std::to_string(chunk.uncompressed_size) + " exceeds the 4 GiB limit");
  }
  Compression c;
  if (chunk.compression.empty()) {
    c = Compression::none;
  } else if (chunk.compression == "zstd") {
    c = Compression::zstd;
  } else if (chunk.compression == "lz4") {
    c = Compression::lz4;
  } else {
    throw ParseError("unsupported chunk compression \"" + chunk.compression + "\"");
  }
  if (c == Compression::none) {
    if (chunk.records.size() != chunk.uncompressed_size) {
      throw ParseError("uncompressed chunk holds " + std::to_string(chunk.records.size()) + " bytes, its header says " +
                       std::to_string(chunk.uncompressed_size));
    }
    return chunk.records;
  }
  decompress(c, chunk.records, static_cast<std::size_t>(chunk.uncompressed_size), scratch);
  return scratch;
}

RecordStatus next_record(std::span<const std::byte> buf, std::uint64_t pos, RecordRef& out) noexcept {
  if (pos >= buf.size()) return RecordStatus::end;
  if (buf.size() - pos < kRecordHeaderSize) return RecordStatus::truncated_header;
  const std::byte* p = buf.data() + pos;
  const std::uint64_t len = load_u64(p + 1);
  if (len > buf.size() - pos - kRecordHeaderSize) return RecordStatus::truncated_content;
  out.opcode = static_cast<std::uint8_t>(p[0]);
  out.offset = pos;
  out.content = buf.subspan(static_cast<std::size_t>(pos + kRecordHeaderSize), static_cast<std::size_t>(len));
  return RecordStatus::ok;
}

std::string opcode_name(std::uint8_t opcode) {
  switch (opcode) {
    case 0x01:
      return "Header";
    case 0x02:
      return "Footer";
    case 0x03:
      return "Schema";
    case 0x04:
      return "Channel";
    case 0x05:
      return "Message";
    case 0x06:
      return "Chunk";
    case 0x07:
      return "MessageIndex";
    case 0x08:
      return "ChunkIndex";
    case 0x09:
      return "Attachment";
    case 0x0A:
      return "AttachmentIndex";
    case 0x0B:
      return "Statistics";
    case 0x0C:
      return "Metadata";
    case 0x0D:
      return "MetadataIndex";
    case 0x0E:
      return "SummaryOffset";
    case 0x0F:
      return "DataEnd";
    default: {
      static constexpr char kHex[] = "0123456789abcdef";
      std::string s = "opcode 0x";
      s += kHex[opcode >> 4];
      s += kHex[opcode & 0xF];
      return s;
    }
  }
}

std::string where(const std::string& file, std::uint64_t offset, const std::string& what) {
  return file + " @ byte " + std::to_string(offset) + ": " + what;
}

}  // namespace sa::mcap::detail

namespace sa::mcap {

std::string_view compression_name(Compression c) noexcept {
  switch (c) {
    case Compression::zstd:
      return "zstd";
    case Compression::lz4:
      return "lz4";
    case Compression::none:
      break;
  }
  return "";
}

}  // namespace sa::mcap
