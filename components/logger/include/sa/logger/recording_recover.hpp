#pragma once
// Recovery of a recording after the logger died (SIGKILL, power loss) or the file was
// damaged: the main file is rebuilt with sa::mcap::recover (every complete chunk that
// passes its CRC, repeated chunks once, summary rebuilt), and if an episode staging file
// is next to it (the logger died during an episode), that episode's completed chunks are
// merged in as one more episode tagged end_reason=logger_crash with health "bad: the
// logger stopped during the episode". Messages the main file got from a commit that was
// cut short are dropped in favour of the staging copy.
//
// Every recovered episode is recounted: one that lost messages (dropped chunks in its log
// time range, or fewer messages than its record says) gets health "bad: recovery lost N
// messages (topic n, ...) in log time [t0, t1] ns" in front of its recorded verdict, with
// health_codes "recovery_lost:N,...", messages = what is in the file, and the recorded
// values kept as messages_recorded / health_recorded. Never "ok" after a loss.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "sa/mcap/recover.hpp"

namespace sa::logger {

struct RecordingRecoverOptions {
  bool merge_staging = true;
  mcap::Compression compression = mcap::Compression::zstd;
};

// What recovery did to one episode's record.
struct EpisodeLoss {
  uint32_t index = 0;
  uint64_t recorded = 0;   // messages its record says it had
  uint64_t recovered = 0;  // messages in its log-time range in the output
  std::map<std::string, uint64_t> lost_per_topic;          // from the dropped chunks' message indexes
  std::vector<std::pair<uint64_t, uint64_t>> spans_ns;     // log-time spans of the loss
  std::string health_before, health_after;
};

struct RecordingRecoverReport {
  mcap::RecoverReport main;
  std::optional<mcap::RecoverReport> staging;  // when a staging file was merged
  uint64_t messages = 0;          // messages in the output
  uint64_t staged_messages = 0;   // of which from the staging file
  uint64_t dropped_partial = 0;   // main-file messages of an interrupted commit (also in staging)
  uint64_t episodes = 0;          // episode records in the output
  std::vector<EpisodeLoss> episode_losses;  // episodes whose health recovery rewrote

  // Something the input held is not in the output (see mcap::RecoverReport::data_lost),
  // or an episode lost messages.
  bool data_lost() const;
};

// `in` and `out` may be the same path (the file is then replaced). Throws mcap::Error.
RecordingRecoverReport recover_recording(const std::filesystem::path& in, const std::filesystem::path& out,
                                         const RecordingRecoverOptions& options = {});

}  // namespace sa::logger
