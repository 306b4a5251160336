// sa record [--topics ...] [--out FILE]: standalone recorder with a live line.
// sa record episode start|stop|discard [key=value ...]: interactive episode control.
#include <unistd.h>

#include <cstdio>
#include <ctime>
#include <random>
#include <thread>

#include <nlohmann/json.hpp>

#include "sa/common/key_values.hpp"
#include "sa/dds/endpoint.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/logger/recorder.hpp"
#include "sa/logger/topic_filter.hpp"
#include "sa/runtime/deployment.hpp"
#include "sa/runtime/process_host.hpp"
#include "sa/tools/command.hpp"

namespace {

struct RecordArgs {
  std::string topics, exclude, cameras = "left,right";
  std::string out;
  double duration_s = 0;
  std::string compression = "zstd";
  int zstd_level = 1;
  std::string episodes = "auto";
  uint32_t domain = 0;
  double rate_hz = 200;
  double flush_s = 1.0;
  double report_s = 1.0;
  bool quiet = false;
  bool progress_json = false;
  std::string name = "logger";
};

struct EpisodeArgs {
  std::string command;
  std::vector<std::string> tags;
  std::string target = "logger";
  uint32_t domain = 0;
  double timeout_s = 5.0;
};

std::string timestamp() {
  std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y%m%d-%H%M%S", std::localtime(&t));
  return buf;
}

void sleep_until(int64_t mono_ns) {
  timespec ts{static_cast<time_t>(mono_ns / sa::kNsPerSec), static_cast<long>(mono_ns % sa::kNsPerSec)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
  }
}

sa::mcap::Compression compression_from(const std::string& s) {
  if (s == "zstd") return sa::mcap::Compression::zstd;
  if (s == "lz4") return sa::mcap::Compression::lz4;
  return sa::mcap::Compression::none;
}

int run_record(const RecordArgs& a) {
  sa::logger::RecorderOptions o;
  o.name = a.name;
  o.recording.out = a.out.empty() ? "recording-" + timestamp() + ".mcap" : a.out;
  o.recording.compression = compression_from(a.compression);
  o.recording.zstd_level = a.zstd_level;
  o.recording.flush_period_s = a.flush_s;
  o.topics = sa::logger::split_list(a.topics);
  o.exclude = sa::logger::split_list(a.exclude);
  o.cameras = sa::logger::split_list(a.cameras);
  o.episodes = sa::logger::episode_mode_from_string(a.episodes);
  const uint32_t domain = a.domain != 0 ? a.domain : sa::runtime::default_domain();
  sa::dds::Participant participant(sa::dds::default_domain_config(domain));
  sa::WallClock clock;
  sa::logger::Recorder rec(participant, clock, o);
  const bool tty = isatty(STDERR_FILENO) && !a.quiet && !a.progress_json;
  rec.on_episode = [&](const std::string& line) {
    if (a.quiet) return;
    std::fprintf(stderr, "%s%s\n", tty ? "\r\033[K" : "", line.c_str());
  };
  sa::runtime::StopToken stop;
  sa::runtime::install_stop_signals(stop);
  if (!a.quiet && !a.progress_json) {
    std::fprintf(stderr, "recording %zu topics on domain %u to %s (Ctrl-C to stop)\n", rec.stats().streams, domain,
                 o.recording.out.c_str());
  }
  rec.start(clock.now_ns());
  const int64_t t0 = sa::monotonic_now_ns();
  const int64_t period = static_cast<int64_t>(1e9 / a.rate_hz);
  const int64_t report = sa::s_to_ns(a.report_s);
  int64_t next = t0, next_report = t0 + report;
  uint64_t last_received = 0, last_bytes = 0;
  int64_t last_t = t0;
  for (;;) {
    rec.poll();
    const int64_t now = sa::monotonic_now_ns();
    if (stop.requested()) break;
    if (a.duration_s > 0 && now - t0 >= sa::s_to_ns(a.duration_s)) break;
    if (now >= next_report) {
      next_report += report;
      const auto s = rec.stats();
      const double dt = static_cast<double>(now - last_t) * 1e-9;
      const double mps = static_cast<double>(s.received - last_received) / dt;
      const double mbps = static_cast<double>(s.bytes - last_bytes) / dt / 1e6;
      last_received = s.received;
      last_bytes = s.bytes;
      last_t = now;
      const double t = static_cast<double>(now - t0) * 1e-9;
      if (a.progress_json) {
        const nlohmann::ordered_json j = {{"t_s", t},
                                          {"received", s.received},
                                          {"written", s.writer.messages_written},
                                          {"flushed", s.writer.flushed_messages},
                                          {"staged_flushed", s.writer.staged_flushed},
                                          {"episode_open", s.episode_open},
                                          {"lost", s.lost},
                                          {"dropped", s.dropped},
                                          {"file_bytes", s.writer.file_bytes}};
        std::printf("%s\n", j.dump().c_str());
        std::fflush(stdout);
      } else if (!a.quiet) {
        std::string ep = s.episode_open ? " | episode " + std::to_string(s.episodes) + " open " +
                                              std::to_string(static_cast<int>(s.episode_s)) + " s"
                                        : "";
        std::fprintf(stderr, "%s%7.1f s  %8.0f msg/s  %6.2f MB/s  %8.1f MB written  lost %llu  dropped %llu%s%s",
                     tty ? "\r\033[K" : "", t, mps, mbps, static_cast<double>(s.writer.file_bytes) / 1e6,
                     static_cast<unsigned long long>(s.lost), static_cast<unsigned long long>(s.dropped), ep.c_str(),
                     tty ? "" : "\n");
      }
    }
    next += period;
    if (next < now) next = now;
    sleep_until(next);
  }
  if (tty) std::fprintf(stderr, "\n");
  rec.finish();
  const auto s = rec.stats();
  if (!a.quiet) {
    std::printf("%s: %llu samples on %zu topics, %.1f MB, %u episodes, %llu lost, %llu dropped\n",
                o.recording.out.c_str(), static_cast<unsigned long long>(s.writer.messages_written), s.streams,
                static_cast<double>(s.writer.file_bytes) / 1e6, s.episodes, static_cast<unsigned long long>(s.lost),
                static_cast<unsigned long long>(s.dropped));
    for (const auto& st : rec.stream_stats()) {
      if (st.lost + st.dropped > 0) {
        std::printf("  LOST on %s: %llu lost, %llu dropped\n", st.topic.c_str(),
                    static_cast<unsigned long long>(st.lost), static_cast<unsigned long long>(st.dropped));
      }
    }
  }
  return 0;
}

int run_episode(const EpisodeArgs& a) {
  const uint32_t domain = a.domain != 0 ? a.domain : sa::runtime::default_domain();
  sa::dds::Participant p(sa::dds::default_domain_config(domain));
  sa::dds::Reader<sa_msg_Event> events(p, sa::dds::topics::event());
  std::string source = "sa-record-" + std::to_string(getpid());
  sa::dds::Writer<sa_msg_Command> commands(p, sa::dds::topics::command(), {}, source);
  std::random_device rd;
  const uint64_t request = (static_cast<uint64_t>(rd()) << 32) ^ rd() ^ static_cast<uint64_t>(getpid());
  std::string args = a.command;
  for (const auto& t : a.tags) {
    if (t.find('=') == std::string::npos || t.find(' ') != std::string::npos) {
      throw sa::ConfigError("tag '" + t + "' must be key=value without spaces");
    }
    args += " " + t;
  }
  sa_msg_Command c{};
  sa::copy_string(c.target, a.target);
  sa::copy_string(c.verb, "episode");
  sa::copy_string(c.args, args);
  c.request_id = request;
  // The command topic is reliable and transient-local: the logger gets it once matched.
  commands.publish(c, sa::wall_now_ns());
  const std::string want = "request_id=" + std::to_string(request);
  const int64_t deadline = sa::monotonic_now_ns() + sa::s_to_ns(a.timeout_s);
  while (sa::monotonic_now_ns() < deadline) {
    int code = -1;
    events.take_each([&](const sa_msg_Event& e, const dds_sample_info_t&) {
      const auto kv = sa::parse_key_values(e.detail);
      auto it = kv.find("request_id");
      if (it == kv.end() || it->second != std::to_string(request)) return;
      const std::string kind = e.kind;
      if (kind == "episode_start") {
        std::printf("episode %d started (logger %s)\n", static_cast<int>(e.value), e.header.source);
        code = 0;
      } else if (kind == "episode_health") {
        auto v = kv.find("verdict");
        auto r = kv.find("reasons");
        auto d = kv.find("duration_s");
        std::printf("episode %d committed (%s s): %s%s%s\n", static_cast<int>(e.value),
                    d == kv.end() ? "?" : d->second.c_str(), v == kv.end() ? "?" : v->second.c_str(),
                    (v != kv.end() && v->second != "ok") ? " -- " : "",
                    (v != kv.end() && v->second != "ok" && r != kv.end()) ? r->second.c_str() : "");
        code = 0;
      } else if (kind == "episode_discarded") {
        std::printf("episode discarded; the next episode is number %d\n", static_cast<int>(e.value));
        code = 0;
      } else if (kind == "episode_error") {
        auto err = kv.find("error");
        std::fprintf(stderr, "logger %s refused: %s\n", e.header.source, err == kv.end() ? "?" : err->second.c_str());
        code = 1;
      }
    });
    if (code >= 0) return code;
    sleep_until(sa::monotonic_now_ns() + 20 * sa::kNsPerMs);
  }
  std::fprintf(stderr,
               "no logger answered within %.1f s on domain %u (is one running? `sa record`, or a deployment with a "
               "logger component)\n",
               a.timeout_s, domain);
  return 2;
}

void setup(CLI::App& app) {
  auto a = std::make_shared<RecordArgs>();
  auto* c = app.add_subcommand("record", "Record topics to MCAP (standalone logger with a live line)");
  c->add_option("--topics", a->topics, "Comma-separated topic names or globs (default: every project topic)");
  c->add_option("--exclude", a->exclude, "Comma-separated globs to leave out");
  c->add_option("--cameras", a->cameras, "Camera names subscribed up front (others are discovered)")
      ->capture_default_str();
  c->add_option("--out", a->out, "Output file (default recording-<timestamp>.mcap)");
  c->add_option("--duration", a->duration_s, "Stop after this many seconds (default: Ctrl-C)");
  c->add_option("--compression", a->compression, "zstd | lz4 | none")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}))
      ->capture_default_str();
  c->add_option("--zstd-level", a->zstd_level, "zstd level 1-22")->check(CLI::Range(1, 22))->capture_default_str();
  c->add_option("--episodes", a->episodes, "auto (trial events + commands) | commands | off")
      ->check(CLI::IsMember({"auto", "commands", "off"}))
      ->capture_default_str();
  c->add_option("--domain", a->domain, "DDS domain (default $SA_DOMAIN or 42)");
  c->add_option("--rate", a->rate_hz, "Take rate, Hz")->check(CLI::Range(1.0, 10000.0))->capture_default_str();
  c->add_option("--flush", a->flush_s, "Seconds between forced chunk flushes")->capture_default_str();
  c->add_option("--name", a->name, "Logger name (episode command target)")->capture_default_str();
  c->add_option("--report-interval", a->report_s, "Seconds between live lines")->capture_default_str();
  c->add_flag("--quiet", a->quiet, "No live line");
  c->add_flag("--progress-json", a->progress_json, "One JSON line of counters per report interval on stdout");

  auto e = std::make_shared<EpisodeArgs>();
  auto* ep = c->add_subcommand("episode", "Start, stop or discard an episode of a running logger");
  ep->add_option("command", e->command, "start | stop | discard")
      ->required()
      ->check(CLI::IsMember({"start", "stop", "discard"}));
  ep->add_option("tags", e->tags, "key=value tags for the episode (e.g. task=C operator=alice outcome=success)");
  ep->add_option("--target", e->target, "Logger name, or * for all")->capture_default_str();
  ep->add_option("--domain", e->domain, "DDS domain (default $SA_DOMAIN or 42)");
  ep->add_option("--timeout", e->timeout_s, "Seconds to wait for the logger's answer")->capture_default_str();
  ep->callback([e] { sa::tools::set_exit_code(run_episode(*e)); });

  c->callback([a, ep] {
    if (ep->parsed()) return;
    sa::tools::set_exit_code(run_record(*a));
  });
}

}  // namespace

SA_COMMAND(record, 60, setup);
