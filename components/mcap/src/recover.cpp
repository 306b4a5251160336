#include "sa/mcap/recover.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>
#include <system_error>

#include "file.hpp"
#include "sa/mcap/reader.hpp"
#include "sa/mcap/writer.hpp"
#include "wire.hpp"

namespace sa::mcap {

using detail::ParseError;
using detail::RecordRef;
using detail::RecordStatus;

namespace {

std::string hex32(std::uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%08x", v);
  return b;
}

// The output under construction, with the schema/channel tables used to check
// that every message refers to something defined before it.
class Rebuilder {
 public:
  Rebuilder(Writer& w, std::string out_name) : w_(w), out_name_(std::move(out_name)) {}

  // Validation only (throw ParseError); commit_* write.
  void check_schema(const Schema& s, const std::map<std::uint16_t, Schema>& staged) const {
    const Schema* old = find(schemas_, staged, s.id);
    if (old != nullptr && !(*old == s)) {
      throw ParseError("Schema id " + std::to_string(s.id) + " redefined with different content");
    }
  }
  void check_channel(const Channel& c, const std::map<std::uint16_t, Schema>& staged_schemas,
                     const std::map<std::uint16_t, Channel>& staged) const {
    if (c.schema_id != 0 && find(schemas_, staged_schemas, c.schema_id) == nullptr) {
      throw ParseError("Channel " + std::to_string(c.id) + " refers to undefined schema id " +
                       std::to_string(c.schema_id));
    }
    const Channel* old = find(channels_, staged, c.id);
    if (old != nullptr && !(*old == c)) {
      throw ParseError("Channel id " + std::to_string(c.id) + " redefined with different content");
    }
  }
  bool channel_known(std::uint16_t id, const std::map<std::uint16_t, Channel>& staged) const {
    return find(channels_, staged, id) != nullptr;
  }
  const std::map<std::uint16_t, Channel>& channels() const noexcept { return channels_; }

  void commit_schema(const Schema& s) {
    if (s.id == 0 || schemas_.count(s.id) > 0) return;
    w_.add_schema(s);
    schemas_.emplace(s.id, s);
  }
  void commit_channel(const Channel& c) {
    if (channels_.count(c.id) > 0) return;
    w_.add_channel(c);
    channels_.emplace(c.id, c);
  }
  void commit_message(const detail::MessageRecord& m) {
    if (!w_.write_message(m.channel_id, m.sequence, m.log_time, m.publish_time, m.data)) {
      throw Error(out_name_ + ": writing the recovered message failed: " + w_.error());
    }
  }

 private:
  template <typename T>
  static const T* find(const std::map<std::uint16_t, T>& a, const std::map<std::uint16_t, T>& b, std::uint16_t id) {
    if (auto it = a.find(id); it != a.end()) return &it->second;
    if (auto it = b.find(id); it != b.end()) return &it->second;
    return nullptr;
  }

  Writer& w_;
  std::string out_name_;
  std::map<std::uint16_t, Schema> schemas_;
  std::map<std::uint16_t, Channel> channels_;
};

// Decodes, checks and stages a whole chunk; commits only if all of it is sound.
// Returns the number of messages committed.
std::uint64_t recover_chunk(const detail::ChunkRecord& ch, Rebuilder& out, Bytes& scratch) {
  const auto records = detail::chunk_records(ch, scratch);
  if (ch.uncompressed_crc != 0) {
    const std::uint32_t crc = detail::crc32(records);
    if (crc != ch.uncompressed_crc) {
      throw ParseError("chunk CRC mismatch: computed " + hex32(crc) + ", record says " + hex32(ch.uncompressed_crc));
    }
  }
  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  struct Item {
    int kind;  // 0 schema, 1 channel, 2 message
    std::uint16_t id;
    detail::MessageRecord message;
  };
  std::vector<Item> items;
  std::uint64_t pos = 0;
  RecordRef in;
  for (;;) {
    const RecordStatus st = detail::next_record(records, pos, in);
    if (st == RecordStatus::end) break;
    if (st != RecordStatus::ok) throw ParseError("record at chunk byte " + std::to_string(pos) + " is truncated");
    switch (static_cast<Opcode>(in.opcode)) {
      case Opcode::schema: {
        Schema s = detail::parse_schema(in.content);
        if (s.id == 0) break;
        out.check_schema(s, schemas);
        items.push_back(Item{0, s.id, {}});
        schemas.emplace(s.id, std::move(s));
        break;
      }
      case Opcode::channel: {
        Channel c = detail::parse_channel(in.content);
        out.check_channel(c, schemas, channels);
        items.push_back(Item{1, c.id, {}});
        channels.emplace(c.id, std::move(c));
        break;
      }
      case Opcode::message: {
        const auto m = detail::parse_message(in.content);
        if (!out.channel_known(m.channel_id, channels)) {
          throw ParseError("Message on undefined channel id " + std::to_string(m.channel_id));
        }
        items.push_back(Item{2, m.channel_id, m});
        break;
      }
      default:
        if (in.opcode < 0x80) throw ParseError(detail::opcode_name(in.opcode) + " inside a chunk");
        break;
    }
    pos += detail::kRecordHeaderSize + in.content.size();
  }
  std::uint64_t messages = 0;
  for (const auto& it : items) {
    if (it.kind == 0) out.commit_schema(schemas.at(it.id));
    if (it.kind == 1) out.commit_channel(channels.at(it.id));
    if (it.kind == 2) {
      out.commit_message(it.message);
      ++messages;
    }
  }
  return messages;
}

// Identity of a chunk record for duplicate detection (the bytes are compared too).
struct ChunkKey {
  std::uint32_t crc;
  std::uint64_t size;
  Timestamp start, end;
  auto operator<=>(const ChunkKey&) const = default;
};

}  // namespace

std::map<std::uint16_t, std::uint64_t> RecoverReport::missing_per_channel() const {
  std::map<std::uint16_t, std::uint64_t> missing;
  if (!summary_channel_messages) return missing;
  for (const auto& [id, want] : *summary_channel_messages) {
    auto it = channel_messages.find(id);
    const std::uint64_t have = it == channel_messages.end() ? 0 : it->second;
    if (have < want) missing[id] = want - have;
  }
  return missing;
}

std::uint64_t RecoverReport::lost_messages() const {
  std::uint64_t missing = 0, indexed = 0;
  for (const auto& [id, n] : missing_per_channel()) missing += n;
  for (const auto& d : dropped_chunks) {
    for (const auto& [id, times] : d.index_log_times) indexed += times.size();
  }
  return std::max(missing, indexed);
}

bool RecoverReport::data_lost() const {
  return !dropped_chunks.empty() || bad_attachments > 0 || damaged_stop || !missing_per_channel().empty() ||
         data_section_crc_ok == false;
}

std::string RecoverReport::damage_text() const {
  auto topic = [this](std::uint16_t id) {
    auto it = topics.find(id);
    return it == topics.end() ? "channel " + std::to_string(id) : it->second;
  };
  std::string s;
  for (const auto& d : dropped_chunks) {
    std::uint64_t n = 0;
    std::string per;
    for (const auto& [id, times] : d.index_log_times) {
      n += times.size();
      per += (per.empty() ? "" : ", ") + topic(id) + " " + std::to_string(times.size());
    }
    s += "dropped the chunk @ byte " + std::to_string(d.offset) + " (" + d.reason + "): log time [" +
         std::to_string(d.start_time) + ", " + std::to_string(d.end_time) + "] ns, " +
         (d.index_log_times.empty() ? std::string("message count unknown (no message index)")
                                    : std::to_string(n) + " messages (" + per + ")") +
         "\n";
  }
  for (const auto& d : duplicate_chunks) {
    s += "removed the duplicate chunk @ byte " + std::to_string(d.offset) + " (a copy of the chunk @ byte " +
         std::to_string(d.original) + "): " + std::to_string(d.messages) + " messages kept once\n";
  }
  if (bad_attachments > 0) s += "dropped " + std::to_string(bad_attachments) + " attachments (CRC mismatch)\n";
  if (damaged_stop) {
    s += "the file was finished but its data section is damaged: " + std::to_string(input_size - valid_end) +
         " bytes after the damage are lost (" + stop_reason + ")\n";
  }
  const auto missing = missing_per_channel();
  if (!missing.empty()) {
    std::uint64_t n = 0;
    std::string per;
    for (const auto& [id, k] : missing) {
      n += k;
      per += (per.empty() ? "" : ", ") + topic(id) + " " + std::to_string(k);
    }
    s += "the input's summary counts " + std::to_string(n) + " more messages than were recovered (" + per + ")\n";
  }
  if (data_section_crc_ok == false) {
    s += dropped_chunks.empty() && bad_attachments == 0
             ? "the data section CRC does not match: records outside chunks (metadata, schemas) may be damaged\n"
             : "the data section CRC does not match (the dropped records are part of it)\n";
  }
  return s;
}

RecoverReport recover(const std::filesystem::path& in_path, const std::filesystem::path& out_path,
                      const RecoverOptions& options) {
  const std::string in_name = in_path.string();
  std::error_code ec;
  if (std::filesystem::exists(out_path, ec) && std::filesystem::equivalent(in_path, out_path, ec)) {
    throw Error(in_name + ": recover() cannot write its output over its input");
  }
  const detail::MappedFile file(in_path);
  const auto buf = file.bytes();
  RecoverReport report;
  report.input_size = buf.size();
  if (buf.size() < sizeof kMagic || std::memcmp(buf.data(), kMagic, sizeof kMagic) != 0) {
    throw Error(detail::where(in_name, 0,
                              buf.size() < sizeof kMagic ? "too short to be MCAP" : "not an MCAP file (bad magic)"));
  }
  report.closed = buf.size() >= 2 * sizeof kMagic &&
                  std::memcmp(buf.data() + buf.size() - sizeof kMagic, kMagic, sizeof kMagic) == 0;
  // The input's own counts, trusted only when its summary CRC checks out.
  try {
    const Reader r(in_path);
    if (r.has_summary() && r.statistics() && r.footer() && r.footer()->summary_crc != 0) {
      report.summary_channel_messages = r.statistics()->channel_message_counts;
    } else {
      report.summary_problem = r.has_summary() ? "the summary has no Statistics or no CRC" : r.summary_problem();
    }
    for (const auto& [id, c] : r.channels()) report.topics[id] = c.topic;
  } catch (const Error& e) {
    report.summary_problem = e.what();
  }

  std::uint64_t pos = sizeof kMagic;
  RecordRef rec;
  Header header;
  bool header_ok = false;
  if (detail::next_record(buf, pos, rec) == RecordStatus::ok &&
      rec.opcode == static_cast<std::uint8_t>(Opcode::header)) {
    try {
      header = detail::parse_header(rec.content);
      header_ok = true;
      pos += detail::kRecordHeaderSize + rec.content.size();
    } catch (const ParseError&) {
    }
  }

  WriterOptions wo;
  wo.profile = header.profile;
  wo.library = header.library.empty() ? "sa::mcap recover" : header.library + " (recovered by sa::mcap)";
  wo.compression = options.compression;
  wo.chunk_size = options.chunk_size;
  Writer w;
  w.open(out_path, wo);
  Rebuilder out(w, out_path.string());
  Bytes scratch;

  // Chunks kept so far by identity, for spotting repeats; input byte ranges of the
  // repeats and their message indexes, left out of the second data CRC check.
  std::map<ChunkKey, std::vector<std::pair<std::uint64_t, std::uint64_t>>> kept;  // key -> (offset, messages)
  std::vector<std::pair<std::uint64_t, std::uint64_t>> repeat_ranges;
  bool index_owner = false;  // the next MessageIndex records belong to the last dropped chunk
  bool in_repeat = false;               // MessageIndex records after a repeat extend its range

  auto stop = [&](std::uint64_t at, const std::string& why) {
    report.valid_end = at;
    report.stop_reason = detail::where(in_name, at, why);
  };

  if (!header_ok) {
    stop(pos, "Header record is missing, truncated or malformed");
  } else {
    for (;;) {
      const RecordStatus st = detail::next_record(buf, pos, rec);
      if (st == RecordStatus::end) {
        stop(pos, "file ends without DataEnd (truncated at a record boundary)");
        break;
      }
      if (st == RecordStatus::truncated_header) {
        stop(pos, "record header is cut off (" + std::to_string(buf.size() - pos) + " of 9 bytes)");
        break;
      }
      if (st == RecordStatus::truncated_content) {
        stop(pos, "record (" + detail::opcode_name(static_cast<std::uint8_t>(buf[pos])) +
                      ") is cut off: " + std::to_string(buf.size() - pos - detail::kRecordHeaderSize) + " of " +
                      std::to_string(detail::load_u64(buf.data() + pos + 1)) + " content bytes present");
        break;
      }
      const std::uint64_t next = pos + detail::kRecordHeaderSize + rec.content.size();
      const auto opcode = static_cast<Opcode>(rec.opcode);
      if (opcode != Opcode::message_index) {
        index_owner = false;
        in_repeat = false;
      }
      bool done = false;
      try {
        switch (opcode) {
          case Opcode::schema: {
            const Schema s = detail::parse_schema(rec.content);
            if (s.id != 0) {
              out.check_schema(s, {});
              out.commit_schema(s);
            }
            break;
          }
          case Opcode::channel: {
            const Channel c = detail::parse_channel(rec.content);
            out.check_channel(c, {}, {});
            out.commit_channel(c);
            break;
          }
          case Opcode::message: {
            const auto m = detail::parse_message(rec.content);
            if (!out.channel_known(m.channel_id, {})) {
              throw ParseError("Message on undefined channel id " + std::to_string(m.channel_id));
            }
            out.commit_message(m);
            break;
          }
          case Opcode::chunk: {
            detail::ChunkRecord ch;
            try {
              ch = detail::parse_chunk(rec.content);
            } catch (const ParseError& e) {
              report.dropped_chunks.push_back(DroppedChunk{pos, std::string("malformed Chunk: ") + e.what(), 0, 0, {}});
              index_owner = true;
              break;
            }
            const ChunkKey key{ch.uncompressed_crc, rec.content.size(), ch.message_start_time, ch.message_end_time};
            auto& same = kept[key];
            const auto original = std::find_if(same.begin(), same.end(), [&](const auto& k) {
              return std::memcmp(buf.data() + k.first, buf.data() + pos, next - pos) == 0;
            });
            if (original != same.end()) {
              report.duplicate_chunks.push_back(DuplicateChunk{pos, original->first, original->second});
              report.duplicate_messages += original->second;
              repeat_ranges.emplace_back(pos, next);
              in_repeat = true;
              break;
            }
            try {
              same.emplace_back(pos, recover_chunk(ch, out, scratch));
              ++report.chunks;
            } catch (const ParseError& e) {
              // Framing is intact: skip it, keep what its index says it held, go on.
              report.dropped_chunks.push_back(
                  DroppedChunk{pos, e.what(), ch.message_start_time, ch.message_end_time, {}});
              index_owner = true;
            }
            break;
          }
          case Opcode::message_index:
            // Rebuilt by the writer; after a dropped chunk it says what was lost.
            if (in_repeat) repeat_ranges.back().second = next;
            if (index_owner) {
              std::vector<MessageIndexEntry> entries;
              try {
                const std::uint16_t id = detail::parse_message_index(rec.content, entries);
                auto& times = report.dropped_chunks.back().index_log_times[id];
                for (const auto& e : entries) times.push_back(e.log_time);
              } catch (const ParseError&) {
              }
            }
            break;
          case Opcode::attachment: {
            bool crc_ok = false;
            Attachment a;
            try {
              a = detail::parse_attachment(rec.content, &crc_ok);
            } catch (const ParseError&) {
              crc_ok = false;
            }
            if (crc_ok) {
              w.add_attachment(a);
              ++report.attachments;
            } else {
              ++report.bad_attachments;
            }
            break;
          }
          case Opcode::metadata: {
            const Metadata md = detail::parse_metadata(rec.content);
            w.add_metadata(md.name, md.metadata);
            ++report.metadata;
            break;
          }
          case Opcode::data_end: {
            report.data_end_found = true;
            const std::uint32_t want = detail::parse_data_end(rec.content);
            if (want != 0) {
              bool ok = detail::crc32(buf.first(pos)) == want;
              if (!ok && !repeat_ranges.empty()) {
                // Repeats inserted into an intact file: the rest still has the original CRC.
                std::uint32_t crc = 0;
                std::uint64_t from = 0;
                for (const auto& [a, b] : repeat_ranges) {
                  crc = detail::crc32(buf.subspan(from, a - from), crc);
                  from = b;
                }
                ok = detail::crc32(buf.subspan(from, pos - from), crc) == want;
              }
              report.data_section_crc_ok = ok;
            }
            stop(next, "DataEnd reached");
            done = true;
            break;
          }
          default:
            if (rec.opcode >= 0x80) break;  // application extension record: skip
            stop(pos, detail::opcode_name(rec.opcode) + " record where the data section should continue");
            done = true;
            break;
        }
      } catch (const ParseError& e) {
        stop(pos, "malformed " + detail::opcode_name(rec.opcode) + " record: " + e.what());
        done = true;
      }
      if (done) break;
      pos = next;
    }
  }

  const Statistics s = w.statistics();
  for (const auto& [id, c] : out.channels()) report.topics[id] = c.topic;
  w.close();
  report.messages = s.message_count;
  report.schemas = s.schema_count;
  report.channels = s.channel_count;
  report.channel_messages = s.channel_message_counts;
  report.bad_chunks = report.dropped_chunks.size();
  report.truncated_bytes = report.data_end_found ? 0 : report.input_size - report.valid_end;
  // A crash leaves a file cut anywhere (or zero-filled after a power loss); a finished
  // file whose scan stops before DataEnd lost everything after the damage.
  report.damaged_stop = !report.data_end_found && report.closed;
  return report;
}

}  // namespace sa::mcap
