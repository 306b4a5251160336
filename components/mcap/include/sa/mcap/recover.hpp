#pragma once
// Recovery of truncated or damaged MCAP files (e.g. the logger was SIGKILLed).
//
// recover() scans the data section record by record from the Header on and keeps
// every complete record it can trust: complete chunks whose decompression and
// CRC check succeed (with the Schema/Channel records inside them), and Schema,
// Channel, Message, Attachment (CRC-valid) and Metadata records outside chunks.
// It stops at the first record that is incomplete (file cut mid-record or
// mid-record-header) or not a data-section record (garbage, opcode 0, or the
// summary when DataEnd is missing); a complete chunk or attachment that fails its
// CRC is skipped and the scan goes on after it. The kept content is written to a
// new file with a rebuilt summary (schema and channel ids are preserved).
#include <cstdint>
#include <filesystem>
#include <string>

#include "sa/mcap/types.hpp"

namespace sa::mcap {

struct RecoverOptions {
  Compression compression = Compression::zstd;  // of the rewritten chunks
  std::size_t chunk_size = 1024 * 1024;
};

struct RecoverReport {
  std::uint64_t messages = 0;     // messages written to the output
  std::uint64_t chunks = 0;       // input chunks kept
  std::uint64_t bad_chunks = 0;   // complete input chunks dropped (CRC/decompression/format)
  std::uint64_t schemas = 0;      // schemas in the output
  std::uint64_t channels = 0;     // channels in the output
  std::uint64_t attachments = 0;  // attachments kept
  std::uint64_t bad_attachments = 0;
  std::uint64_t metadata = 0;  // metadata records kept
  std::uint64_t input_size = 0;
  std::uint64_t valid_end = 0;        // input offset where the scan stopped
  std::uint64_t truncated_bytes = 0;  // input bytes after valid_end; 0 if DataEnd was reached
  bool data_end_found = false;        // the input's data section ended cleanly
  std::string stop_reason;            // why the scan stopped, with the offset
};

// Throws Error if the input cannot be read, does not start with the MCAP magic,
// or the output cannot be written. Any damage after the magic is reported, not
// thrown. `in_path` and `out_path` must differ.
RecoverReport recover(const std::filesystem::path& in_path, const std::filesystem::path& out_path,
                      const RecoverOptions& options = {});

}  // namespace sa::mcap
