#include "sa/mcap/recover.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>
#include <optional>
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

// The input's own counts, trusted only when its summary CRC checks out, and its topics.
void read_input_summary(const std::filesystem::path& in_path, RecoverReport& report) {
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
}

// The Header record after the magic; advances `pos` past it. Nullopt if it is missing or bad.
std::optional<Header> read_header(std::span<const std::byte> buf, std::uint64_t& pos) {
  RecordRef rec;
  if (detail::next_record(buf, pos, rec) != RecordStatus::ok ||
      rec.opcode != static_cast<std::uint8_t>(Opcode::header)) {
    return std::nullopt;
  }
  try {
    Header header = detail::parse_header(rec.content);
    pos += detail::kRecordHeaderSize + rec.content.size();
    return header;
  } catch (const ParseError&) {
    return std::nullopt;
  }
}

// The data section, record by record, into the writer: what is sound is kept, a damaged
// chunk is dropped (with what its index says it held), the scan stops at DataEnd or at
// damage that breaks the framing.
class DataScan {
 public:
  DataScan(std::span<const std::byte> buf, const std::string& in_name, RecoverReport& report, Writer& w,
           Rebuilder& out)
      : buf_(buf), in_name_(in_name), report_(report), w_(w), out_(out) {}

  void stop(std::uint64_t at, const std::string& why) {
    report_.valid_end = at;
    report_.stop_reason = detail::where(in_name_, at, why);
  }

  void run(std::uint64_t pos) {
    RecordRef rec;
    for (;;) {
      if (!next_record(pos, rec)) return;
      const std::uint64_t next = pos + detail::kRecordHeaderSize + rec.content.size();
      const auto opcode = static_cast<Opcode>(rec.opcode);
      if (opcode != Opcode::message_index) {
        index_owner_ = false;
        in_repeat_ = false;
      }
      bool done = false;
      try {
        done = record(rec, pos, next);
      } catch (const ParseError& e) {
        stop(pos, "malformed " + detail::opcode_name(rec.opcode) + " record: " + e.what());
        done = true;
      }
      if (done) return;
      pos = next;
    }
  }

 private:
  // False (with the stop recorded) if the framing ends at `pos`.
  bool next_record(std::uint64_t pos, RecordRef& rec) {
    const RecordStatus st = detail::next_record(buf_, pos, rec);
    if (st == RecordStatus::end) {
      stop(pos, "file ends without DataEnd (truncated at a record boundary)");
      return false;
    }
    if (st == RecordStatus::truncated_header) {
      stop(pos, "record header is cut off (" + std::to_string(buf_.size() - pos) + " of 9 bytes)");
      return false;
    }
    if (st == RecordStatus::truncated_content) {
      stop(pos, "record (" + detail::opcode_name(static_cast<std::uint8_t>(buf_[pos])) +
                    ") is cut off: " + std::to_string(buf_.size() - pos - detail::kRecordHeaderSize) + " of " +
                    std::to_string(detail::load_u64(buf_.data() + pos + 1)) + " content bytes present");
      return false;
    }
    return true;
  }

  // The record at `pos` (the next one at `next`); true if the scan ends here.
  bool record(const RecordRef& rec, std::uint64_t pos, std::uint64_t next) {
    switch (static_cast<Opcode>(rec.opcode)) {
      case Opcode::schema: {
        const Schema s = detail::parse_schema(rec.content);
        if (s.id != 0) {
          out_.check_schema(s, {});
          out_.commit_schema(s);
        }
        return false;
      }
      case Opcode::channel: {
        const Channel c = detail::parse_channel(rec.content);
        out_.check_channel(c, {}, {});
        out_.commit_channel(c);
        return false;
      }
      case Opcode::message: {
        const auto m = detail::parse_message(rec.content);
        if (!out_.channel_known(m.channel_id, {})) {
          throw ParseError("Message on undefined channel id " + std::to_string(m.channel_id));
        }
        out_.commit_message(m);
        return false;
      }
      case Opcode::chunk:
        chunk(rec, pos, next);
        return false;
      case Opcode::message_index:
        message_index(rec, next);
        return false;
      case Opcode::attachment:
        attachment(rec);
        return false;
      case Opcode::metadata: {
        const Metadata md = detail::parse_metadata(rec.content);
        w_.add_metadata(md.name, md.metadata);
        ++report_.metadata;
        return false;
      }
      case Opcode::data_end:
        data_end(rec, pos);
        stop(next, "DataEnd reached");
        return true;
      default:
        if (rec.opcode >= 0x80) return false;  // application extension record: skip
        stop(pos, detail::opcode_name(rec.opcode) + " record where the data section should continue");
        return true;
    }
  }

  void chunk(const RecordRef& rec, std::uint64_t pos, std::uint64_t next) {
    detail::ChunkRecord ch;
    try {
      ch = detail::parse_chunk(rec.content);
    } catch (const ParseError& e) {
      report_.dropped_chunks.push_back(DroppedChunk{pos, std::string("malformed Chunk: ") + e.what(), 0, 0, {}});
      index_owner_ = true;
      return;
    }
    const ChunkKey key{ch.uncompressed_crc, rec.content.size(), ch.message_start_time, ch.message_end_time};
    auto& same = kept_[key];
    const auto original = std::find_if(same.begin(), same.end(), [&](const auto& k) {
      return std::memcmp(buf_.data() + k.first, buf_.data() + pos, next - pos) == 0;
    });
    if (original != same.end()) {
      report_.duplicate_chunks.push_back(DuplicateChunk{pos, original->first, original->second});
      report_.duplicate_messages += original->second;
      repeat_ranges_.emplace_back(pos, next);
      in_repeat_ = true;
      return;
    }
    try {
      same.emplace_back(pos, recover_chunk(ch, out_, scratch_));
      ++report_.chunks;
    } catch (const ParseError& e) {
      // Framing is intact: skip it, keep what its index says it held, go on.
      report_.dropped_chunks.push_back(DroppedChunk{pos, e.what(), ch.message_start_time, ch.message_end_time, {}});
      index_owner_ = true;
    }
  }

  // Rebuilt by the writer; after a dropped chunk it says what was lost.
  void message_index(const RecordRef& rec, std::uint64_t next) {
    if (in_repeat_) repeat_ranges_.back().second = next;
    if (!index_owner_) return;
    std::vector<MessageIndexEntry> entries;
    try {
      const std::uint16_t id = detail::parse_message_index(rec.content, entries);
      auto& times = report_.dropped_chunks.back().index_log_times[id];
      for (const auto& e : entries) times.push_back(e.log_time);
    } catch (const ParseError&) {
    }
  }

  void attachment(const RecordRef& rec) {
    bool crc_ok = false;
    Attachment a;
    try {
      a = detail::parse_attachment(rec.content, &crc_ok);
    } catch (const ParseError&) {
      crc_ok = false;
    }
    if (crc_ok) {
      w_.add_attachment(a);
      ++report_.attachments;
    } else {
      ++report_.bad_attachments;
    }
  }

  void data_end(const RecordRef& rec, std::uint64_t pos) {
    report_.data_end_found = true;
    const std::uint32_t want = detail::parse_data_end(rec.content);
    if (want == 0) return;
    bool ok = detail::crc32(buf_.first(pos)) == want;
    if (!ok && !repeat_ranges_.empty()) {
      // Repeats inserted into an intact file: the rest still has the original CRC.
      std::uint32_t crc = 0;
      std::uint64_t from = 0;
      for (const auto& [a, b] : repeat_ranges_) {
        crc = detail::crc32(buf_.subspan(from, a - from), crc);
        from = b;
      }
      ok = detail::crc32(buf_.subspan(from, pos - from), crc) == want;
    }
    report_.data_section_crc_ok = ok;
  }

  std::span<const std::byte> buf_;
  const std::string& in_name_;
  RecoverReport& report_;
  Writer& w_;
  Rebuilder& out_;
  Bytes scratch_;
  // Chunks kept so far by identity, for spotting repeats; input byte ranges of the
  // repeats and their message indexes, left out of the second data CRC check.
  std::map<ChunkKey, std::vector<std::pair<std::uint64_t, std::uint64_t>>> kept_;  // key -> (offset, messages)
  std::vector<std::pair<std::uint64_t, std::uint64_t>> repeat_ranges_;
  bool index_owner_ = false;  // the next MessageIndex records belong to the last dropped chunk
  bool in_repeat_ = false;    // MessageIndex records after a repeat extend its range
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
  read_input_summary(in_path, report);

  std::uint64_t pos = sizeof kMagic;
  const std::optional<Header> header_read = read_header(buf, pos);
  const Header header = header_read.value_or(Header{});
  WriterOptions wo;
  wo.profile = header.profile;
  wo.library = header.library.empty() ? "sa::mcap recover" : header.library + " (recovered by sa::mcap)";
  wo.compression = options.compression;
  wo.chunk_size = options.chunk_size;
  Writer w;
  w.open(out_path, wo);
  Rebuilder out(w, out_path.string());
  DataScan scan(buf, in_name, report, w, out);
  if (!header_read) {
    scan.stop(pos, "Header record is missing, truncated or malformed");
  } else {
    scan.run(pos);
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
