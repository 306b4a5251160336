#pragma once
// Little-endian serialization of MCAP records (internal). Builders append to a byte
// vector; Cursor parses a span and throws ParseError on any out-of-bounds read, so
// a malformed record can never read past its content.
#include <cstdint>
#include <cstring>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "sa/mcap/types.hpp"

namespace sa::mcap::detail {

inline constexpr std::size_t kRecordHeaderSize = 9;  // opcode u8 + content length u64
inline constexpr std::size_t kFooterContentSize = 20;
inline constexpr std::size_t kFooterRecordSize = kRecordHeaderSize + kFooterContentSize;
inline constexpr std::size_t kDataEndRecordSize = kRecordHeaderSize + 4;

// CRC-32 (zlib polynomial), continuing from `crc` (0 to start).
std::uint32_t crc32(std::span<const std::byte> data, std::uint32_t crc = 0) noexcept;

struct ParseError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// ---- writing ---------------------------------------------------------------

class Builder {
 public:
  explicit Builder(Bytes& out) noexcept : out_(out) {}

  void u8(std::uint8_t v) { out_.push_back(std::byte{v}); }
  void u16(std::uint16_t v) { put_le(v, 2); }
  void u32(std::uint32_t v) { put_le(v, 4); }
  void u64(std::uint64_t v) { put_le(v, 8); }
  void raw(std::span<const std::byte> b) { out_.insert(out_.end(), b.begin(), b.end()); }
  void raw(std::string_view s) {
    const auto* p = reinterpret_cast<const std::byte*>(s.data());
    out_.insert(out_.end(), p, p + s.size());
  }
  void string(std::string_view s) {
    u32(static_cast<std::uint32_t>(s.size()));
    raw(s);
  }
  void bytes32(std::span<const std::byte> b) {
    u32(static_cast<std::uint32_t>(b.size()));
    raw(b);
  }
  void string_map(const KeyValueMap& m);

  // Starts a record; returns the position to pass to end_record().
  std::size_t begin_record(Opcode op) {
    u8(static_cast<std::uint8_t>(op));
    const std::size_t at = out_.size();
    u64(0);
    return at;
  }
  void end_record(std::size_t at) noexcept { patch_u64(at, out_.size() - at - 8); }
  void patch_u64(std::size_t at, std::uint64_t v) noexcept {
    for (int i = 0; i < 8; ++i) out_[at + static_cast<std::size_t>(i)] = std::byte(v >> (8 * i));
  }
  void patch_u32(std::size_t at, std::uint32_t v) noexcept {
    for (int i = 0; i < 4; ++i) out_[at + static_cast<std::size_t>(i)] = std::byte(v >> (8 * i));
  }
  std::size_t size() const noexcept { return out_.size(); }
  std::span<const std::byte> view(std::size_t from) const noexcept {
    return std::span<const std::byte>(out_).subspan(from);
  }

 private:
  void put_le(std::uint64_t v, int n) {
    std::byte b[8];
    for (int i = 0; i < n; ++i) b[i] = std::byte(v >> (8 * i));
    out_.insert(out_.end(), b, b + n);
  }
  Bytes& out_;
};

void write_header(Builder& b, const Header& h);
void write_footer(Builder& b, const Footer& f);
void write_schema(Builder& b, const Schema& s);
void write_channel(Builder& b, const Channel& c);
void write_message_index(Builder& b, std::uint16_t channel_id, std::span<const MessageIndexEntry> entries);
void write_chunk_index(Builder& b, const ChunkIndex& ci);
void write_attachment(Builder& b, const Attachment& a);
void write_attachment_index(Builder& b, const AttachmentIndex& ai);
void write_statistics(Builder& b, const Statistics& s);
void write_metadata(Builder& b, const Metadata& m);
void write_metadata_index(Builder& b, const MetadataIndex& mi);
void write_summary_offset(Builder& b, const SummaryOffset& so);
void write_data_end(Builder& b, std::uint32_t data_section_crc);

// ---- reading ---------------------------------------------------------------

class Cursor {
 public:
  explicit Cursor(std::span<const std::byte> data) noexcept : data_(data) {}

  std::uint8_t u8() { return static_cast<std::uint8_t>(get_le(1)); }
  std::uint16_t u16() { return static_cast<std::uint16_t>(get_le(2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(get_le(4)); }
  std::uint64_t u64() { return get_le(8); }
  std::span<const std::byte> take(std::uint64_t n) {
    need(n);
    auto s = data_.subspan(pos_, static_cast<std::size_t>(n));
    pos_ += static_cast<std::size_t>(n);
    return s;
  }
  std::string string() {
    auto s = take(u32());
    return std::string(reinterpret_cast<const char*>(s.data()), s.size());
  }
  Bytes bytes32() {
    auto s = take(u32());
    return Bytes(s.begin(), s.end());
  }
  KeyValueMap string_map();
  std::span<const std::byte> rest() noexcept { return take_unchecked(data_.size() - pos_); }
  std::size_t remaining() const noexcept { return data_.size() - pos_; }
  std::size_t position() const noexcept { return pos_; }

 private:
  void need(std::uint64_t n) const {
    if (n > data_.size() - pos_) {
      throw ParseError("field of " + std::to_string(n) + " bytes at content byte " + std::to_string(pos_) +
                       " runs past the record end (" + std::to_string(data_.size()) + " bytes)");
    }
  }
  std::span<const std::byte> take_unchecked(std::size_t n) noexcept {
    auto s = data_.subspan(pos_, n);
    pos_ += n;
    return s;
  }
  std::uint64_t get_le(int n) {
    need(static_cast<std::uint64_t>(n));
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i) {
      v |= static_cast<std::uint64_t>(data_[pos_ + static_cast<std::size_t>(i)]) << (8 * i);
    }
    pos_ += static_cast<std::size_t>(n);
    return v;
  }
  std::span<const std::byte> data_;
  std::size_t pos_ = 0;
};

// Little-endian loads from raw bytes (caller checked the bounds).
inline std::uint64_t load_u64(const std::byte* p) noexcept {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}
inline std::uint32_t load_u32(const std::byte* p) noexcept {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}

// A Message record's content, parsed without copying the payload.
struct MessageRecord {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  Timestamp log_time = 0;
  Timestamp publish_time = 0;
  std::span<const std::byte> data;
};

// A Chunk record's content; `records` points into the parsed span.
struct ChunkRecord {
  Timestamp message_start_time = 0;
  Timestamp message_end_time = 0;
  std::uint64_t uncompressed_size = 0;
  std::uint32_t uncompressed_crc = 0;
  std::string compression;
  std::span<const std::byte> records;
};

// Parsers take a record's content (without opcode and length) and throw ParseError.
// Trailing bytes are allowed (records may gain fields) except where noted.
Header parse_header(std::span<const std::byte> content);
Footer parse_footer(std::span<const std::byte> content);
Schema parse_schema(std::span<const std::byte> content);
Channel parse_channel(std::span<const std::byte> content);
MessageRecord parse_message(std::span<const std::byte> content);
ChunkRecord parse_chunk(std::span<const std::byte> content);
std::uint16_t parse_message_index(std::span<const std::byte> content, std::vector<MessageIndexEntry>& entries);
ChunkIndex parse_chunk_index(std::span<const std::byte> content);
// `crc_ok` is set to whether the attachment's CRC matched (true if it is 0).
Attachment parse_attachment(std::span<const std::byte> content, bool* crc_ok);
AttachmentIndex parse_attachment_index(std::span<const std::byte> content);
Statistics parse_statistics(std::span<const std::byte> content);
Metadata parse_metadata(std::span<const std::byte> content);
MetadataIndex parse_metadata_index(std::span<const std::byte> content);
SummaryOffset parse_summary_offset(std::span<const std::byte> content);
std::uint32_t parse_data_end(std::span<const std::byte> content);

// The chunk's uncompressed records: `chunk.records` itself when uncompressed,
// otherwise `scratch` (resized to uncompressed_size) holding the decompressed bytes.
// Throws ParseError on an unknown compression, a decoder error or a size mismatch.
std::span<const std::byte> chunk_records(const ChunkRecord& chunk, Bytes& scratch);

// One record inside a buffer (file or decompressed chunk records).
struct RecordRef {
  std::uint8_t opcode = 0;
  std::uint64_t offset = 0;  // of the opcode byte within the buffer
  std::span<const std::byte> content;
};

// Outcome of reading the record at `pos`.
enum class RecordStatus { ok, end, truncated_header, truncated_content };
RecordStatus next_record(std::span<const std::byte> buf, std::uint64_t pos, RecordRef& out) noexcept;

std::string opcode_name(std::uint8_t opcode);

// "file @ byte N: what".
std::string where(const std::string& file, std::uint64_t offset, const std::string& what);

}  // namespace sa::mcap::detail
