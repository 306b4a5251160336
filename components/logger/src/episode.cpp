#include "sa/logger/episode.hpp"

#include <cstdio>

namespace sa::logger {

std::string_view to_string(EpisodeCommand c) {
  switch (c) {
    case EpisodeCommand::start: return "start";
    case EpisodeCommand::stop: return "stop";
    case EpisodeCommand::discard: return "discard";
  }
  return "?";
}

std::string_view to_string(EpisodeSource s) { return s == EpisodeSource::trial ? "trial" : "command"; }

std::optional<EpisodeAction> parse_episode_command(std::string_view args, uint64_t request_id, int64_t stamp_ns,
                                                   std::string& error) {
  while (!args.empty() && args.front() == ' ') args.remove_prefix(1);
  const size_t sp = args.find(' ');
  const std::string_view verb = args.substr(0, sp);
  EpisodeAction a;
  if (verb == "start") {
    a.command = EpisodeCommand::start;
  } else if (verb == "stop") {
    a.command = EpisodeCommand::stop;
  } else if (verb == "discard") {
    a.command = EpisodeCommand::discard;
  } else {
    error = verb.empty() ? "episode command without start|stop|discard"
                         : "unknown episode command '" + std::string(verb) + "' (start, stop, discard)";
    return std::nullopt;
  }
  a.source = EpisodeSource::command;
  if (sp != std::string_view::npos) a.tags = parse_key_values(args.substr(sp + 1));
  a.request_id = request_id;
  a.stamp_ns = stamp_ns;
  return a;
}

std::optional<EpisodeAction> episode_action_from_event(std::string_view kind, std::string_view detail,
                                                       int64_t stamp_ns) {
  EpisodeAction a;
  if (kind == "trial_start") {
    a.command = EpisodeCommand::start;
  } else if (kind == "trial_end") {
    a.command = EpisodeCommand::stop;
  } else {
    return std::nullopt;
  }
  a.source = EpisodeSource::trial;
  a.tags = parse_key_values(detail);
  a.stamp_ns = stamp_ns;
  return a;
}

bool command_targets_logger(std::string_view target, std::string_view name) noexcept {
  return target == "*" || target == "logger" || target == name;
}

bool is_health_event(std::string_view kind) noexcept {
  return kind == "stale_input" || kind == "safety_stop" || kind == "input_rejected" || kind == "feedback_lost" ||
         kind == "arm_braked" || kind.find("watchdog") != std::string_view::npos;
}

namespace {

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof(b), f, v);
  return b;
}

}  // namespace

HealthVerdict judge_health(const HealthInput& in) {
  HealthVerdict v;
  std::string lost_detail;
  for (const auto& s : in.streams) {
    if (s.lost == 0) continue;
    v.lost += s.lost;
    lost_detail += (lost_detail.empty() ? "" : ", ") + s.topic + " " + std::to_string(s.lost);
  }
  if (v.lost > 0) {
    v.reasons.push_back("lost " + std::to_string(v.lost) + " samples (" + lost_detail + ")");
    v.codes.push_back("lost:" + std::to_string(v.lost));
  }
  if (in.logger_dropped > 0) {
    v.reasons.push_back("logger dropped " + std::to_string(in.logger_dropped) + " samples (queue full)");
    v.codes.push_back("dropped:" + std::to_string(in.logger_dropped));
  }
  if (in.deadline_misses > 0) {
    v.reasons.push_back(std::to_string(in.deadline_misses) + " deadline misses");
    v.codes.push_back("deadline_misses:" + std::to_string(in.deadline_misses));
  }
  for (const auto& [kind, n] : in.events) {
    if (n == 0) continue;
    v.reasons.push_back(kind + " x" + std::to_string(n));
    v.codes.push_back(kind + ":" + std::to_string(n));
  }
  if (in.duration_s >= in.min_duration_for_rate_s) {
    for (const auto& s : in.streams) {
      if (s.nominal_hz <= 0) continue;
      const double rate = static_cast<double>(s.messages) / in.duration_s;
      // One sample of slack for where the episode boundaries fall between samples.
      const double need = in.rate_fraction * s.nominal_hz;
      if (static_cast<double>(s.messages) + 1.0 < need * in.duration_s) {
        v.reasons.push_back(s.topic + " at " + fmt("%.1f", rate) + " Hz < " + fmt("%.0f", in.rate_fraction * 100) +
                            " % of " + fmt("%.0f", s.nominal_hz) + " Hz");
        v.codes.push_back("rate:" + s.topic + ":" + fmt("%.1f", rate) + "<" + fmt("%.1f", need));
      }
    }
  }
  v.ok = v.reasons.empty();
  return v;
}

std::string HealthVerdict::text() const {
  if (ok) return "ok";
  std::string s = "bad: ";
  for (size_t i = 0; i < reasons.size(); ++i) s += (i ? "; " : "") + reasons[i];
  return s;
}

std::string HealthVerdict::compact() const {
  if (ok) return "ok";
  std::string s;
  for (size_t i = 0; i < codes.size(); ++i) s += (i ? "," : "") + codes[i];
  return s;
}

std::map<std::string, std::string> episode_metadata(uint32_t index, EpisodeSource source, const KeyValues& tags,
                                                    int64_t opened_ns, int64_t closed_ns, std::string_view end_reason,
                                                    const HealthVerdict& verdict, const HealthInput& health) {
  std::map<std::string, std::string> m;
  for (const auto& [k, val] : tags) m[k] = val;
  m["index"] = std::to_string(index);
  m["source"] = std::string(to_string(source));
  m["opened_ns"] = std::to_string(opened_ns);
  m["closed_ns"] = std::to_string(closed_ns);
  m["duration_s"] = fmt("%.6f", static_cast<double>(closed_ns - opened_ns) * 1e-9);
  m["end_reason"] = std::string(end_reason);
  m["health"] = verdict.text();
  m["health_codes"] = verdict.compact();
  m["lost"] = std::to_string(verdict.lost);
  m["deadline_misses"] = std::to_string(health.deadline_misses);
  std::string ev;
  for (const auto& [kind, n] : health.events) ev += (ev.empty() ? "" : ",") + kind + ":" + std::to_string(n);
  m["events"] = ev;
  return m;
}

}  // namespace sa::logger
