#include "sa/logger/player.hpp"

#include <dds/ddsi/ddsi_serdata.h>

#include <algorithm>
#include <cstring>
#include <ctime>
#include <map>

#include "sa/common/error.hpp"
#include "sa/common/time.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/logger/sample_codec.hpp"
#include "sa/logger/topic_filter.hpp"
#include "sa/mcap/reader.hpp"

namespace sa::logger {
namespace {

void sleep_until(int64_t mono_ns) {
  timespec ts{static_cast<time_t>(mono_ns / kNsPerSec), static_cast<long>(mono_ns % kNsPerSec)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
  }
}

// A follower controller on the domain: a remote writer of the follower's torque command (what
// follower_control's robot interface writes; a logger or a viewer does not), seen through discovery.
std::string follower_controller_on_domain(dds::Participant& participant, double wait_s) {
  const auto torque = dds::topics::follower_torque_command().name;
  const dds_entity_t pubs = dds_create_reader(participant.handle(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  dds::Entity p_guard(dds::check(pubs, "dds_create_reader(DCPSPublication)"));
  dds_guid_t own{};
  dds_get_guid(participant.handle(), &own);
  const int64_t end = monotonic_now_ns() + s_to_ns(wait_s);
  std::string found;
  do {
    void* ptrs[32] = {};
    dds_sample_info_t infos[32];
    const dds_return_t n = dds_read(pubs, ptrs, infos, 32, 32);
    for (dds_return_t i = 0; i < n; ++i) {
      const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(ptrs[i]);
      if (!infos[i].valid_data || infos[i].instance_state != DDS_IST_ALIVE || e->topic_name == nullptr) continue;
      if (std::memcmp(&e->participant_key, &own, sizeof(own)) == 0) continue;
      if (torque == e->topic_name) found = "a participant writes " + torque;
    }
    if (n > 0) dds_return_loan(pubs, ptrs, n);
    if (!found.empty()) return found;
    sleep_until(monotonic_now_ns() + 50 * kNsPerMs);
  } while (monotonic_now_ns() < end);
  return found;
}

// A channel that is played, with its writer.
struct Out {
  const dds::TopicInfo* info = nullptr;
  dds::Entity writer;
};

// The writer for a recorded channel, with the QoS it was recorded with (no deadline).
dds::Entity playback_writer(dds::Participant& participant, const mcap::Channel& ch, const dds::TopicInfo& info) {
  dds::QosProfile prof = info.qos;
  auto q = ch.metadata.find("qos");
  if (q != ch.metadata.end()) {
    try {
      prof = dds::qos_profile_from_string(q->second);
    } catch (const ConfigError&) {
    }
  }
  dds::QosOptions qo;
  qo.disable_deadline = true;
  auto qos = dds::make_qos(prof, qo);
  const dds_entity_t w = dds_create_writer(participant.handle(), participant.topic(info, ch.topic), qos.get(), nullptr);
  dds::check(w, "dds_create_writer(" + ch.topic + ") for playback");
  return dds::Entity(w);
}

// Writers for the channels to play (known type, CDR, selected; command topics only with
// allow_commands); the others go to rep.skipped_topics. Throws ConfigError when --topics
// names a command topic without --allow-commands.
std::map<uint16_t, Out> open_writers(const mcap::Reader& reader, dds::Participant& participant,
                                     const PlayOptions& options, PlayReport& rep) {
  const TopicFilter filter(options.topics, options.exclude);
  std::map<uint16_t, Out> outs;
  std::vector<std::string> asked_commands;  // command topics named in --topics without --allow-commands
  for (const auto& [id, ch] : reader.channels()) {
    const dds::TopicInfo* info = dds::find_topic(ch.topic);
    auto sc = reader.schemas().find(ch.schema_id);
    const bool type_ok = info != nullptr && sc != reader.schemas().end() && sc->second.name == info->type_name;
    if (!type_ok || ch.message_encoding != "cdr" || !filter.matches(ch.topic)) {
      rep.skipped_topics.push_back(ch.topic);
      continue;
    }
    if (dds::is_command_topic(*info) && !options.allow_commands) {
      rep.skipped_topics.push_back(ch.topic);
      rep.command_topics.push_back(ch.topic);
      if (std::find(options.topics.begin(), options.topics.end(), ch.topic) != options.topics.end()) {
        asked_commands.push_back(ch.topic);
      }
      continue;
    }
    outs[id] = Out{info, playback_writer(participant, ch, *info)};
    rep.topics.push_back(ch.topic);
  }
  if (!asked_commands.empty()) {
    std::string list;
    for (const auto& t : asked_commands) list += (list.empty() ? "" : ", ") + t;
    throw ConfigError("refusing to play " + list +
                      ": recorded commands would drive whatever listens on the domain; add --allow-commands "
                      "to play command topics (only into a domain without a follower controller)");
  }
  return outs;
}

// Command topics are not played into a domain where a follower controller runs (unless forced).
void refuse_live_follower(const std::map<uint16_t, Out>& outs, dds::Participant& participant,
                          const PlayOptions& options) {
  if (!options.allow_commands || options.force) return;
  bool any_command = false;
  for (const auto& [id, o] : outs) any_command = any_command || dds::is_command_topic(*o.info);
  const std::string who = any_command ? follower_controller_on_domain(participant, std::max(1.0, options.discovery_wait_s))
                                      : std::string();
  if (!who.empty()) {
    throw ConfigError("refusing to play command topics into DDS domain " + std::to_string(participant.domain_id()) +
                      ": a follower controller runs there (" + who +
                      "); the recorded commands would drive a live arm. Stop it, play into another --domain, "
                      "or add --force");
  }
}

// One pass over [from, to] of the recording at options.rate; false if a stop was requested.
struct Pass {
  mcap::Reader& reader;
  const std::map<uint16_t, Out>& outs;
  const std::vector<std::string>& topics;
  const PlayOptions& options;
  SampleCodec& codec;
  uint64_t from, to;
  PlayProgress& progress;
  PlayReport& rep;

  bool stop_requested() const { return options.stop && options.stop->load(); }

  bool run() {
    const int64_t loop0 = monotonic_now_ns();
    int64_t next_progress = loop0;
    int64_t slip = 0;
    mcap::ReadOptions ro;
    ro.order = mcap::ReadOrder::log_time;
    ro.topics = topics;
    ro.start_time = from;
    ro.end_time = to;
    bool stopped = false;
    reader.read_messages(ro, [&](const mcap::MessageView& m) {
      auto it = outs.find(m.channel->id);
      if (it == outs.end()) return true;
      const int64_t due = loop0 + slip + static_cast<int64_t>(static_cast<double>(m.log_time - from) / options.rate);
      // Sleep in slices so that a stop request is seen promptly.
      for (int64_t now = monotonic_now_ns(); now < due; now = monotonic_now_ns()) {
        if (stop_requested()) break;
        sleep_until(std::min(due, now + 100 * kNsPerMs));
      }
      if (stop_requested()) {
        stopped = true;
        return false;
      }
      // A late sample shifts the rest of the timeline instead of bursting the backlog out:
      // consumers of control data care about the spacing between samples more than about
      // the absolute start.
      const int64_t late = monotonic_now_ns() - due;
      rep.max_late_ms = std::max(rep.max_late_ms, static_cast<double>(late) * 1e-6);
      if (late > kNsPerMs) slip += late;
      write(it->second, m.data);
      const int64_t now = monotonic_now_ns();
      if (options.on_progress && now >= next_progress) {
        next_progress = now + 200 * kNsPerMs;
        progress.t_s = static_cast<double>(m.log_time - from) * 1e-9;
        progress.messages = rep.messages;
        options.on_progress(progress);
      }
      return true;
    });
    rep.slipped_ms += static_cast<double>(slip) * 1e-6;
    return !stopped;
  }

  void write(const Out& out, std::span<const std::byte> data) {
    ddsi_serdata* sd = codec.make_serdata(out.info->descriptor, data);
    if (sd == nullptr) {
      ++rep.rejected;
      return;
    }
    if (dds_writecdr(out.writer.get(), sd) < 0) {
      ++rep.rejected;
    } else {
      ++rep.messages;
    }
  }
};

}  // namespace

PlayReport play_recording(const std::filesystem::path& file, dds::Participant& participant,
                          const PlayOptions& options) {
  if (!(options.rate > 0)) throw ConfigError("play: --rate must be > 0");
  PlayReport rep;
  mcap::Reader reader(file);
  if (!reader.has_summary()) {
    throw mcap::Error(file.string() + ": no valid summary (" + reader.summary_problem() +
                      "); run `sa recording recover` first");
  }
  const std::map<uint16_t, Out> outs = open_writers(reader, participant, options, rep);
  if (outs.empty()) return rep;
  refuse_live_follower(outs, participant, options);
  const std::vector<std::string> play_topics = rep.topics;

  const auto& st = reader.statistics();
  const uint64_t first = st ? st->message_start_time : 0;
  const uint64_t last = st ? st->message_end_time : 0;
  const uint64_t from = first + static_cast<uint64_t>(std::max(0.0, options.start_s) * 1e9);
  const uint64_t to = options.duration_s > 0 ? std::min<uint64_t>(last, from + static_cast<uint64_t>(options.duration_s * 1e9)) : last;
  PlayProgress progress;
  progress.total_s = to > from ? static_cast<double>(to - from) * 1e-9 : 0.0;

  SampleCodec codec;
  if (options.discovery_wait_s > 0) sleep_until(monotonic_now_ns() + s_to_ns(options.discovery_wait_s));
  const int64_t wall0 = monotonic_now_ns();
  Pass pass{reader, outs, play_topics, options, codec, from, to, progress, rep};
  do {
    if (!pass.run()) break;
  } while (options.loop && !pass.stop_requested());
  rep.wall_s = static_cast<double>(monotonic_now_ns() - wall0) * 1e-9;
  if (options.on_progress) {
    progress.t_s = progress.total_s;
    progress.messages = rep.messages;
    options.on_progress(progress);
  }
  return rep;
}

}  // namespace sa::logger
