#include "sa/inspector/commands.hpp"

#include <signal.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <thread>

#include <nlohmann/json.hpp>

#include "sa/cdr/decode.hpp"
#include "sa/common/error.hpp"
#include "sa/common/time.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/inspector/discovery.hpp"
#include "sa/inspector/graph.hpp"
#include "sa/inspector/stats.hpp"
#include "sa/inspector/subscription.hpp"

namespace sa::inspector {
namespace {

std::atomic<bool> g_stop{false};

void on_stop_signal(int) { g_stop.store(true); }

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, v);
  return buf;
}

std::string config_text() {
  const char* uri = std::getenv("CYCLONEDDS_URI");
  if (uri && *uri) return std::string("CYCLONEDDS_URI=") + uri;
  return "single-host loopback configuration; set CYCLONEDDS_URI to reach other hosts";
}

// DDS participant and discovery for one command.
dds::DomainConfig session_config(const CommonOptions& o) {
  dds::DomainConfig c = dds::default_domain_config(o.domain);
  if (!o.security.empty()) c.security = dds::load_identity(o.security, "inspector");
  return c;
}

struct Session {
  explicit Session(const CommonOptions& o) : participant(session_config(o)), discovery(participant) {}
  dds::Participant participant;
  Discovery discovery;
};

int no_participants(const CommonOptions& o, double waited_s, std::ostream& err) {
  err << "error: no DDS participants found on domain " << o.domain << " (searched " << fmt("%.1f", waited_s)
      << " s, " << config_text() << ").\n"
      << "  Is a deployment running (sa launch ...)? It uses $SA_DOMAIN or domain 42;\n"
      << "  pick another domain with --domain N or SA_DOMAIN=N, or wait longer with --wait S.\n";
  return kExitNotFound;
}

std::vector<std::string> known_topic_names(const Discovery& d) {
  std::set<std::string> names;
  for (const auto& e : d.endpoints()) names.insert(e.topic);
  for (const auto& t : dds::all_topics()) {
    if (!t.is_template()) names.insert(std::string(t.pattern));
  }
  return {names.begin(), names.end()};
}

int unknown_topic(const std::string& topic, const Discovery& d, std::ostream& err) {
  err << "error: topic '" << topic << "' has no writers or readers on the domain and is not in the topic registry.\n";
  const auto near = closest_names(topic, known_topic_names(d));
  if (!near.empty()) {
    err << "  did you mean:";
    for (const auto& n : near) err << " " << n;
    err << "\n";
  }
  err << "  'sa topic list' shows every topic on the domain.\n";
  return kExitNotFound;
}

bool has_writer(const Discovery& d, const std::string& topic) {
  return std::any_of(d.endpoints().begin(), d.endpoints().end(),
                     [&](const EndpointInfo& e) { return e.writer && e.topic == topic; });
}

// Waits until `topic` has a writer (then a little longer for its other writers), until
// discovery has settled without one (participants seen, nothing new for a while), or `max_s`.
// Returns the time waited.
double wait_for_topic(Discovery& d, const std::string& topic, double max_s) {
  constexpr double kSettledMinS = 1.0, kQuietS = 0.5;
  const int64_t start = monotonic_now_ns();
  int64_t found_at = 0, last_change = start;
  for (;;) {
    if (d.refresh()) last_change = monotonic_now_ns();
    const int64_t now = monotonic_now_ns();
    if (found_at == 0 && has_writer(d, topic)) found_at = now;
    if (found_at != 0 && ns_to_s(now - found_at) >= 0.25) break;
    const double waited = ns_to_s(now - start);
    if (found_at == 0 && !d.participants().empty() && waited >= kSettledMinS && ns_to_s(now - last_change) >= kQuietS) {
      break;
    }
    if (waited >= max_s || g_stop.load()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return ns_to_s(monotonic_now_ns() - start);
}

// Common start of echo/hz/bw/delay: the topic must exist (discovered or registered).
// Returns an exit code != 0 to stop.
int resolve_topic(Session& s, const CommonOptions& o, const std::string& topic, std::ostream& err) {
  const double waited = wait_for_topic(s.discovery, topic, o.discovery_s);
  if (has_writer(s.discovery, topic)) return kExitOk;
  const bool known = std::any_of(s.discovery.endpoints().begin(), s.discovery.endpoints().end(),
                                 [&](const EndpointInfo& e) { return e.topic == topic; });
  if (!known && dds::find_topic(topic) == nullptr) {
    if (s.discovery.participants().empty()) return no_participants(o, waited, err);
    return unknown_topic(topic, s.discovery, err);
  }
  if (s.discovery.participants().empty()) {
    err << "no DDS participants on domain " << o.domain << " yet (" << config_text() << "); waiting for a writer on '"
        << topic << "' (Ctrl-C to stop)\n";
  } else {
    err << "no writer on '" << topic << "' yet; waiting (Ctrl-C to stop)\n";
  }
  return kExitOk;
}

// Components per (host, pid) from sa/status, with the deployment's process name.
struct ProcessComponents {
  std::string process;
  std::vector<std::string> components;
};
using ComponentIndex = std::map<std::pair<std::string, int>, ProcessComponents>;

ComponentIndex index_components(const StatusCollector& status) {
  ComponentIndex index;
  for (const auto& [name, c] : status.snapshot()) {
    auto& pc = index[{c.host, c.pid}];
    pc.process = c.process;
    pc.components.push_back(name);
  }
  return index;
}

// "follower[1234]@vm (follower_sim, follower_control)" for project processes, else the
// participant's own label.
std::string participant_label(const Discovery& d, const std::string& guid, const ComponentIndex& components) {
  const ParticipantInfo* p = d.participant(guid);
  if (p == nullptr) return "participant " + guid.substr(0, 24) + " (not yet discovered)";
  auto it = components.find({p->host, p->pid});
  if (it == components.end()) return p->label();
  std::string s = it->second.process + "[" + std::to_string(p->pid) + "]@" + p->host + " (";
  for (size_t i = 0; i < it->second.components.size(); ++i) s += (i ? ", " : "") + it->second.components[i];
  return s + ")";
}

std::string note_for(const TopicSummary& t) {
  std::vector<std::string> notes;
  if (!t.mismatches.empty()) notes.push_back("QoS MISMATCH");
  if (t.type_names.size() > 1) notes.push_back("SEVERAL TYPES");
  const dds::TopicInfo* info = dds::find_topic(t.name);
  if (info == nullptr) {
    notes.push_back(project_schema().find(t.type_names.front()) ? "unregistered topic" : "foreign type");
  } else if (std::find(t.type_names.begin(), t.type_names.end(), std::string(info->type_name)) == t.type_names.end()) {
    notes.push_back("registry type is " + std::string(info->type_name));
  }
  std::string s;
  for (const auto& n : notes) s += (s.empty() ? "" : ", ") + n;
  return s;
}

std::string human_bytes(double b) {
  if (b >= 1e9) return fmt("%.2f GB", b / 1e9);
  if (b >= 1e6) return fmt("%.2f MB", b / 1e6);
  if (b >= 1e3) return fmt("%.2f kB", b / 1e3);
  return fmt("%.0f B", b);
}

std::string rate_line(const std::string& topic, const ArrivalWindow& w) {
  const RateStats r = w.rate();
  if (r.samples < 2) return topic + ": " + std::to_string(r.samples) + " sample(s), no rate yet";
  return topic + ": " + fmt("%.1f", r.rate_hz) + " Hz  period mean " + fmt("%.3f", r.period_mean_s * 1e3) +
         " ms  min " + fmt("%.3f", r.period_min_s * 1e3) + " ms  max " + fmt("%.3f", r.period_max_s * 1e3) +
         " ms  std " + fmt("%.3f", r.period_std_s * 1e3) + " ms  (window " + std::to_string(r.samples) + ")";
}

std::string bw_line(const std::string& topic, const ArrivalWindow& w) {
  const BandwidthStats b = w.bandwidth();
  if (b.samples < 2) return topic + ": " + std::to_string(b.samples) + " sample(s), no bandwidth yet";
  return topic + ": " + human_bytes(b.bytes_per_s) + "/s  mean " + human_bytes(b.mean_bytes) + "  min " +
         human_bytes(static_cast<double>(b.min_bytes)) + "  max " + human_bytes(static_cast<double>(b.max_bytes)) +
         "  (window " + std::to_string(b.samples) + ")";
}

std::string delay_line(const std::string& topic, const DelayWindow& w, bool source_timestamp) {
  const DelayStats d = w.stats();
  if (d.samples == 0) return topic + ": no samples yet";
  std::string s = topic + ": delay mean " + fmt("%.3f", d.mean_s * 1e3) + " ms  p50 " + fmt("%.3f", d.p50_s * 1e3) +
                  " ms  p99 " + fmt("%.3f", d.p99_s * 1e3) + " ms  min " + fmt("%.3f", d.min_s * 1e3) + " ms  max " +
                  fmt("%.3f", d.max_s * 1e3) + " ms  (window " + std::to_string(d.samples) + ", " +
                  (source_timestamp ? "DDS source timestamp" : "header.stamp_ns") + " vs local wall clock)";
  if (std::fabs(d.mean_s) > 3600.0) s += "  [stamps are not wall-clock times: lockstep/simulated clock?]";
  return s;
}

// One sample of a type that is not in the IDL (or failed to decode) in the chosen format.
std::string opaque_sample(const std::string& type_name, const RawSample& s, const EchoOptions& o) {
  const std::span<const std::byte> bytes(s.data);
  switch (o.format) {
    case cdr::Format::json:
      return nlohmann::ordered_json{{"type", type_name}, {"size", s.size}, {"hex", cdr::hex_string(bytes, o.max_hex_bytes)}}
                 .dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace) +
             "\n";
    case cdr::Format::csv:
      return cdr::csv_cell(type_name) + "," + std::to_string(s.size) + "," + cdr::hex_string(bytes, o.max_hex_bytes) +
             "\n";
    case cdr::Format::yaml: {
      std::string out = "type: " + type_name + "\nsize: " + std::to_string(s.size) + "\nhex: |\n";
      const std::string dump = cdr::hex_dump(bytes, o.max_hex_bytes);
      size_t start = 0;
      while (start < dump.size()) {
        const size_t end = dump.find('\n', start);
        out += "  " + dump.substr(start, end - start) + "\n";
        start = end + 1;
      }
      return out;
    }
  }
  return {};
}

}  // namespace

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool stop_requested() { return g_stop.load(); }

int topic_list(const ListOptions& o, std::ostream& out, std::ostream& err) {
  Session s(o);
  StatusCollector status(s.participant);
  const double waited = s.discovery.settle(0.5, 0.5, o.discovery_s);
  if (s.discovery.participants().empty()) return no_participants(o, waited, err);
  status.poll();
  const ComponentIndex components = index_components(status);

  const auto topics = s.discovery.topics();
  size_t mismatches = 0;
  for (const auto& t : topics) mismatches += t.mismatches.size();
  out << "domain " << o.domain << ": " << s.discovery.participants().size() << " participant"
      << (s.discovery.participants().size() == 1 ? "" : "s") << ", " << topics.size() << " topic"
      << (topics.size() == 1 ? "" : "s");
  if (mismatches) out << ", " << mismatches << " QoS mismatch" << (mismatches == 1 ? "" : "es");
  out << "\n";
  if (topics.empty()) {
    out << "(participants exist but have no writers or readers yet)\n";
    return kExitOk;
  }
  char line[512];
  if (!o.verbose) {
    std::snprintf(line, sizeof(line), "%-34s %-30s %3s %3s  %s\n", "TOPIC", "TYPE", "W", "R", "NOTE");
    out << line;
    for (const auto& t : topics) {
      std::string types;
      for (const auto& n : t.type_names) types += (types.empty() ? "" : "|") + n;
      std::snprintf(line, sizeof(line), "%-34s %-30s %3zu %3zu  %s\n", t.name.c_str(), types.c_str(), t.writers.size(),
                    t.readers.size(), note_for(t).c_str());
      out << line;
    }
    if (mismatches) {
      out << "\nQoS mismatches (these readers get nothing from these writers):\n";
      for (const auto& t : topics) {
        for (const auto& m : t.mismatches) {
          out << "  " << t.name << ": writer " << participant_label(s.discovery, t.writers[m.writer].participant_guid, components)
              << " -> reader " << participant_label(s.discovery, t.readers[m.reader].participant_guid, components) << ": "
              << m.reason << "\n";
        }
      }
    }
    return kExitOk;
  }
  for (const auto& t : topics) {
    std::string types;
    for (const auto& n : t.type_names) types += (types.empty() ? "" : " | ") + n;
    out << "\n" << t.name << "  [" << types << "]  " << t.writers.size() << " writer" << (t.writers.size() == 1 ? "" : "s")
        << ", " << t.readers.size() << " reader" << (t.readers.size() == 1 ? "" : "s");
    const std::string note = note_for(t);
    if (!note.empty()) out << "  (" << note << ")";
    out << "\n";
    auto endpoint = [&](const char* tag, size_t i, const EndpointInfo& e) {
      out << "  " << tag << (i + 1) << "  " << participant_label(s.discovery, e.participant_guid, components) << "\n"
          << "       " << dds::describe_qos(e.qos.get());
      if (t.type_names.size() > 1) out << ", type " << e.type_name;
      out << "\n";
    };
    for (size_t i = 0; i < t.writers.size(); ++i) endpoint("W", i, t.writers[i]);
    for (size_t i = 0; i < t.readers.size(); ++i) endpoint("R", i, t.readers[i]);
    for (const auto& m : t.mismatches) {
      out << "  ! MISMATCH W" << (m.writer + 1) << " -> R" << (m.reader + 1) << ": " << m.reason << "\n";
    }
  }
  out << "\nparticipants:\n";
  for (const auto& [guid, p] : s.discovery.participants()) {
    out << "  " << participant_label(s.discovery, guid, components) << "  guid " << guid;
    if (!p.addresses.empty()) out << "  " << p.addresses;
    out << "\n";
  }
  return kExitOk;
}

int topic_echo(const EchoOptions& o, std::ostream& out, std::ostream& err) {
  Session s(o);
  if (int rc = resolve_topic(s, o, o.topic, err); rc != kExitOk) return rc;
  if (g_stop.load()) return kExitOk;
  TopicSubscription sub(s.participant, s.discovery, o.topic);
  std::optional<cdr::SampleFormatter> formatter;
  if (sub.type()) {
    try {
      formatter.emplace(*sub.type(), o.format, o.fields, o.format_options);
    } catch (const sa::ConfigError& e) {
      err << "error: " << e.what() << "\n";
      return kExitUsage;
    }
  } else {
    if (!o.fields.empty()) {
      err << "error: --field needs a type from the project IDL; '" << sub.type_name() << "' on '" << o.topic
          << "' is not one (its samples print as hex)\n";
      return kExitUsage;
    }
    err << "type " << sub.type_name() << " is not in the project IDL: printing payloads as hex\n";
  }
  if (o.format == cdr::Format::csv) out << (formatter ? formatter->header() : std::string("type,size,hex\n"));
  out.flush();
  size_t printed = 0;
  uint64_t decode_failures = 0;
  int64_t last_activity = monotonic_now_ns();
  std::vector<RawSample> batch;
  while (!g_stop.load() && (o.count == 0 || printed < o.count)) {
    if (!sub.wait(0.1)) {
      if (o.timeout_s > 0 && ns_to_s(monotonic_now_ns() - last_activity) > o.timeout_s) {
        err << "error: no sample on '" << o.topic << "' within " << fmt("%.1f", o.timeout_s) << " s ("
            << sub.matched_writers() << " writer(s) matched; reader " << sub.qos_text() << ")\n";
        return kExitTimeout;
      }
      continue;
    }
    last_activity = monotonic_now_ns();
    batch.clear();
    sub.drain(batch);
    for (const auto& sample : batch) {
      if (o.count != 0 && printed >= o.count) break;
      std::string text;
      if (formatter) {
        try {
          text = formatter->format(cdr::decode(*sub.type(), sample.data));
        } catch (const cdr::DecodeError& e) {
          if (decode_failures++ == 0) {
            err << "warning: a sample on '" << o.topic << "' is not a valid " << sub.type_name() << " (" << e.what()
                << "); printing such samples as hex\n";
          }
          text = opaque_sample(sub.type_name(), sample, o);
        }
      } else {
        text = opaque_sample(sub.type_name(), sample, o);
      }
      out << text;
      if (o.format == cdr::Format::yaml) out << "---\n";
      out.flush();
      ++printed;
    }
  }
  if (decode_failures > 1) err << decode_failures << " samples could not be decoded\n";
  return kExitOk;
}

int topic_rate(const RateOptions& o, std::ostream& out, std::ostream& err) {
  Session s(o);
  if (int rc = resolve_topic(s, o, o.topic, err); rc != kExitOk) return rc;
  if (g_stop.load()) return kExitOk;
  const bool need_stamp = o.kind == RateKind::delay && !o.source_timestamp;
  SubscriptionOptions so;
  so.keep_bytes = need_stamp;
  TopicSubscription sub(s.participant, s.discovery, o.topic, so);
  std::optional<cdr::FieldPath> stamp_path;
  if (need_stamp) {
    try {
      if (sub.type() == nullptr) throw sa::ConfigError("type " + sub.type_name() + " is not in the project IDL");
      cdr::FieldPath p = cdr::FieldPath::parse("header.stamp_ns");
      p.resolve(*sub.type());
      stamp_path = std::move(p);
    } catch (const sa::ConfigError& e) {
      err << "error: '" << o.topic << "' has no header.stamp_ns (" << e.what()
          << "); use --source-timestamp to measure against the writers' DDS source timestamps\n";
      return kExitUsage;
    }
  }
  ArrivalWindow arrivals(o.window);
  DelayWindow delays(o.window);
  auto report = [&] {
    switch (o.kind) {
      case RateKind::hz: return rate_line(o.topic, arrivals);
      case RateKind::bw: return bw_line(o.topic, arrivals);
      case RateKind::delay: return delay_line(o.topic, delays, o.source_timestamp);
    }
    return std::string();
  };
  const int64_t start = monotonic_now_ns();
  int64_t next_report = start + static_cast<int64_t>(o.interval_s * 1e9);
  uint64_t undecodable = 0;
  std::vector<RawSample> batch;
  for (;;) {
    const int64_t now = monotonic_now_ns();
    const double elapsed = ns_to_s(now - start);
    if (g_stop.load() || (o.duration_s > 0 && elapsed >= o.duration_s)) break;
    if (o.timeout_s > 0 && arrivals.total() == 0 && elapsed > o.timeout_s) {
      err << "error: no sample on '" << o.topic << "' within " << fmt("%.1f", o.timeout_s) << " s ("
          << sub.matched_writers() << " writer(s) matched)\n";
      return kExitTimeout;
    }
    sub.wait(0.05);
    batch.clear();
    sub.drain(batch);
    for (const auto& smp : batch) {
      arrivals.add(smp.arrival_mono_ns, smp.size);
      if (o.kind != RateKind::delay) continue;
      if (o.source_timestamp) {
        delays.add(static_cast<double>(smp.arrival_wall_ns - smp.source_timestamp_ns) * 1e-9);
        continue;
      }
      try {
        const cdr::Value v = cdr::decode(*sub.type(), smp.data);
        if (const cdr::Value* st = stamp_path->select(v)) {
          delays.add(static_cast<double>(smp.arrival_wall_ns - st->as_int()) * 1e-9);
        }
      } catch (const std::exception&) {
        ++undecodable;
      }
    }
    if (monotonic_now_ns() >= next_report) {
      if (arrivals.total() > 0) out << report() << "\n";
      else out << o.topic << ": no samples yet\n";
      out.flush();
      next_report += static_cast<int64_t>(o.interval_s * 1e9);
    }
  }
  if (arrivals.total() == 0) {
    err << "error: no samples received on '" << o.topic << "' (" << sub.matched_writers() << " writer(s) matched)\n";
    return kExitTimeout;
  }
  out << report() << "  [final, " << arrivals.total() << " samples]\n";
  if (undecodable) err << undecodable << " samples could not be decoded for their stamp\n";
  if (sub.dropped()) err << sub.dropped() << " samples dropped by the inspector (queue full)\n";
  return kExitOk;
}

int graph(const GraphOptions& o, std::ostream& out, std::ostream& err) {
  Session s(o);
  StatusCollector status(s.participant);
  const double waited = s.discovery.settle(0.5, 0.5, o.discovery_s);
  status.poll();
  if (s.discovery.participants().empty() && status.snapshot().empty()) return no_participants(o, waited, err);
  auto render = [&] {
    const GraphModel g = build_graph(o.domain, status.snapshot(), s.discovery);
    return o.dot ? format_graph_dot(g) : format_graph_table(g);
  };
  if (!o.watch) {
    out << render();
    return kExitOk;
  }
  const int64_t start = monotonic_now_ns();
  for (;;) {
    if (o.in_place) out << "\033[H\033[2J";
    out << render();
    if (!o.in_place) out << "\n";
    out.flush();
    const int64_t next = monotonic_now_ns() + static_cast<int64_t>(o.interval_s * 1e9);
    while (monotonic_now_ns() < next && !g_stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (g_stop.load() || (o.duration_s > 0 && ns_to_s(monotonic_now_ns() - start) >= o.duration_s)) break;
    s.discovery.refresh();
    status.poll();
  }
  return kExitOk;
}

}  // namespace sa::inspector
