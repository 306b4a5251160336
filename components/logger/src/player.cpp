#include "sa/logger/player.hpp"

#include <dds/ddsi/ddsi_serdata.h>

#include <algorithm>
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
  const TopicFilter filter(options.topics, options.exclude);
  struct Out {
    const dds::TopicInfo* info = nullptr;
    dds::Entity writer;
  };
  std::map<uint16_t, Out> outs;
  std::vector<std::string> play_topics;
  for (const auto& [id, ch] : reader.channels()) {
    const dds::TopicInfo* info = dds::find_topic(ch.topic);
    auto sc = reader.schemas().find(ch.schema_id);
    const bool type_ok = info != nullptr && sc != reader.schemas().end() && sc->second.name == info->type_name;
    if (!type_ok || ch.message_encoding != "cdr" || !filter.matches(ch.topic)) {
      rep.skipped_topics.push_back(ch.topic);
      continue;
    }
    dds::QosProfile prof = info->qos;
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
    const dds_entity_t w =
        dds_create_writer(participant.handle(), participant.topic(*info, ch.topic), qos.get(), nullptr);
    dds::check(w, "dds_create_writer(" + ch.topic + ") for playback");
    outs[id] = Out{info, dds::Entity(w)};
    rep.topics.push_back(ch.topic);
    play_topics.push_back(ch.topic);
  }
  if (outs.empty()) return rep;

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
  do {
    const int64_t loop0 = monotonic_now_ns();
    int64_t next_progress = loop0;
    int64_t slip = 0;
    mcap::ReadOptions ro;
    ro.order = mcap::ReadOrder::log_time;
    ro.topics = play_topics;
    ro.start_time = from;
    ro.end_time = to;
    bool stopped = false;
    reader.read_messages(ro, [&](const mcap::MessageView& m) {
      auto it = outs.find(m.channel->id);
      if (it == outs.end()) return true;
      const int64_t due = loop0 + slip + static_cast<int64_t>(static_cast<double>(m.log_time - from) / options.rate);
      // Sleep in slices so that a stop request is seen promptly.
      for (int64_t now = monotonic_now_ns(); now < due; now = monotonic_now_ns()) {
        if (options.stop && options.stop->load()) break;
        sleep_until(std::min(due, now + 100 * kNsPerMs));
      }
      if (options.stop && options.stop->load()) {
        stopped = true;
        return false;
      }
      // A late sample shifts the rest of the timeline instead of bursting the backlog out:
      // consumers of control data care about the spacing between samples more than about
      // the absolute start.
      const int64_t late = monotonic_now_ns() - due;
      rep.max_late_ms = std::max(rep.max_late_ms, static_cast<double>(late) * 1e-6);
      if (late > kNsPerMs) slip += late;
      ddsi_serdata* sd = codec.make_serdata(it->second.info->descriptor, m.data);
      if (sd == nullptr) {
        ++rep.rejected;
        return true;
      }
      if (dds_writecdr(it->second.writer.get(), sd) < 0) {
        ++rep.rejected;
      } else {
        ++rep.messages;
      }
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
    if (stopped) break;
  } while (options.loop && !(options.stop && options.stop->load()));
  rep.wall_s = static_cast<double>(monotonic_now_ns() - wall0) * 1e-9;
  if (options.on_progress) {
    progress.t_s = progress.total_s;
    progress.messages = rep.messages;
    options.on_progress(progress);
  }
  return rep;
}

}  // namespace sa::logger
