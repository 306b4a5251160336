#pragma once
// The `sa topic ...` and `sa graph` commands as functions: they print to `out` (results)
// and `err` (progress, warnings, errors) and return the process exit code.
//
// Exit codes:
//   0  success (also after Ctrl-C / --duration for the continuous commands)
//   1  DDS or runtime failure
//   2  usage error (bad --field, bad option value)
//   3  nothing found: no participants on the domain, or an unknown topic (near matches listed)
//   4  timeout: the topic exists but no sample arrived within --timeout
#include <cstddef>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "sa/cdr/format.hpp"

namespace sa::inspector {

enum ExitCode : int { kExitOk = 0, kExitError = 1, kExitUsage = 2, kExitNotFound = 3, kExitTimeout = 4 };

struct CommonOptions {
  uint32_t domain = 42;
  // Longest wait for DDS discovery before answering, s (it ends earlier once the set of
  // participants and endpoints has been stable for a moment).
  double discovery_s = 3.0;
  // DDS Security directory (sa security init): join with its inspector identity; "" = plain.
  std::string security;
};

struct ListOptions : CommonOptions {
  bool verbose = false;  // every endpoint with its QoS and participant
};

struct EchoOptions : CommonOptions {
  std::string topic;
  size_t count = 0;           // stop after this many samples; 0 = until Ctrl-C
  cdr::Format format = cdr::Format::yaml;
  std::vector<std::string> fields;
  cdr::FormatOptions format_options;
  size_t max_hex_bytes = 256;  // payload bytes shown for types not in the IDL (0 = all)
  double timeout_s = 0;        // give up when no sample arrived for this long; 0 = wait forever
};

enum class RateKind { hz, bw, delay };

struct RateOptions : CommonOptions {
  std::string topic;
  RateKind kind = RateKind::hz;
  size_t window = 1000;       // samples in the sliding window
  double interval_s = 1.0;    // between reports
  double duration_s = 0;      // stop after this long; 0 = until Ctrl-C
  double timeout_s = 0;       // fail when no sample arrived within this long; 0 = wait forever
  bool source_timestamp = false;  // delay: DDS source timestamp instead of header.stamp_ns
};

struct GraphOptions : CommonOptions {
  bool watch = false;         // refresh every interval_s until Ctrl-C / duration_s
  bool dot = false;           // Graphviz instead of the table
  bool in_place = true;       // --watch redraws the screen (ANSI) instead of appending
  double interval_s = 1.0;
  double duration_s = 0;
};

int topic_list(const ListOptions& o, std::ostream& out, std::ostream& err);
int topic_echo(const EchoOptions& o, std::ostream& out, std::ostream& err);
int topic_rate(const RateOptions& o, std::ostream& out, std::ostream& err);
int graph(const GraphOptions& o, std::ostream& out, std::ostream& err);

// SIGINT/SIGTERM end the continuous commands cleanly (exit code 0).
void install_stop_handlers();
bool stop_requested();

}  // namespace sa::inspector
