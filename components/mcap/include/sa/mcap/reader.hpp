#pragma once
// MCAP reader: summary fast path, indexed iteration in file or log-time order,
// CRC verification, and a linear-scan mode for files without a (valid) summary.
//
// The file is memory-mapped read-only for the Reader's lifetime; it must not be
// truncated by someone else meanwhile (reading a file that is still growing is
// fine: the Reader sees the size it had at open()).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "sa/mcap/types.hpp"

namespace sa::mcap {

// One message handed to a read callback. `data` and the pointers are valid only
// during the callback.
struct MessageView {
  const Channel* channel = nullptr;  // never null
  const Schema* schema = nullptr;    // null when the channel has no schema
  std::uint32_t sequence = 0;
  Timestamp log_time = 0;
  Timestamp publish_time = 0;
  std::span<const std::byte> data;
  std::uint64_t chunk_offset = 0;  // file offset of the containing Chunk, 0 if outside chunks
};

enum class ReadOrder {
  file,      // the order records appear in the file
  log_time,  // ascending log_time; ties in file order. Needs the chunk index.
};

struct ReadOptions {
  ReadOrder order = ReadOrder::file;
  std::vector<std::string> topics;                             // empty: all topics
  Timestamp start_time = 0;                                    // inclusive
  Timestamp end_time = std::numeric_limits<Timestamp>::max();  // inclusive
  bool use_summary = true;                                     // false: linear scan even if a summary exists
  bool verify_crc = true;        // check each chunk's CRC before using it (throws on mismatch)
  bool allow_truncated = false;  // linear scan: stop quietly at an incomplete record
};

// Result of Reader::verify(): every CRC and index check, none of which throws.
struct VerifyReport {
  struct Failure {
    std::string what;          // "chunk CRC", "data section CRC", "summary CRC", ...
    std::uint64_t offset = 0;  // file offset of the record concerned
    std::string detail;
  };
  std::vector<Failure> failures;
  std::uint64_t chunks_checked = 0;
  std::uint64_t messages_checked = 0;
  // Messages per channel that a reader can trust: in chunks that decompress and pass
  // their CRC (each byte-identical repeat of a chunk counted once), or outside chunks.
  std::map<std::uint16_t, std::uint64_t> channel_messages;
  std::uint64_t duplicate_chunks = 0;  // chunks byte-identical to an earlier one
  bool summary_crc_checked = false;       // footer had a non-zero summary CRC
  bool data_section_crc_checked = false;  // DataEnd had a non-zero CRC
  bool ok() const noexcept { return failures.empty(); }
  std::string to_string() const;  // one line per failure, or "ok"
};

class Reader {
 public:
  // Maps the file and checks the leading magic and Header; then reads the Footer
  // and summary when present. Throws Error (naming the file and offset) for a
  // missing/short/empty file, wrong magic or a malformed Header. A missing or
  // corrupt summary is not an error: has_summary() is false and summary_problem()
  // says why.
  explicit Reader(const std::filesystem::path& path);
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  const std::filesystem::path& path() const noexcept;
  std::uint64_t file_size() const noexcept;
  const Header& header() const noexcept;

  // True when the footer, summary CRC and summary records were valid.
  bool has_summary() const noexcept;
  const std::string& summary_problem() const noexcept;  // "" when has_summary()
  const std::optional<Footer>& footer() const noexcept;

  // From the summary, extended by any records met during linear scans.
  const std::map<std::uint16_t, Schema>& schemas() const noexcept;
  const std::map<std::uint16_t, Channel>& channels() const noexcept;
  const std::optional<Statistics>& statistics() const noexcept;
  const std::vector<ChunkIndex>& chunk_indexes() const noexcept;  // file order
  const std::vector<AttachmentIndex>& attachment_indexes() const noexcept;
  const std::vector<MetadataIndex>& metadata_indexes() const noexcept;
  const std::vector<SummaryOffset>& summary_offsets() const noexcept;

  // Reads the record an index points at. Throws Error if it is not there or its
  // CRC (attachments) does not match.
  Attachment read_attachment(const AttachmentIndex& index) const;
  Metadata read_metadata(const MetadataIndex& index) const;

  // Calls `on_message` for each selected message; it returns false to stop early.
  // Returns the number of messages delivered. Uses the chunk indexes when the
  // summary has them (and options.use_summary), otherwise scans the data section
  // record by record (file order only: log_time order without an index throws).
  // Throws Error for a malformed record or a chunk CRC mismatch (verify_crc), and
  // in a linear scan for a truncated file unless allow_truncated.
  std::uint64_t read_messages(const ReadOptions& options, const std::function<bool(const MessageView&)>& on_message);

  // Checks the summary CRC, data section CRC, every chunk's CRC and decompression,
  // every attachment CRC, that each message index entry points at a Message of its
  // channel with its log_time, that no chunk repeats an earlier one byte for byte, and
  // the summary's ChunkIndex and Statistics against the data. Reads the whole file.
  VerifyReport verify() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sa::mcap
