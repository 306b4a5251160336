#pragma once
// The logger's DDS side: subscribes to the project's topics, takes every sample as the
// serialized bytes that came off the wire (dds_takecdr), counts received and lost samples
// per topic, drives episodes from trial events and episode commands, judges each
// episode's health, and hands the bytes to a RecordingWriter (MCAP on a background thread).
// Used by the `logger` component, `sa record` and `sa bench record`.
//
// Readers (see components/logger/README.md, "QoS"): the `record` profile's depth (keep last
// 4096) with the reliability of the topic's own profile (a reliable reader would not match
// the best-effort control and stream writers), no deadline; state and event topics are read
// transient-local, so a logger started late still gets the latched task, camera info and
// skill status.
//
// Thread model: one thread calls poll()/finish() (the component's executor thread or the
// tool's loop). poll() only takes samples and enqueues them; compression and file I/O
// happen on the RecordingWriter's thread.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <spdlog/logger.h>

#include "sa/common/time.hpp"
#include "sa/dds/participant.hpp"
#include "sa/dds/qos.hpp"
#include "sa/logger/episode.hpp"
#include "sa/logger/recording_writer.hpp"

namespace sa::logger {

enum class EpisodeMode {
  automatic,  // trial events and episode commands
  commands,   // episode commands only
  off,        // no episodes: everything goes to the file as it comes
};
EpisodeMode episode_mode_from_string(std::string_view s);  // throws ConfigError
std::string_view to_string(EpisodeMode m);

struct RecorderOptions {
  std::string name = "logger";          // command target and event source
  RecordingOptions recording;           // output file, compression, queue
  std::vector<std::string> topics;      // include globs over topic names; empty: every registry topic
  std::vector<std::string> exclude;     // exclude globs
  std::vector<std::string> cameras = {"left", "right"};  // templated topics subscribed up front
  bool discover = true;                 // also subscribe to camera topics seen being published
  EpisodeMode episodes = EpisodeMode::automatic;
  // Nominal rates for the health check, first matching glob wins (Hz; 0 = no check);
  // after these: 1000 Hz for the 1 kHz control topics, 30 Hz for camera images/frame infos.
  std::vector<std::pair<std::string, double>> nominal_rates;
  double rate_fraction = 0.9;           // below this fraction of nominal an episode is bad
  bool lockstep = false;                // deployment clock is simulated (affects publish_time)
  std::map<std::string, dds::QosProfile, std::less<>> qos_overrides;  // deployment QoS overrides
  bool publish_events = true;           // episode_start / episode_health / ... on sa/event
};

struct StreamStats {
  std::string topic;
  std::string type;
  std::string qos;
  uint64_t received = 0;     // samples taken
  uint64_t bytes = 0;        // their serialized size
  uint64_t lost = 0;         // transport loss: max(sequence gaps / image matching, DDS sample_lost)
  uint64_t dropped = 0;      // refused by the logger's own queue
  uint64_t out_of_order = 0;
  double nominal_hz = 0.0;
};

struct RecorderStats {
  uint64_t received = 0, bytes = 0, lost = 0, dropped = 0;
  WriterStats writer;
  uint32_t episodes = 0;        // committed so far (= index of the next one)
  bool episode_open = false;
  double episode_s = 0.0;       // length of the open episode so far (deployment clock)
  std::string last_verdict;     // "episode 2: ok" / "episode 3: bad: ..."
  size_t streams = 0;
};

class Recorder {
 public:
  // Creates the readers and opens the output. Throws ConfigError (options, unknown
  // topic names) or RuntimeError (DDS, file).
  // `log`: where lifecycle lines go (default: the process logger).
  Recorder(dds::Participant& participant, const Clock& clock, RecorderOptions options,
           std::shared_ptr<spdlog::logger> log = nullptr);
  ~Recorder();  // finish() if not done (errors are logged)
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // Deployment time at which recording starts: events and commands stamped more than a
  // second before it are history (transient-local replay) and never open an episode.
  void start(int64_t now_ns);
  // Takes everything available, applies episode events/commands. Never throws.
  void poll() noexcept;
  // Final take, commits an open episode (end_reason=shutdown), closes the file with the
  // "recording" Metadata record. Throws mcap::Error on I/O failure. Idempotent.
  void finish();
  bool finished() const noexcept { return finished_; }

  RecorderStats stats() const;
  std::vector<StreamStats> stream_stats() const;
  // One line for the component status (at most 127 characters).
  std::string status_detail() const;
  const RecorderOptions& options() const { return options_; }

  // Called with a human-readable line when an episode opens, is committed or discarded.
  std::function<void(const std::string&)> on_episode;

 private:
  struct Impl;
  RecorderOptions options_;  // before impl_: Impl refers to it
  std::unique_ptr<Impl> impl_;
  bool finished_ = false;
};

}  // namespace sa::logger
