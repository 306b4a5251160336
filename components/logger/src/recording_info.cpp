#include "metadata_value.hpp"
#include "sa/logger/recording_info.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "sa/logger/recording_writer.hpp"

namespace sa::logger {
namespace {

std::string get(const mcap::KeyValueMap& m, const std::string& k) {
  auto it = m.find(k);
  return it == m.end() ? std::string() : it->second;
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof(b), f, v);
  return b;
}

std::string human_bytes(uint64_t b) {
  const double x = static_cast<double>(b);
  if (x >= 1e9) return fmt("%.2f GB", x / 1e9);
  if (x >= 1e6) return fmt("%.1f MB", x / 1e6);
  if (x >= 1e3) return fmt("%.1f kB", x / 1e3);
  return std::to_string(b) + " B";
}

}  // namespace

std::vector<EpisodeSummary> read_episodes(const mcap::Reader& reader) {
  std::vector<EpisodeSummary> out;
  for (const auto& mi : reader.metadata_indexes()) {
    if (mi.name != "episode") continue;
    const mcap::Metadata md = reader.read_metadata(mi);
    EpisodeSummary e;
    e.meta = md.metadata;
    e.index = static_cast<uint32_t>(metadata_u64(e.meta, "index"));
    e.start_ns = metadata_u64(e.meta, "start_ns");
    e.end_ns = metadata_u64(e.meta, "end_ns");
    e.messages = metadata_u64(e.meta, "messages");
    e.duration_s = e.end_ns > e.start_ns ? static_cast<double>(e.end_ns - e.start_ns) * 1e-9 : 0.0;
    e.outcome = get(e.meta, "outcome");
    e.health = get(e.meta, "health");
    out.push_back(std::move(e));
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.index < b.index; });
  return out;
}

RecordingSummary summarize_recording(const std::filesystem::path& path, bool verify) {
  RecordingSummary s;
  s.path = path;
  mcap::Reader r(path);
  s.file_size = r.file_size();
  s.has_summary = r.has_summary();
  s.summary_problem = r.summary_problem();
  s.library = r.header().library;
  s.staging_present = std::filesystem::exists(staging_path(path));
  std::map<uint16_t, uint64_t> counts;
  if (s.has_summary && r.statistics()) {
    const auto& st = *r.statistics();
    s.messages = st.message_count;
    s.chunks = st.chunk_count;
    s.start_ns = st.message_start_time;
    s.end_ns = st.message_end_time;
    counts = st.channel_message_counts;
    for (const auto& ci : r.chunk_indexes()) s.compression.insert(ci.compression.empty() ? "none" : ci.compression);
  } else {
    // No usable summary: count what a linear scan can read.
    mcap::ReadOptions o;
    o.use_summary = false;
    o.allow_truncated = true;
    try {
      r.read_messages(o, [&](const mcap::MessageView& m) {
        ++counts[m.channel->id];
        ++s.messages;
        if (s.start_ns == 0 || m.log_time < s.start_ns) s.start_ns = m.log_time;
        s.end_ns = std::max<uint64_t>(s.end_ns, m.log_time);
        return true;
      });
    } catch (const mcap::Error& e) {
      s.summary_problem += std::string("; scan stopped: ") + e.what();
    }
  }
  s.duration_s = s.end_ns > s.start_ns ? static_cast<double>(s.end_ns - s.start_ns) * 1e-9 : 0.0;
  std::optional<mcap::VerifyReport> check;
  if (verify) {
    check = r.verify();
    s.verified = true;
    for (const auto& f : check->failures) {
      s.problems.push_back(f.what + " @ byte " + std::to_string(f.offset) + ": " + f.detail);
    }
  }
  if (s.has_summary) {
    s.episodes = read_episodes(r);
    for (const auto& mi : r.metadata_indexes()) {
      if (mi.name == "recording") s.recording = r.read_metadata(mi).metadata;
    }
  }
  for (const auto& [id, c] : r.channels()) {
    TopicSummary t;
    t.topic = c.topic;
    auto sc = r.schemas().find(c.schema_id);
    t.type = sc == r.schemas().end() ? std::string() : sc->second.name;
    t.qos = get(c.metadata, "qos");
    auto it = counts.find(id);
    t.messages = it == counts.end() ? 0 : it->second;
    t.rate_hz = s.duration_s > 0 ? static_cast<double>(t.messages) / s.duration_s : 0.0;
    if (s.recording) {
      const auto lost = s.recording->find("lost/" + c.topic);
      const auto recv = s.recording->find("received/" + c.topic);
      t.lost = lost == s.recording->end() ? 0 : metadata_u64(*s.recording, "lost/" + c.topic);
      if (recv != s.recording->end()) t.received = metadata_u64(*s.recording, "received/" + c.topic);
    }
    if (check) {
      auto in = check->channel_messages.find(id);
      t.readable = in == check->channel_messages.end() ? 0 : in->second;
      if (s.has_summary && *t.readable != t.messages) {
        s.problems.push_back("topic " + c.topic + ": the summary counts " + std::to_string(t.messages) +
                             " messages, the data holds " + std::to_string(*t.readable) + " readable ones");
      }
    }
    s.topics.push_back(std::move(t));
  }
  std::sort(s.topics.begin(), s.topics.end(), [](const auto& a, const auto& b) { return a.topic < b.topic; });
  return s;
}

std::string format_table(const RecordingSummary& s) {
  std::ostringstream o;
  o << "file:      " << s.path.string() << " (" << human_bytes(s.file_size) << ")\n";
  o << "library:   " << s.library << "\n";
  if (!s.has_summary) {
    o << "summary:   MISSING (" << s.summary_problem << ") -- counts below are from a scan; run "
      << "`sa recording recover " << s.path.string() << "`\n";
  }
  if (s.verified) {
    if (s.problems.empty()) {
      o << "verified:  ok (every CRC, the indexes and the summary agree with the data)\n";
    } else {
      o << "verified:  DAMAGED, " << s.problems.size() << " problems (the summary below may not match the data):\n";
      for (const auto& p : s.problems) o << "  " << p << "\n";
    }
  } else {
    o << "verified:  no (--fast: the summary only)\n";
  }
  if (s.staging_present) {
    o << "staging:   " << staging_path(s.path).string()
      << " exists: the logger stopped during an episode; `sa recording recover` merges it\n";
  }
  o << "messages:  " << s.messages << " in " << s.chunks << " chunks";
  if (!s.compression.empty()) {
    o << " (";
    bool first = true;
    for (const auto& c : s.compression) {
      o << (first ? "" : ", ") << c;
      first = false;
    }
    o << ")";
  }
  o << "\n";
  o << "duration:  " << fmt("%.3f", s.duration_s) << " s  [" << s.start_ns << " .. " << s.end_ns << "] ns\n";
  if (s.recording) {
    o << "logger:    received " << get(*s.recording, "received") << ", written " << get(*s.recording, "written")
      << ", lost " << get(*s.recording, "lost") << ", dropped " << get(*s.recording, "dropped")
      << ", episodes discarded " << get(*s.recording, "episodes_discarded") << "\n";
  }
  size_t w = 5;
  size_t wt = 4;
  for (const auto& t : s.topics) {
    w = std::max(w, t.topic.size());
    wt = std::max(wt, t.type.size());
  }
  char line[512];
  o << "\n";
  std::snprintf(line, sizeof line, "%-*s  %-*s  %-7s  %10s  %9s  %6s  %s\n", static_cast<int>(w), "topic",
                static_cast<int>(wt), "type", "qos", "messages", "rate Hz", "lost", s.verified ? "readable" : "");
  o << line;
  for (const auto& t : s.topics) {
    const std::string readable =
        !t.readable ? "" : *t.readable == t.messages ? "all" : std::to_string(*t.readable) + " (differs)";
    const std::string lost = t.lost ? std::to_string(*t.lost) : "-";
    std::snprintf(line, sizeof line, "%-*s  %-*s  %-7s  %10llu  %9.1f  %6s  %s\n", static_cast<int>(w),
                  t.topic.c_str(), static_cast<int>(wt), t.type.c_str(), t.qos.c_str(),
                  static_cast<unsigned long long>(t.messages), t.rate_hz, lost.c_str(), readable.c_str());
    o << line;
  }
  o << "\nepisodes:  " << s.episodes.size() << "\n";
  if (!s.episodes.empty()) {
    std::snprintf(line, sizeof line, "%5s  %9s  %9s  %-8s  %-6s  %-11s  %-12s  %-12s  %s\n", "index", "duration", "messages",
                  "task", "method", "operator", "outcome", "t_entire_s", "health");
    o << line;
    for (const auto& e : s.episodes) {
      std::snprintf(line, sizeof line, "%5u  %8.2fs  %9llu  %-8s  %-6s  %-11s  %-12s  %-12s  %s\n", e.index,
                    e.duration_s, static_cast<unsigned long long>(e.messages), get(e.meta, "task").c_str(),
                    get(e.meta, "method").c_str(), get(e.meta, "operator").c_str(),
                    e.outcome.empty() ? "-" : e.outcome.c_str(), get(e.meta, "t_entire_s").c_str(), e.health.c_str());
      o << line;
    }
  }
  return o.str();
}

std::string format_json(const RecordingSummary& s) {
  using nlohmann::ordered_json;
  auto map_json = [](const mcap::KeyValueMap& m) {
    ordered_json j = ordered_json::object();
    for (const auto& [k, v] : m) j[k] = v;
    return j;
  };
  ordered_json topics = ordered_json::array();
  for (const auto& t : s.topics) {
    ordered_json j = {{"topic", t.topic}, {"type", t.type}, {"qos", t.qos}, {"messages", t.messages},
                      {"rate_hz", t.rate_hz}};
    if (t.lost) j["lost"] = *t.lost;
    if (t.received) j["received"] = *t.received;
    if (t.readable) j["readable"] = *t.readable;
    topics.push_back(std::move(j));
  }
  ordered_json episodes = ordered_json::array();
  for (const auto& e : s.episodes)
    episodes.push_back({{"index", e.index}, {"start_ns", e.start_ns}, {"end_ns", e.end_ns},
                        {"duration_s", e.duration_s}, {"messages", e.messages}, {"outcome", e.outcome},
                        {"health", e.health}, {"tags", map_json(e.meta)}});
  ordered_json o = {{"file", s.path.string()},
                    {"file_size", s.file_size},
                    {"has_summary", s.has_summary},
                    {"summary_problem", s.summary_problem},
                    {"library", s.library},
                    {"messages", s.messages},
                    {"chunks", s.chunks},
                    {"compression", s.compression},
                    {"start_ns", s.start_ns},
                    {"end_ns", s.end_ns},
                    {"duration_s", s.duration_s},
                    {"staging_present", s.staging_present},
                    {"verified", s.verified},
                    {"problems", s.problems},
                    {"topics", std::move(topics)},
                    {"episodes", std::move(episodes)}};
  if (s.recording) o["recording"] = map_json(*s.recording);
  // Labels and paths may hold any bytes: replace invalid UTF-8 rather than throw.
  return o.dump(2, ' ', false, ordered_json::error_handler_t::replace) + "\n";
}

}  // namespace sa::logger
