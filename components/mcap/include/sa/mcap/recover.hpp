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
// CRC is skipped and the scan goes on after it; a chunk byte-identical to an earlier
// one is kept once. The DataEnd CRC and the input's summary (when its CRC checks) are
// used to say what was lost. The kept content is written to a new file with a rebuilt
// summary (schema and channel ids are preserved).
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sa/mcap/types.hpp"

namespace sa::mcap {

struct RecoverOptions {
  Compression compression = Compression::zstd;  // of the rewritten chunks
  std::size_t chunk_size = 1024 * 1024;
};

// A complete chunk that was not copied (CRC mismatch, decompression or format error),
// with what the MessageIndex records right after it say it held. Those records sit
// outside the chunk and no CRC covers them: they are the file's claim, used only to
// say what was lost.
struct DroppedChunk {
  std::uint64_t offset = 0;  // of the Chunk record in the input
  std::string reason;        // "chunk CRC mismatch: computed 0x..., record says 0x..."
  Timestamp start_time = 0;  // the chunk header's message time range
  Timestamp end_time = 0;
  std::map<std::uint16_t, std::vector<Timestamp>> index_log_times;  // channel -> log times; empty: no index
};

// A chunk whose record is byte-identical to an earlier one (a file copied over
// itself, a repeated write): its messages were kept once.
struct DuplicateChunk {
  std::uint64_t offset = 0;    // of the repeated Chunk record
  std::uint64_t original = 0;  // of the first copy
  std::uint64_t messages = 0;  // messages not written a second time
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

  std::vector<DroppedChunk> dropped_chunks;  // one per bad chunk
  std::vector<DuplicateChunk> duplicate_chunks;
  std::uint64_t duplicate_messages = 0;                 // sum over duplicate_chunks
  std::map<std::uint16_t, std::string> topics;          // channel id -> topic, every channel seen
  std::map<std::uint16_t, std::uint64_t> channel_messages;  // in the output, per channel
  // The input's own Statistics counts, when its footer and summary CRC check out.
  std::optional<std::map<std::uint16_t, std::uint64_t>> summary_channel_messages;
  std::string summary_problem;  // why the input's summary could not be used ("" if it was)
  bool closed = false;          // the input ends with the closing magic (it was finished, not cut)
  // DataEnd's data section CRC against the input bytes (duplicate chunks and their
  // indexes left out when a plain check fails): nullopt when DataEnd was not reached
  // or carries no CRC.
  std::optional<bool> data_section_crc_ok;
  // The scan stopped at a damaged record of a file that had been finished (not the cut
  // tail a crash leaves): everything after it is lost.
  bool damaged_stop = false;

  // Messages per channel the input's summary counts and the output lacks.
  std::map<std::uint16_t, std::uint64_t> missing_per_channel() const;
  // Messages known to be lost: the input summary's shortfall, or what the dropped
  // chunks' indexes list, whichever is larger (0 does not mean nothing was lost when
  // data_lost() says so: a chunk without an index or a damaged tail has no count).
  std::uint64_t lost_messages() const;
  // True when something the input held is not in the output: a dropped chunk or
  // attachment, a damaged stop, fewer messages than the input's summary counts, or a
  // data section CRC mismatch that duplicates do not explain. The cut tail of a file a
  // crash left unfinished is reported (truncated_bytes) but is not a loss by itself.
  bool data_lost() const;
  // Human-readable lines naming what was lost and what was repaired ("" when clean).
  std::string damage_text() const;
};

// Throws Error if the input cannot be read, does not start with the MCAP magic,
// or the output cannot be written. Any damage after the magic is reported, not
// thrown. `in_path` and `out_path` must differ.
RecoverReport recover(const std::filesystem::path& in_path, const std::filesystem::path& out_path,
                      const RecoverOptions& options = {});

}  // namespace sa::mcap
