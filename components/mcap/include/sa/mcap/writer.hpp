#pragma once
// Chunked, indexed MCAP writer with crash-safe chunk flushing.
//
// File layout written (see components/mcap/README.md):
//   Magic Header
//   { Chunk(Schema? Channel? Message...)  MessageIndex(one per channel in the chunk) |
//     Attachment | Metadata }...
//   DataEnd(data CRC)
//   Schema... Channel... Statistics ChunkIndex... AttachmentIndex... MetadataIndex...
//   SummaryOffset...  Footer(summary CRC)  Magic
//
// Every chunk repeats the Schema and Channel records of the channels it uses before
// their first message, so each chunk can be decoded alone (recover() relies on it).
// A finished chunk and its message indexes go to the file with one write(2) as
// soon as the chunk is full or flush() is called, so a killed process loses at
// most the chunk being filled (plus, without `sync_chunks`, whatever the kernel
// had not written back when the machine itself went down).
//
// Thread model: one thread calls the Writer. With `background_compression` one
// internal worker thread compresses and writes full chunks while the caller fills
// the next one (double buffer); the caller blocks only if the worker is still busy
// with the previous chunk.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "sa/mcap/types.hpp"

namespace sa::mcap {

struct WriterOptions {
  std::string profile;                   // Header.profile ("" or e.g. "ros2")
  std::string library = "sa::mcap 0.1";  // Header.library
  std::size_t chunk_size = 1024 * 1024;  // uncompressed bytes that close a chunk
  Compression compression = Compression::zstd;
  int zstd_level = 3;                   // 1 (fast) .. 22 (small, slow)
  bool sync_chunks = false;             // fdatasync after each chunk (power-loss safety)
  bool background_compression = false;  // compress + write on a worker thread
};

class Writer {
 public:
  Writer();
  ~Writer();  // closes the file if still open; errors are swallowed (call close())
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Creates/truncates `path` and writes the magic and Header.
  // Throws Error if the file cannot be created or the options are invalid
  // (chunk_size 0, zstd_level outside 1..22), or if already open.
  void open(const std::filesystem::path& path, const WriterOptions& options = {});
  bool is_open() const noexcept;

  // Registers a schema; returns its id (1, 2, ...). Throws Error when closed or
  // after 65535 schemas.
  std::uint16_t add_schema(std::string_view name, std::string_view encoding, std::span<const std::byte> data);
  std::uint16_t add_schema(std::string_view name, std::string_view encoding, std::string_view data);
  // Registers a schema with the id it already has (file copy and recovery).
  // Throws Error for id 0 or an id already registered with different content.
  void add_schema(const Schema& schema);

  // Registers a channel; returns its id (1, 2, ...). schema_id 0 means no schema;
  // any other value must have been returned by add_schema. Throws Error otherwise.
  std::uint16_t add_channel(std::uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
                            const KeyValueMap& metadata = {});
  // Registers a channel with its own id (file copy and recovery); same checks.
  void add_channel(const Channel& channel);

  // Hot path: appends one message to the current chunk and closes the chunk when it
  // reaches chunk_size. Allocation-free once the buffers have grown to a chunk.
  // Returns false if the channel id is unknown (nothing written, not latched) or
  // the writer has failed (I/O error latched; see error()). Never throws.
  bool write_message(std::uint16_t channel_id, std::uint32_t sequence, Timestamp log_time, Timestamp publish_time,
                     std::span<const std::byte> data) noexcept;

  // Closes the current chunk early and writes it (a logger calls this e.g. every
  // second so that a crash loses at most that much). Returns once the chunk is in
  // the file (and synced with sync_chunks). Returns false if the writer has failed.
  bool flush() noexcept;

  // Written outside chunks, between chunks. Throw Error on I/O failure or when closed.
  void add_attachment(const Attachment& attachment);
  void add_metadata(std::string_view name, const KeyValueMap& metadata);

  // Writes the last chunk, DataEnd, summary, summary offsets, footer and magic, and
  // closes the file. Throws Error naming the file if anything failed, including an
  // error latched earlier by write_message()/flush(). No-op when not open.
  void close();

  // True while no I/O error has been latched.
  bool ok() const noexcept;
  // The latched error message ("" when ok()).
  std::string error() const;

  // Counts so far (chunk_count includes chunks handed to the worker).
  Statistics statistics() const;
  // Bytes in the file so far (excluding the chunk being filled). Drains the worker.
  std::uint64_t bytes_written() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sa::mcap
