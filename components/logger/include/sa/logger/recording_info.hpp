#pragma once
// What a recording holds, for `sa recording info` and the exporter: topics with types,
// QoS and counts, time range, and the episode index (Metadata records named "episode"
// written by the logger), plus the logger's own end-of-recording counts ("recording").
#include <cstdint>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "sa/mcap/reader.hpp"
#include "sa/mcap/types.hpp"

namespace sa::logger {

struct TopicSummary {
  std::string topic;
  std::string type;       // schema name
  std::string qos;        // channel metadata "qos" (the topic's profile)
  uint64_t messages = 0;
  double rate_hz = 0.0;   // messages / recording duration
  std::optional<uint64_t> lost;      // from the logger's "recording" record, when present
  std::optional<uint64_t> received;
  std::optional<uint64_t> readable;  // verified: messages in chunks that pass their CRC
};

struct EpisodeSummary {
  uint32_t index = 0;
  uint64_t start_ns = 0;  // log time of the first / last message of the episode
  uint64_t end_ns = 0;
  double duration_s = 0.0;
  uint64_t messages = 0;
  std::string outcome;    // tag "outcome" ("" if none)
  std::string health;     // "ok" or "bad: ..."
  mcap::KeyValueMap meta; // every key of the Metadata record
};

struct RecordingSummary {
  std::filesystem::path path;
  uint64_t file_size = 0;
  bool has_summary = false;
  std::string summary_problem;  // why there is no usable summary
  std::string library;
  uint64_t messages = 0;
  uint64_t chunks = 0;
  std::set<std::string> compression;
  uint64_t start_ns = 0, end_ns = 0;
  double duration_s = 0.0;
  std::vector<TopicSummary> topics;  // by topic name
  std::vector<EpisodeSummary> episodes;  // by index
  std::optional<mcap::KeyValueMap> recording;  // the logger's "recording" record
  bool staging_present = false;  // an episode staging file next to it (crashed logger)
  bool verified = false;         // the whole file was checked (mcap::Reader::verify)
  std::vector<std::string> problems;  // verification failures: where the data and the summary disagree
};

// Reads the summary (or, without one, scans what is readable and says so); with
// `verify` also reads the whole file and checks every CRC and the summary against the
// data (problems, TopicSummary::readable). Throws mcap::Error if the file is not MCAP.
RecordingSummary summarize_recording(const std::filesystem::path& path, bool verify = false);

// The "episode" Metadata records of an open file, sorted by index.
std::vector<EpisodeSummary> read_episodes(const mcap::Reader& reader);

std::string format_table(const RecordingSummary& s);
std::string format_json(const RecordingSummary& s);


}  // namespace sa::logger
