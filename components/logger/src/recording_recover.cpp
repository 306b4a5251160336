#include "metadata_value.hpp"
#include "sa/logger/recording_recover.hpp"

#include <algorithm>
#include <map>

#include "sa/logger/recording_info.hpp"
#include "sa/logger/recording_writer.hpp"
#include "sa/mcap/reader.hpp"
#include "sa/mcap/writer.hpp"

namespace sa::logger {
namespace fs = std::filesystem;

namespace {

std::string topic_of(const mcap::RecoverReport& rep, uint16_t id) {
  auto it = rep.topics.find(id);
  return it == rep.topics.end() ? "channel " + std::to_string(id) : it->second;
}

// Recounts the episode in the recovered file and attributes what the dropped chunks of
// `rep` held in its log-time range. Only messages before `cut` count (later ones are
// replaced by the staging copy). Returns nullopt when nothing was lost.
std::optional<EpisodeLoss> episode_loss(mcap::Reader& r, const EpisodeSummary& e, const mcap::RecoverReport& rep,
                                        uint64_t cut) {
  EpisodeLoss loss;
  loss.index = e.index;
  loss.recorded = e.messages;
  mcap::ReadOptions ro;
  ro.start_time = e.start_ns;
  ro.end_time = e.end_ns;
  r.read_messages(ro, [&](const mcap::MessageView& m) {
    if (m.log_time < cut) ++loss.recovered;
    return true;
  });
  for (const auto& d : rep.dropped_chunks) {
    if (d.end_time < e.start_ns || d.start_time > e.end_ns) continue;
    uint64_t lo = UINT64_MAX, hi = 0;
    for (const auto& [id, times] : d.index_log_times) {
      for (const uint64_t t : times) {
        if (t < e.start_ns || t > e.end_ns) continue;
        ++loss.lost_per_topic[topic_of(rep, id)];
        lo = std::min(lo, t);
        hi = std::max(hi, t);
      }
    }
    if (d.index_log_times.empty()) {
      // No index: the chunk's time range is all there is to say.
      lo = std::max(d.start_time, e.start_ns);
      hi = std::min(d.end_time, e.end_ns);
    }
    if (lo <= hi) loss.spans_ns.emplace_back(lo, hi);
  }
  uint64_t attributed = 0;
  for (const auto& [t, n] : loss.lost_per_topic) attributed += n;
  if (loss.recovered == loss.recorded && attributed == 0) return std::nullopt;
  return loss;
}

// Rewrites an episode record's health with the loss in front of the recorded verdict.
void apply_loss(mcap::KeyValueMap& ep, EpisodeLoss& loss) {
  const std::string health = ep.count("health") ? ep.at("health") : "ok";
  const std::string codes = ep.count("health_codes") ? ep.at("health_codes") : "ok";
  uint64_t attributed = 0;
  std::string per;
  for (const auto& [t, n] : loss.lost_per_topic) {
    attributed += n;
    per += (per.empty() ? "" : ", ") + t + " " + std::to_string(n);
  }
  std::string spans;
  for (const auto& [a, b] : loss.spans_ns) {
    spans += (spans.empty() ? "" : ", ") + ("[" + std::to_string(a) + ", " + std::to_string(b) + "]");
  }
  const uint64_t missing = loss.recorded > loss.recovered ? loss.recorded - loss.recovered : 0;
  const uint64_t lost = std::max(missing, attributed);
  std::string reason;
  if (lost > 0) {
    reason = "recovery lost " + std::to_string(lost) + " messages" + (per.empty() ? "" : " (" + per + ")") +
             (spans.empty() ? "" : " in log time " + spans + " ns");
  } else {
    reason = "recovery found " + std::to_string(loss.recovered - loss.recorded) + " more messages than the " +
             std::to_string(loss.recorded) + " recorded (repeated data?)";
  }
  const std::string recorded_reasons = health.rfind("bad: ", 0) == 0 ? health.substr(5) : "";
  loss.health_before = health;
  loss.health_after = "bad: " + reason + (recorded_reasons.empty() ? "" : "; " + recorded_reasons);
  ep["health_recorded"] = health;
  ep["health"] = loss.health_after;
  const std::string code = lost > 0 ? "recovery_lost:" + std::to_string(lost)
                                    : "recovery_extra:" + std::to_string(loss.recovered - loss.recorded);
  ep["health_codes"] = code + (codes == "ok" || codes.empty() ? "" : "," + codes);
  ep["messages_recorded"] = std::to_string(loss.recorded);
  ep["messages"] = std::to_string(loss.recovered);
  ep["recovery_lost"] = std::to_string(lost);
  if (!spans.empty()) ep["recovery_lost_spans_ns"] = spans;
}

// The staging file recovered into `tmp` and opened as `rs`, if merge_staging and it holds a header.
void recover_staging(const fs::path& in, const fs::path& tmp, const mcap::RecoverOptions& ro,
                     const RecordingRecoverOptions& options, RecordingRecoverReport& rep,
                     std::optional<mcap::Reader>& rs) {
  const fs::path staging = staging_path(in);
  if (options.merge_staging && fs::exists(staging)) {
    try {
      rep.staging = mcap::recover(staging, tmp, ro);
      rs.emplace(tmp);
    } catch (const mcap::Error&) {
      // A staging file cut before its header is complete holds nothing to save.
      rep.staging.reset();
    }
  }
}

// Schemas and channels of the main file, then the staging file's that are new; returns
// the staging channel ids that had to be remapped.
std::map<uint16_t, uint16_t> copy_channels(mcap::Writer& w, const mcap::Reader& rm, const mcap::Reader* rs) {
  for (const auto& [id, s] : rm.schemas()) w.add_schema(s);
  for (const auto& [id, c] : rm.channels()) w.add_channel(c);
  // The staging file was created with the main file's ids; channels first seen during the
  // episode are in both. Remap only if an id somehow means something else.
  std::map<uint16_t, uint16_t> remap;
  if (!rs) return remap;
  for (const auto& [id, s] : rs->schemas()) {
    if (rm.schemas().find(id) == rm.schemas().end()) w.add_schema(s);
  }
  for (const auto& [id, c] : rs->channels()) {
    auto it = rm.channels().find(id);
    if (it == rm.channels().end()) {
      w.add_channel(c);
    } else if (it->second.topic != c.topic) {
      remap[id] = w.add_channel(c.schema_id, c.topic, c.message_encoding, c.metadata);
    }
  }
  return remap;
}

// The main file's metadata (episodes marked with their losses) and attachments; returns
// the next free episode index.
uint32_t copy_metadata(mcap::Writer& w, const mcap::Reader& rm, std::map<uint32_t, EpisodeLoss>& losses,
                       RecordingRecoverReport& rep) {
  uint32_t next_index = 0;
  for (const auto& mi : rm.metadata_indexes()) {
    mcap::Metadata md = rm.read_metadata(mi);
    if (md.name == "episode") {
      const auto index = static_cast<uint32_t>(metadata_u64(md.metadata, "index"));
      next_index = std::max<uint32_t>(next_index, index + 1);
      ++rep.episodes;
      if (auto it = losses.find(index); it != losses.end()) {
        apply_loss(md.metadata, it->second);
        rep.episode_losses.push_back(it->second);
      }
    }
    w.add_metadata(md.name, md.metadata);
  }
  for (const auto& ai : rm.attachment_indexes()) w.add_attachment(rm.read_attachment(ai));
  return next_index;
}

// The episode the logger was recording when it stopped: the staging file's, as episode
// `index` over log times [first, last].
void add_staged_episode(mcap::Writer& w, const mcap::Reader& rs, RecordingRecoverReport& rep, uint32_t index,
                        uint64_t first, uint64_t last) {
  mcap::KeyValueMap ep;
  for (const auto& mi : rs.metadata_indexes()) {
    const mcap::Metadata md = rs.read_metadata(mi);
    if (md.name == "episode_open") ep = md.metadata;
  }
  ep["index"] = std::to_string(index);
  ep["end_reason"] = "logger_crash";
  ep["health"] = "bad: the logger stopped during the episode (recovered)";
  ep["health_codes"] = "logger_crash";
  if (rep.staging->data_lost()) {
    ep["health"] += "; recovery dropped " + std::to_string(rep.staging->bad_chunks) +
                    " damaged chunks of the staging file";
    ep["health_codes"] += ",recovery_lost_chunks:" + std::to_string(rep.staging->bad_chunks);
  }
  ep["messages"] = std::to_string(rep.staged_messages);
  ep["start_ns"] = std::to_string(first);
  ep["end_ns"] = std::to_string(last);
  w.add_metadata("episode", ep);
  ++rep.episodes;
}

}  // namespace

bool RecordingRecoverReport::data_lost() const {
  return main.data_lost() || (staging && staging->data_lost()) || !episode_losses.empty();
}

RecordingRecoverReport recover_recording(const fs::path& in, const fs::path& out,
                                         const RecordingRecoverOptions& options) {
  RecordingRecoverReport rep;
  const fs::path tmp_main = out.string() + ".recover-main.tmp";
  const fs::path tmp_staging = out.string() + ".recover-staging.tmp";
  const fs::path tmp_out = out.string() + ".recover-out.tmp";
  struct Cleanup {
    std::vector<fs::path> files;
    ~Cleanup() {
      std::error_code ec;
      for (const auto& f : files) fs::remove(f, ec);
    }
  } cleanup{{tmp_main, tmp_staging, tmp_out}};

  mcap::RecoverOptions ro;
  ro.compression = options.compression;
  rep.main = mcap::recover(in, tmp_main, ro);
  std::optional<mcap::Reader> rs;
  recover_staging(in, tmp_staging, ro, options, rep, rs);

  mcap::Reader rm(tmp_main);
  const bool staged_any = rs && rs->statistics() && rs->statistics()->message_count > 0;
  const uint64_t cut = staged_any ? rs->statistics()->message_start_time : UINT64_MAX;

  // Episodes whose messages recovery could not keep.
  std::map<uint32_t, EpisodeLoss> losses;
  for (const auto& e : read_episodes(rm)) {
    if (auto loss = episode_loss(rm, e, rep.main, cut)) losses.emplace(e.index, std::move(*loss));
  }

  if (!rs && losses.empty()) {
    rep.messages = rep.main.messages;
    rep.episodes = read_episodes(rm).size();
    fs::rename(tmp_main, out);
    return rep;
  }

  mcap::Writer w;
  mcap::WriterOptions wo;
  wo.library = rm.header().library.empty() ? "sa::logger (recovered)" : rm.header().library;
  wo.compression = options.compression;
  w.open(tmp_out, wo);
  const std::map<uint16_t, uint16_t> remap = copy_channels(w, rm, rs ? &*rs : nullptr);

  rm.read_messages({}, [&](const mcap::MessageView& m) {
    if (m.log_time >= cut) {
      ++rep.dropped_partial;
      return true;
    }
    w.write_message(m.channel->id, m.sequence, m.log_time, m.publish_time, m.data);
    ++rep.messages;
    return true;
  });
  uint64_t first = 0, last = 0;
  if (rs) {
    rs->read_messages({}, [&](const mcap::MessageView& m) {
      auto it = remap.find(m.channel->id);
      w.write_message(it == remap.end() ? m.channel->id : it->second, m.sequence, m.log_time, m.publish_time, m.data);
      if (rep.staged_messages == 0) first = m.log_time;
      last = m.log_time;
      ++rep.staged_messages;
      return true;
    });
  }
  rep.messages += rep.staged_messages;

  const uint32_t next_index = copy_metadata(w, rm, losses, rep);
  if (rs) add_staged_episode(w, *rs, rep, next_index, first, last);
  w.close();
  fs::rename(tmp_out, out);
  return rep;
}

}  // namespace sa::logger
