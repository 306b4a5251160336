#include "metadata_value.hpp"
#include "sa/logger/recording_recover.hpp"

#include <map>

#include "sa/logger/recording_info.hpp"
#include "sa/logger/recording_writer.hpp"
#include "sa/mcap/reader.hpp"
#include "sa/mcap/writer.hpp"

namespace sa::logger {
namespace fs = std::filesystem;

namespace {

}  // namespace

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

  const fs::path staging = staging_path(in);
  bool have_staging = false;
  if (options.merge_staging && fs::exists(staging)) {
    try {
      rep.staging = mcap::recover(staging, tmp_staging, ro);
      have_staging = true;
    } catch (const mcap::Error&) {
      // A staging file cut before its header is complete holds nothing to save.
      have_staging = false;
    }
  }

  if (!have_staging) {
    mcap::Reader r(tmp_main);
    rep.messages = rep.main.messages;
    rep.episodes = read_episodes(r).size();
    fs::rename(tmp_main, out);
    return rep;
  }

  mcap::Reader rm(tmp_main);
  mcap::Reader rs(tmp_staging);
  const auto& st = rs.statistics();
  const bool staged_any = st && st->message_count > 0;
  const uint64_t cut = staged_any ? st->message_start_time : UINT64_MAX;

  mcap::Writer w;
  mcap::WriterOptions wo;
  wo.library = rm.header().library.empty() ? "sa::logger (recovered)" : rm.header().library;
  wo.compression = options.compression;
  w.open(tmp_out, wo);
  for (const auto& [id, s] : rm.schemas()) w.add_schema(s);
  for (const auto& [id, c] : rm.channels()) w.add_channel(c);
  // The staging file was created with the main file's ids; channels first seen during the
  // episode are in both. Remap only if an id somehow means something else.
  std::map<uint16_t, uint16_t> remap;
  for (const auto& [id, s] : rs.schemas()) {
    auto it = rm.schemas().find(id);
    if (it == rm.schemas().end()) w.add_schema(s);
  }
  for (const auto& [id, c] : rs.channels()) {
    auto it = rm.channels().find(id);
    if (it == rm.channels().end()) {
      w.add_channel(c);
    } else if (it->second.topic != c.topic) {
      remap[id] = w.add_channel(c.schema_id, c.topic, c.message_encoding, c.metadata);
    }
  }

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
  rs.read_messages({}, [&](const mcap::MessageView& m) {
    auto it = remap.find(m.channel->id);
    w.write_message(it == remap.end() ? m.channel->id : it->second, m.sequence, m.log_time, m.publish_time, m.data);
    if (rep.staged_messages == 0) first = m.log_time;
    last = m.log_time;
    ++rep.staged_messages;
    return true;
  });
  rep.messages += rep.staged_messages;

  uint32_t next_index = 0;
  for (const auto& mi : rm.metadata_indexes()) {
    const mcap::Metadata md = rm.read_metadata(mi);
    if (md.name == "episode") {
      next_index = std::max<uint32_t>(next_index, static_cast<uint32_t>(metadata_u64(md.metadata, "index") + 1));
      ++rep.episodes;
    }
    w.add_metadata(md.name, md.metadata);
  }
  for (const auto& ai : rm.attachment_indexes()) w.add_attachment(rm.read_attachment(ai));

  mcap::KeyValueMap ep;
  for (const auto& mi : rs.metadata_indexes()) {
    const mcap::Metadata md = rs.read_metadata(mi);
    if (md.name == "episode_open") ep = md.metadata;
  }
  ep["index"] = std::to_string(next_index);
  ep["end_reason"] = "logger_crash";
  ep["health"] = "bad: the logger stopped during the episode (recovered)";
  ep["health_codes"] = "logger_crash";
  ep["messages"] = std::to_string(rep.staged_messages);
  ep["start_ns"] = std::to_string(first);
  ep["end_ns"] = std::to_string(last);
  w.add_metadata("episode", ep);
  ++rep.episodes;
  w.close();
  fs::rename(tmp_out, out);
  return rep;
}

}  // namespace sa::logger
