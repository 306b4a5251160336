#pragma once
// Recovery of a recording after the logger died (SIGKILL, power loss): the main file is
// rebuilt with sa::mcap::recover (every complete chunk, summary rebuilt), and if an
// episode staging file is next to it (the logger died during an episode), that episode's
// completed chunks are merged in as one more episode tagged end_reason=logger_crash with
// health "bad: the logger stopped during the episode". Messages the main file got from a
// commit that was cut short are dropped in favour of the staging copy.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "sa/mcap/recover.hpp"

namespace sa::logger {

struct RecordingRecoverOptions {
  bool merge_staging = true;
  mcap::Compression compression = mcap::Compression::zstd;
};

struct RecordingRecoverReport {
  mcap::RecoverReport main;
  std::optional<mcap::RecoverReport> staging;  // when a staging file was merged
  uint64_t messages = 0;          // messages in the output
  uint64_t staged_messages = 0;   // of which from the staging file
  uint64_t dropped_partial = 0;   // main-file messages of an interrupted commit (also in staging)
  uint64_t episodes = 0;          // episode records in the output
};

// `in` and `out` may be the same path (the file is then replaced). Throws mcap::Error.
RecordingRecoverReport recover_recording(const std::filesystem::path& in, const std::filesystem::path& out,
                                         const RecordingRecoverOptions& options = {});

}  // namespace sa::logger
