#pragma once
// MCAP record types (specification: mcap.dev, website/docs/spec), shared by the
// writer, the reader and recovery. Plain structs; all times are uint64 nanoseconds
// on whatever epoch the recording uses (SharedAssembly: the deployment clock).
// All offsets and lengths are bytes from the start of the file.
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "sa/common/error.hpp"

namespace sa::mcap {

using Timestamp = std::uint64_t;                         // ns
using KeyValueMap = std::map<std::string, std::string>;  // ordered: deterministic bytes
using Bytes = std::vector<std::byte>;

// Thrown for I/O failures and malformed files. The message names the file and,
// where there is one, the byte offset of the offending record
// ("run.mcap @ byte 1234: chunk CRC mismatch ...").
class Error : public sa::RuntimeError {
 public:
  using sa::RuntimeError::RuntimeError;
};

enum class Compression { none, zstd, lz4 };

// The MCAP spelling of a compression ("", "zstd", "lz4").
std::string_view compression_name(Compression c) noexcept;

// Record opcodes.
enum class Opcode : std::uint8_t {
  header = 0x01,
  footer = 0x02,
  schema = 0x03,
  channel = 0x04,
  message = 0x05,
  chunk = 0x06,
  message_index = 0x07,
  chunk_index = 0x08,
  attachment = 0x09,
  attachment_index = 0x0A,
  statistics = 0x0B,
  metadata = 0x0C,
  metadata_index = 0x0D,
  summary_offset = 0x0E,
  data_end = 0x0F,
};

inline constexpr unsigned char kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

struct Header {
  std::string profile;
  std::string library;

  bool operator==(const Header&) const = default;
};

struct Footer {
  std::uint64_t summary_start = 0;         // 0: no summary section
  std::uint64_t summary_offset_start = 0;  // 0: no summary offset section
  std::uint32_t summary_crc = 0;           // 0: not computed

  bool operator==(const Footer&) const = default;
};

struct Schema {
  std::uint16_t id = 0;  // never 0 for a valid schema
  std::string name;      // e.g. "sa::msg::JointState"
  std::string encoding;  // e.g. "omgidl"
  Bytes data;

  bool operator==(const Schema&) const = default;
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;  // 0: no schema
  std::string topic;
  std::string message_encoding;  // e.g. "cdr"
  KeyValueMap metadata;

  bool operator==(const Channel&) const = default;
};

// One (log_time, offset) entry of a MessageIndex: offset of the Message record
// inside the chunk's uncompressed records.
struct MessageIndexEntry {
  Timestamp log_time = 0;
  std::uint64_t offset = 0;

  bool operator==(const MessageIndexEntry&) const = default;
};

struct ChunkIndex {
  Timestamp message_start_time = 0;
  Timestamp message_end_time = 0;
  std::uint64_t chunk_start_offset = 0;
  std::uint64_t chunk_length = 0;                                // whole record incl. opcode and length
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;  // channel id -> file offset
  std::uint64_t message_index_length = 0;
  std::string compression;
  std::uint64_t compressed_size = 0;
  std::uint64_t uncompressed_size = 0;

  bool operator==(const ChunkIndex&) const = default;
};

struct Attachment {
  Timestamp log_time = 0;
  Timestamp create_time = 0;
  std::string name;
  std::string media_type;
  Bytes data;

  bool operator==(const Attachment&) const = default;
};

struct AttachmentIndex {
  std::uint64_t offset = 0;
  std::uint64_t length = 0;
  Timestamp log_time = 0;
  Timestamp create_time = 0;
  std::uint64_t data_size = 0;
  std::string name;
  std::string media_type;

  bool operator==(const AttachmentIndex&) const = default;
};

struct Metadata {
  std::string name;
  KeyValueMap metadata;

  bool operator==(const Metadata&) const = default;
};

struct MetadataIndex {
  std::uint64_t offset = 0;
  std::uint64_t length = 0;
  std::string name;

  bool operator==(const MetadataIndex&) const = default;
};

struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t attachment_count = 0;
  std::uint32_t metadata_count = 0;
  std::uint32_t chunk_count = 0;
  Timestamp message_start_time = 0;  // 0 if there are no messages
  Timestamp message_end_time = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;

  bool operator==(const Statistics&) const = default;
};

struct SummaryOffset {
  std::uint8_t group_opcode = 0;
  std::uint64_t group_start = 0;
  std::uint64_t group_length = 0;

  bool operator==(const SummaryOffset&) const = default;
};

}  // namespace sa::mcap
