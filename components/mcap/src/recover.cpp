#include "sa/mcap/recover.hpp"

#include <cstring>
#include <map>
#include <system_error>

#include "file.hpp"
#include "sa/mcap/writer.hpp"
#include "wire.hpp"

namespace sa::mcap {

using detail::ParseError;
using detail::RecordRef;
using detail::RecordStatus;

namespace {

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
void recover_chunk(const RecordRef& rec, Rebuilder& out, Bytes& scratch) {
  const detail::ChunkRecord ch = detail::parse_chunk(rec.content);
  const auto records = detail::chunk_records(ch, scratch);
  if (ch.uncompressed_crc != 0) {
    const std::uint32_t crc = detail::crc32(records);
    if (crc != ch.uncompressed_crc) throw ParseError("chunk CRC mismatch");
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
  for (const auto& it : items) {
    if (it.kind == 0) out.commit_schema(schemas.at(it.id));
    if (it.kind == 1) out.commit_channel(channels.at(it.id));
    if (it.kind == 2) out.commit_message(it.message);
  }
}

}  // namespace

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
      bool done = false;
      try {
        switch (static_cast<Opcode>(rec.opcode)) {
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
          case Opcode::chunk:
            try {
              recover_chunk(rec, out, scratch);
              ++report.chunks;
            } catch (const ParseError&) {
              ++report.bad_chunks;  // framing is intact: skip it and go on
            }
            break;
          case Opcode::message_index:
            break;  // rebuilt by the writer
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
          case Opcode::data_end:
            report.data_end_found = true;
            stop(next, "DataEnd reached");
            done = true;
            break;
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
  w.close();
  report.messages = s.message_count;
  report.schemas = s.schema_count;
  report.channels = s.channel_count;
  report.truncated_bytes = report.data_end_found ? 0 : report.input_size - report.valid_end;
  return report;
}

}  // namespace sa::mcap
