#include "sa/mcap/reader.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <queue>
#include <set>
#include <unordered_map>

#include "file.hpp"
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

bool in_bounds(std::uint64_t offset, std::uint64_t length, std::uint64_t size) noexcept {
  return offset <= size && length <= size - offset;
}

}  // namespace

std::string VerifyReport::to_string() const {
  if (failures.empty()) return "ok";
  std::string s;
  for (const auto& f : failures) {
    s += f.what + " @ byte " + std::to_string(f.offset) + ": " + f.detail + "\n";
  }
  return s;
}

struct Reader::Impl {
  std::filesystem::path path;
  std::string name;
  detail::MappedFile file;
  std::span<const std::byte> buf;
  Header header;
  std::uint64_t header_end = 0;

  bool has_summary = false;
  std::string summary_problem;
  bool summary_crc_failed = false;
  std::optional<Footer> footer;
  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  std::optional<Statistics> statistics;
  std::vector<ChunkIndex> chunk_indexes;
  std::vector<AttachmentIndex> attachment_indexes;
  std::vector<MetadataIndex> metadata_indexes;
  std::vector<SummaryOffset> summary_offsets;

  explicit Impl(const std::filesystem::path& p) : path(p), name(p.string()), file(p), buf(file.bytes()) {}

  struct Verifier;

  [[noreturn]] void fail(std::uint64_t offset, const std::string& what) const {
    throw Error(detail::where(name, offset, what));
  }

  void open() {
    if (buf.size() < sizeof kMagic) {
      fail(0, "file is " + std::to_string(buf.size()) + " bytes, too short to be MCAP");
    }
    if (std::memcmp(buf.data(), kMagic, sizeof kMagic) != 0) fail(0, "not an MCAP file (bad magic)");
    RecordRef rec;
    const RecordStatus st = detail::next_record(buf, sizeof kMagic, rec);
    if (st != RecordStatus::ok) fail(sizeof kMagic, "Header record is truncated");
    if (rec.opcode != static_cast<std::uint8_t>(Opcode::header)) {
      fail(sizeof kMagic, "first record is " + detail::opcode_name(rec.opcode) + ", expected Header");
    }
    try {
      header = detail::parse_header(rec.content);
    } catch (const ParseError& e) {
      fail(sizeof kMagic, std::string("malformed Header: ") + e.what());
    }
    header_end = sizeof kMagic + detail::kRecordHeaderSize + rec.content.size();
    load_summary();
  }

  void load_summary() {
    try {
      parse_summary();
      has_summary = true;
    } catch (const ParseError& e) {
      summary_problem = e.what();
      has_summary = false;
      schemas.clear();
      channels.clear();
      statistics.reset();
      chunk_indexes.clear();
      attachment_indexes.clear();
      metadata_indexes.clear();
      summary_offsets.clear();
    }
  }

  // Throws ParseError with the reason the summary cannot be used.
  void parse_summary() {
    const std::uint64_t size = buf.size();
    if (size < header_end + detail::kFooterRecordSize + sizeof kMagic) {
      throw ParseError("no Footer: file ends " + std::to_string(size - header_end) +
                       " bytes after the Header (truncated?)");
    }
    if (std::memcmp(buf.data() + size - sizeof kMagic, kMagic, sizeof kMagic) != 0) {
      throw ParseError("no closing magic at byte " + std::to_string(size - sizeof kMagic) + " (truncated?)");
    }
    const std::uint64_t footer_at = size - sizeof kMagic - detail::kFooterRecordSize;
    if (buf[footer_at] != std::byte{static_cast<std::uint8_t>(Opcode::footer)} ||
        detail::load_u64(buf.data() + footer_at + 1) != detail::kFooterContentSize) {
      throw ParseError("no Footer record at byte " + std::to_string(footer_at));
    }
    const Footer f =
        detail::parse_footer(buf.subspan(footer_at + detail::kRecordHeaderSize, detail::kFooterContentSize));
    footer = f;
    if (f.summary_start == 0) throw ParseError("the Footer says there is no summary section");
    if (f.summary_start < header_end || f.summary_start > footer_at) {
      throw ParseError("Footer summary_start " + std::to_string(f.summary_start) + " is outside the file body");
    }
    if (f.summary_offset_start != 0 &&
        (f.summary_offset_start < f.summary_start || f.summary_offset_start > footer_at)) {
      throw ParseError("Footer summary_offset_start " + std::to_string(f.summary_offset_start) + " is out of range");
    }
    if (f.summary_crc != 0) {
      const auto covered = buf.subspan(f.summary_start, footer_at + detail::kRecordHeaderSize + 16 - f.summary_start);
      const std::uint32_t crc = detail::crc32(covered);
      if (crc != f.summary_crc) {
        summary_crc_failed = true;
        throw ParseError("summary CRC mismatch: computed " + hex32(crc) + ", Footer says " + hex32(f.summary_crc));
      }
    }
    const auto section = buf.first(footer_at);
    std::uint64_t pos = f.summary_start;
    RecordRef rec;
    while (pos < footer_at) {
      if (detail::next_record(section, pos, rec) != RecordStatus::ok) {
        throw ParseError("summary record at byte " + std::to_string(pos) + " runs into the Footer");
      }
      try {
        switch (static_cast<Opcode>(rec.opcode)) {
          case Opcode::schema: {
            Schema s = detail::parse_schema(rec.content);
            if (s.id != 0) schemas[s.id] = std::move(s);  // id 0 is invalid and ignored (spec)
            break;
          }
          case Opcode::channel: {
            Channel c = detail::parse_channel(rec.content);
            channels[c.id] = std::move(c);
            break;
          }
          case Opcode::chunk_index:
            chunk_indexes.push_back(detail::parse_chunk_index(rec.content));
            break;
          case Opcode::attachment_index:
            attachment_indexes.push_back(detail::parse_attachment_index(rec.content));
            break;
          case Opcode::metadata_index:
            metadata_indexes.push_back(detail::parse_metadata_index(rec.content));
            break;
          case Opcode::statistics:
            if (statistics) throw ParseError("second Statistics record");
            statistics = detail::parse_statistics(rec.content);
            break;
          case Opcode::summary_offset:
            summary_offsets.push_back(detail::parse_summary_offset(rec.content));
            break;
          case Opcode::header:
          case Opcode::footer:
          case Opcode::message:
          case Opcode::chunk:
          case Opcode::message_index:
          case Opcode::attachment:
          case Opcode::metadata:
          case Opcode::data_end:
            throw ParseError(detail::opcode_name(rec.opcode) + " is not allowed in the summary");
          default:
            if (rec.opcode == 0) throw ParseError("opcode 0x00 is invalid");
            break;  // unknown/extension records are skipped
        }
      } catch (const ParseError& e) {
        throw ParseError("summary record " + detail::opcode_name(rec.opcode) + " at byte " + std::to_string(pos) +
                         ": " + e.what());
      }
      pos = rec.offset + detail::kRecordHeaderSize + rec.content.size();
    }
    std::sort(chunk_indexes.begin(), chunk_indexes.end(),
              [](const ChunkIndex& a, const ChunkIndex& b) { return a.chunk_start_offset < b.chunk_start_offset; });
    // A chunk listed twice (or overlapping another) would be read twice through the index.
    for (std::size_t i = 1; i < chunk_indexes.size(); ++i) {
      const ChunkIndex& a = chunk_indexes[i - 1];
      if (a.chunk_length > chunk_indexes[i].chunk_start_offset - a.chunk_start_offset) {
        throw ParseError("the ChunkIndex records for the chunks @ byte " + std::to_string(a.chunk_start_offset) +
                         " and @ byte " + std::to_string(chunk_indexes[i].chunk_start_offset) + " overlap");
      }
    }
  }

  // ---- chunks ---------------------------------------------------------------

  // Returns the uncompressed records of the Chunk record at `offset` (which must
  // end within `length` if given). Throws Error.
  std::span<const std::byte> load_chunk(std::uint64_t offset, std::uint64_t length, bool verify_crc,
                                        Bytes& scratch) const {
    RecordRef rec;
    if (detail::next_record(buf, offset, rec) != RecordStatus::ok) fail(offset, "Chunk record is truncated");
    if (rec.opcode != static_cast<std::uint8_t>(Opcode::chunk)) {
      fail(offset, "expected a Chunk record, found " + detail::opcode_name(rec.opcode));
    }
    if (length != 0 && detail::kRecordHeaderSize + rec.content.size() != length) {
      fail(offset, "Chunk record is " + std::to_string(detail::kRecordHeaderSize + rec.content.size()) +
                       " bytes, its ChunkIndex says " + std::to_string(length));
    }
    try {
      const detail::ChunkRecord ch = detail::parse_chunk(rec.content);
      auto records = detail::chunk_records(ch, scratch);
      if (verify_crc && ch.uncompressed_crc != 0) {
        const std::uint32_t crc = detail::crc32(records);
        if (crc != ch.uncompressed_crc) {
          fail(offset, "chunk CRC mismatch: computed " + hex32(crc) + ", record says " + hex32(ch.uncompressed_crc));
        }
      }
      return records;
    } catch (const ParseError& e) {
      fail(offset, std::string("malformed Chunk: ") + e.what());
    }
  }

  void register_schema(const RecordRef& rec, std::uint64_t at) {
    try {
      Schema s = detail::parse_schema(rec.content);
      if (s.id != 0 && schemas.find(s.id) == schemas.end()) schemas.emplace(s.id, std::move(s));
    } catch (const ParseError& e) {
      fail(at, std::string("malformed Schema: ") + e.what());
    }
  }

  void register_channel(const RecordRef& rec, std::uint64_t at) {
    try {
      Channel c = detail::parse_channel(rec.content);
      if (channels.find(c.id) == channels.end()) channels.emplace(c.id, std::move(c));
    } catch (const ParseError& e) {
      fail(at, std::string("malformed Channel: ") + e.what());
    }
  }

  // Per-read channel selection, cached by channel id.
  struct Selection {
    std::set<std::string> topics;
    std::unordered_map<std::uint16_t, bool> cache;
  };

  bool selected(Selection& sel, std::uint16_t channel_id) const {
    auto it = sel.cache.find(channel_id);
    if (it != sel.cache.end()) return it->second;
    auto ch = channels.find(channel_id);
    if (ch == channels.end()) return false;  // not known yet; do not cache
    const bool yes = sel.topics.empty() || sel.topics.count(ch->second.topic) > 0;
    sel.cache.emplace(channel_id, yes);
    return yes;
  }

  bool in_time(const ReadOptions& o, Timestamp t) const noexcept { return t >= o.start_time && t <= o.end_time; }

  // Builds the view of the Message record `rec` (inside a chunk at `chunk_offset`, or
  // at file offset `at`). Throws Error for an unknown channel or a malformed record.
  MessageView make_view(const detail::MessageRecord& m, std::uint64_t chunk_offset, std::uint64_t at) const {
    auto ch = channels.find(m.channel_id);
    if (ch == channels.end()) fail(at, "Message on unknown channel id " + std::to_string(m.channel_id));
    MessageView v;
    v.channel = &ch->second;
    if (ch->second.schema_id != 0) {
      auto s = schemas.find(ch->second.schema_id);
      if (s != schemas.end()) v.schema = &s->second;
    }
    v.sequence = m.sequence;
    v.log_time = m.log_time;
    v.publish_time = m.publish_time;
    v.data = m.data;
    v.chunk_offset = chunk_offset;
    return v;
  }

  detail::MessageRecord parse_message_at(const RecordRef& rec, std::uint64_t at) const {
    try {
      return detail::parse_message(rec.content);
    } catch (const ParseError& e) {
      fail(at, std::string("malformed Message: ") + e.what());
    }
  }

  // Walks the records of one uncompressed chunk; `on_message(rec, offset_in_chunk)`.
  template <typename F>
  void walk_chunk(std::span<const std::byte> records, std::uint64_t chunk_offset, F&& on_message) {
    std::uint64_t pos = 0;
    RecordRef rec;
    for (;;) {
      const RecordStatus st = detail::next_record(records, pos, rec);
      if (st == RecordStatus::end) return;
      if (st != RecordStatus::ok) {
        fail(chunk_offset, "record at chunk byte " + std::to_string(pos) + " runs past the chunk's records");
      }
      switch (static_cast<Opcode>(rec.opcode)) {
        case Opcode::schema:
          register_schema(rec, chunk_offset);
          break;
        case Opcode::channel:
          register_channel(rec, chunk_offset);
          break;
        case Opcode::message:
          if (!on_message(rec, pos)) return;
          break;
        default:
          if (rec.opcode < 0x80) {
            fail(chunk_offset, detail::opcode_name(rec.opcode) + " is not allowed inside a chunk");
          }
          break;
      }
      pos += detail::kRecordHeaderSize + rec.content.size();
    }
  }

  bool chunk_relevant(const ChunkIndex& ci, const ReadOptions& o, Selection& sel) const {
    if (ci.message_end_time < o.start_time || ci.message_start_time > o.end_time) return false;
    if (o.topics.empty() || ci.message_index_offsets.empty()) return true;
    for (const auto& [id, off] : ci.message_index_offsets) {
      if (selected(sel, id)) return true;
    }
    return false;
  }

  std::uint64_t read_indexed_file_order(const ReadOptions& o, Selection& sel,
                                        const std::function<bool(const MessageView&)>& cb) {
    std::uint64_t n = 0;
    bool go = true;
    Bytes scratch;
    for (const auto& ci : chunk_indexes) {
      if (!go) break;
      if (!chunk_relevant(ci, o, sel)) continue;
      if (!in_bounds(ci.chunk_start_offset, ci.chunk_length, buf.size())) {
        fail(ci.chunk_start_offset, "ChunkIndex points past the end of the file");
      }
      auto records = load_chunk(ci.chunk_start_offset, ci.chunk_length, o.verify_crc, scratch);
      walk_chunk(records, ci.chunk_start_offset, [&](const RecordRef& rec, std::uint64_t) {
        const auto m = parse_message_at(rec, ci.chunk_start_offset);
        if (!in_time(o, m.log_time) || !selected(sel, m.channel_id)) return true;
        ++n;
        go = cb(make_view(m, ci.chunk_start_offset, ci.chunk_start_offset));
        return go;
      });
    }
    return n;
  }

  std::uint64_t read_indexed_log_time(const ReadOptions& o, Selection& sel,
                                      const std::function<bool(const MessageView&)>& cb) {
    // Chunks in start-time order; a chunk is decompressed only once the next message
    // to deliver is not earlier than its start (it might hold an earlier one).
    std::vector<const ChunkIndex*> order;
    for (const auto& ci : chunk_indexes) {
      if (chunk_relevant(ci, o, sel)) order.push_back(&ci);
    }
    std::stable_sort(order.begin(), order.end(), [](const ChunkIndex* a, const ChunkIndex* b) {
      return a->message_start_time < b->message_start_time;
    });
    struct Loaded {
      Bytes scratch;
      std::span<const std::byte> records;
      std::uint64_t offset = 0;
      std::size_t pending = 0;
    };
    struct Entry {
      Timestamp log_time;
      std::uint64_t chunk_offset;
      std::uint64_t record_offset;
      std::size_t slot;
    };
    auto later = [](const Entry& a, const Entry& b) {
      if (a.log_time != b.log_time) return a.log_time > b.log_time;
      if (a.chunk_offset != b.chunk_offset) return a.chunk_offset > b.chunk_offset;
      return a.record_offset > b.record_offset;
    };
    std::priority_queue<Entry, std::vector<Entry>, decltype(later)> heap(later);
    std::vector<std::unique_ptr<Loaded>> slots;
    std::vector<std::size_t> free_slots;
    std::size_t next = 0;
    std::uint64_t n = 0;

    auto load = [&](const ChunkIndex& ci) {
      if (!in_bounds(ci.chunk_start_offset, ci.chunk_length, buf.size())) {
        fail(ci.chunk_start_offset, "ChunkIndex points past the end of the file");
      }
      std::size_t slot;
      if (!free_slots.empty()) {
        slot = free_slots.back();
        free_slots.pop_back();
      } else {
        slot = slots.size();
        slots.push_back(std::make_unique<Loaded>());
      }
      Loaded& l = *slots[slot];
      l.offset = ci.chunk_start_offset;
      l.records = load_chunk(ci.chunk_start_offset, ci.chunk_length, o.verify_crc, l.scratch);
      l.pending = 0;
      walk_chunk(l.records, l.offset, [&](const RecordRef& rec, std::uint64_t pos) {
        const auto m = parse_message_at(rec, l.offset);
        if (in_time(o, m.log_time) && selected(sel, m.channel_id)) {
          heap.push(Entry{m.log_time, l.offset, pos, slot});
          ++l.pending;
        }
        return true;
      });
      if (l.pending == 0) free_slots.push_back(slot);
    };

    for (;;) {
      if (next < order.size() && (heap.empty() || order[next]->message_start_time <= heap.top().log_time)) {
        load(*order[next++]);
        continue;
      }
      if (heap.empty()) break;
      const Entry e = heap.top();
      heap.pop();
      Loaded& l = *slots[e.slot];
      RecordRef rec;
      (void)detail::next_record(l.records, e.record_offset, rec);  // validated by walk_chunk
      const auto m = parse_message_at(rec, l.offset);
      ++n;
      const bool go = cb(make_view(m, l.offset, l.offset));
      if (--l.pending == 0) free_slots.push_back(e.slot);
      if (!go) break;
    }
    return n;
  }

  std::uint64_t read_linear(const ReadOptions& o, Selection& sel, const std::function<bool(const MessageView&)>& cb) {
    std::uint64_t n = 0;
    bool go = true;
    std::uint64_t pos = header_end;
    Bytes scratch;
    RecordRef rec;
    while (go) {
      const RecordStatus st = detail::next_record(buf, pos, rec);
      if (st != RecordStatus::ok) {
        if (o.allow_truncated) break;
        if (st == RecordStatus::end) fail(pos, "file ends without DataEnd or Footer (truncated?)");
        fail(pos, st == RecordStatus::truncated_header ? "record header is truncated"
                                                       : "record runs past the end of the file (truncated?)");
      }
      const std::uint64_t at = pos;
      pos += detail::kRecordHeaderSize + rec.content.size();
      switch (static_cast<Opcode>(rec.opcode)) {
        case Opcode::schema:
          register_schema(rec, at);
          break;
        case Opcode::channel:
          register_channel(rec, at);
          break;
        case Opcode::message: {
          const auto m = parse_message_at(rec, at);
          if (in_time(o, m.log_time) && selected(sel, m.channel_id)) {
            ++n;
            go = cb(make_view(m, 0, at));
          }
          break;
        }
        case Opcode::chunk: {
          // Cheap skip by the chunk's time range before decompressing.
          try {
            const auto ch = detail::parse_chunk(rec.content);
            if (ch.message_end_time < o.start_time || ch.message_start_time > o.end_time) break;
          } catch (const ParseError& e) {
            fail(at, std::string("malformed Chunk: ") + e.what());
          }
          auto records = load_chunk(at, 0, o.verify_crc, scratch);
          walk_chunk(records, at, [&](const RecordRef& r, std::uint64_t) {
            const auto m = parse_message_at(r, at);
            if (!in_time(o, m.log_time) || !selected(sel, m.channel_id)) return true;
            ++n;
            go = cb(make_view(m, at, at));
            return go;
          });
          break;
        }
        case Opcode::data_end:
        case Opcode::footer:
          return n;
        case Opcode::header:
          fail(at, "second Header record");
        default:
          if (rec.opcode == 0) {
            if (o.allow_truncated) return n;
            fail(at, "invalid opcode 0x00");
          }
          break;  // indexes, attachments, metadata, summary records, extensions
      }
    }
    return n;
  }
};

Reader::Reader(const std::filesystem::path& path) : impl_(std::make_unique<Impl>(path)) { impl_->open(); }
Reader::~Reader() = default;

const std::filesystem::path& Reader::path() const noexcept { return impl_->path; }
std::uint64_t Reader::file_size() const noexcept { return impl_->buf.size(); }
const Header& Reader::header() const noexcept { return impl_->header; }
bool Reader::has_summary() const noexcept { return impl_->has_summary; }
const std::string& Reader::summary_problem() const noexcept { return impl_->summary_problem; }
const std::optional<Footer>& Reader::footer() const noexcept { return impl_->footer; }
const std::map<std::uint16_t, Schema>& Reader::schemas() const noexcept { return impl_->schemas; }
const std::map<std::uint16_t, Channel>& Reader::channels() const noexcept { return impl_->channels; }
const std::optional<Statistics>& Reader::statistics() const noexcept { return impl_->statistics; }
const std::vector<ChunkIndex>& Reader::chunk_indexes() const noexcept { return impl_->chunk_indexes; }
const std::vector<AttachmentIndex>& Reader::attachment_indexes() const noexcept { return impl_->attachment_indexes; }
const std::vector<MetadataIndex>& Reader::metadata_indexes() const noexcept { return impl_->metadata_indexes; }
const std::vector<SummaryOffset>& Reader::summary_offsets() const noexcept { return impl_->summary_offsets; }

Attachment Reader::read_attachment(const AttachmentIndex& index) const {
  const Impl& m = *impl_;
  RecordRef rec;
  if (!in_bounds(index.offset, index.length, m.buf.size()) ||
      detail::next_record(m.buf, index.offset, rec) != RecordStatus::ok ||
      rec.opcode != static_cast<std::uint8_t>(Opcode::attachment)) {
    m.fail(index.offset, "AttachmentIndex \"" + index.name + "\" does not point at an Attachment record");
  }
  try {
    bool crc_ok = false;
    Attachment a = detail::parse_attachment(rec.content, &crc_ok);
    if (!crc_ok) m.fail(index.offset, "attachment \"" + a.name + "\" CRC mismatch");
    return a;
  } catch (const ParseError& e) {
    m.fail(index.offset, std::string("malformed Attachment: ") + e.what());
  }
}

Metadata Reader::read_metadata(const MetadataIndex& index) const {
  const Impl& m = *impl_;
  RecordRef rec;
  if (!in_bounds(index.offset, index.length, m.buf.size()) ||
      detail::next_record(m.buf, index.offset, rec) != RecordStatus::ok ||
      rec.opcode != static_cast<std::uint8_t>(Opcode::metadata)) {
    m.fail(index.offset, "MetadataIndex \"" + index.name + "\" does not point at a Metadata record");
  }
  try {
    return detail::parse_metadata(rec.content);
  } catch (const ParseError& e) {
    m.fail(index.offset, std::string("malformed Metadata: ") + e.what());
  }
}

std::uint64_t Reader::read_messages(const ReadOptions& options,
                                    const std::function<bool(const MessageView&)>& on_message) {
  Impl& m = *impl_;
  Impl::Selection sel;
  sel.topics.insert(options.topics.begin(), options.topics.end());
  // Indexed only if the index can hold every message: chunk indexes present, or a
  // summary whose statistics say there are no messages at all.
  const bool indexed = options.use_summary && m.has_summary &&
                       (!m.chunk_indexes.empty() || (m.statistics && m.statistics->message_count == 0));
  if (options.order == ReadOrder::log_time) {
    if (!indexed) {
      m.fail(0, "log-time order needs a chunk index, and this file has none usable (" +
                    (m.summary_problem.empty() ? std::string("no ChunkIndex records") : m.summary_problem) +
                    "); read in file order or recover() the file first");
    }
    return m.read_indexed_log_time(options, sel, on_message);
  }
  if (indexed) return m.read_indexed_file_order(options, sel, on_message);
  return m.read_linear(options, sel, on_message);
}

// Reader::verify() in steps: the data section record by record, then the summary
// against what the data section holds. Collects failures; throws nothing.
struct Reader::Impl::Verifier {
  struct ChunkFound {
    std::uint64_t length;
    detail::ChunkRecord header;
  };
  // A message of the last chunk, for checking the MessageIndex records after it.
  struct Msg {
    std::uint16_t channel;
    Timestamp log_time;
  };

  explicit Verifier(const Impl& impl) : m(impl) {}

  const Impl& m;
  VerifyReport r;
  std::map<std::uint64_t, ChunkFound> chunks_found;
  std::map<std::uint64_t, std::uint16_t> message_indexes_found;  // offset -> channel
  std::map<std::uint16_t, std::uint64_t> per_channel;
  std::map<std::uint64_t, Msg> chunk_msgs;
  std::map<std::uint16_t, std::uint64_t> chunk_counts;
  std::set<std::uint16_t> chunk_indexed;
  std::uint64_t last_chunk = 0;
  bool in_index_run = false;
  // Chunks by (CRC, size) for spotting byte-identical repeats.
  std::map<std::pair<std::uint32_t, std::uint64_t>, std::vector<std::uint64_t>> seen_chunks;
  Bytes scratch;

  void failure(std::string what, std::uint64_t at, std::string detail) {
    r.failures.push_back(VerifyReport::Failure{std::move(what), at, std::move(detail)});
  }

  void check_summary_present() {
    if (m.footer && m.footer->summary_crc != 0) r.summary_crc_checked = true;
    if (!m.has_summary) {
      failure(m.summary_crc_failed ? "summary CRC" : "summary", m.footer ? m.footer->summary_start : m.buf.size(),
              m.summary_problem);
    }
  }

  void end_index_run() {
    if (in_index_run) {
      for (const auto& [ch, count] : chunk_counts) {
        if (chunk_indexed.count(ch) == 0) {
          failure("message index", last_chunk,
                  "no MessageIndex after the chunk for channel " + std::to_string(ch) + " (" + std::to_string(count) +
                      " messages)");
        }
      }
    }
    in_index_run = false;
  }

  void check_data_section() {
    std::uint64_t pos = m.header_end;
    RecordRef rec;
    bool ended = false;
    while (!ended) {
      const RecordStatus st = detail::next_record(m.buf, pos, rec);
      if (st != RecordStatus::ok) {
        failure("structure", pos, st == RecordStatus::end ? "file ends without DataEnd or Footer" : "record is truncated");
        break;
      }
      const std::uint64_t at = pos;
      pos += detail::kRecordHeaderSize + rec.content.size();
      if (rec.opcode != static_cast<std::uint8_t>(Opcode::message_index)) end_index_run();
      try {
        ended = check_record(rec, at, pos);
      } catch (const ParseError& e) {
        failure("record", at, "malformed " + detail::opcode_name(rec.opcode) + ": " + e.what());
      }
    }
    end_index_run();
  }

  // The record at `at` (the next one starts at `next`); true if the data section ends here.
  bool check_record(const RecordRef& rec, std::uint64_t at, std::uint64_t next) {
    switch (static_cast<Opcode>(rec.opcode)) {
      case Opcode::chunk:
        check_chunk(rec, at, next);
        return false;
      case Opcode::message_index:
        check_message_index(rec, at);
        return false;
      case Opcode::message: {
        const std::uint16_t id = detail::parse_message(rec.content).channel_id;
        ++per_channel[id];
        ++r.channel_messages[id];
        ++r.messages_checked;
        return false;
      }
      case Opcode::attachment: {
        bool ok = false;
        const Attachment a = detail::parse_attachment(rec.content, &ok);
        if (!ok) failure("attachment CRC", at, "attachment \"" + a.name + "\"");
        return false;
      }
      case Opcode::schema:
        (void)detail::parse_schema(rec.content);
        return false;
      case Opcode::channel:
        (void)detail::parse_channel(rec.content);
        return false;
      case Opcode::metadata:
        (void)detail::parse_metadata(rec.content);
        return false;
      case Opcode::data_end:
        check_data_end(rec, at, next);
        return true;
      case Opcode::footer:
        failure("structure", at, "Footer without a DataEnd record before it");
        return true;
      default:
        if (rec.opcode == 0 || rec.opcode < 0x80) {
          failure("structure", at, detail::opcode_name(rec.opcode) + " is not allowed in the data section");
          return true;
        }
        return false;
    }
  }

  void check_chunk(const RecordRef& rec, std::uint64_t at, std::uint64_t next) {
    ++r.chunks_checked;
    last_chunk = at;
    chunk_msgs.clear();
    chunk_counts.clear();
    chunk_indexed.clear();
    const auto ch = detail::parse_chunk(rec.content);
    chunks_found[at] = ChunkFound{detail::kRecordHeaderSize + rec.content.size(), ch};
    auto& same = seen_chunks[{ch.uncompressed_crc, rec.content.size()}];
    const auto original = std::find_if(same.begin(), same.end(), [&](std::uint64_t o) {
      return std::memcmp(m.buf.data() + o, m.buf.data() + at, next - at) == 0;
    });
    const bool repeat = original != same.end();
    if (repeat) {
      ++r.duplicate_chunks;
      failure("duplicate chunk", at, "byte-identical to the chunk @ byte " + std::to_string(*original));
    } else {
      same.push_back(at);
    }
    std::span<const std::byte> records;
    try {
      records = detail::chunk_records(ch, scratch);
    } catch (const ParseError& e) {
      failure("chunk decompression", at, e.what());
      return;
    }
    bool trusted = !repeat;
    if (ch.uncompressed_crc != 0) {
      const std::uint32_t crc = detail::crc32(records);
      if (crc != ch.uncompressed_crc) {
        failure("chunk CRC", at, "computed " + hex32(crc) + ", record says " + hex32(ch.uncompressed_crc));
        trusted = false;
      }
    }
    check_chunk_messages(ch, records, at, trusted);
  }

  // The messages inside a chunk; `trusted`: counted in channel_messages.
  void check_chunk_messages(const detail::ChunkRecord& ch, std::span<const std::byte> records, std::uint64_t at,
                            bool trusted) {
    std::uint64_t p = 0;
    RecordRef in;
    Timestamp lo = std::numeric_limits<Timestamp>::max();
    Timestamp hi = 0;
    for (;;) {
      const RecordStatus s2 = detail::next_record(records, p, in);
      if (s2 == RecordStatus::end) break;
      if (s2 != RecordStatus::ok) {
        failure("chunk records", at, "record at chunk byte " + std::to_string(p) + " is truncated");
        break;
      }
      if (in.opcode == static_cast<std::uint8_t>(Opcode::message)) {
        const auto msg = detail::parse_message(in.content);
        chunk_msgs[p] = Msg{msg.channel_id, msg.log_time};
        ++chunk_counts[msg.channel_id];
        ++per_channel[msg.channel_id];
        if (trusted) ++r.channel_messages[msg.channel_id];
        ++r.messages_checked;
        lo = std::min(lo, msg.log_time);
        hi = std::max(hi, msg.log_time);
      }
      p += detail::kRecordHeaderSize + in.content.size();
    }
    if (!chunk_msgs.empty() && (lo != ch.message_start_time || hi != ch.message_end_time)) {
      failure("chunk times", at,
              "messages span [" + std::to_string(lo) + ", " + std::to_string(hi) + "], chunk says [" +
                  std::to_string(ch.message_start_time) + ", " + std::to_string(ch.message_end_time) + "]");
    }
  }

  void check_message_index(const RecordRef& rec, std::uint64_t at) {
    std::vector<MessageIndexEntry> entries;
    const std::uint16_t ch = detail::parse_message_index(rec.content, entries);
    message_indexes_found[at] = ch;
    in_index_run = true;
    chunk_indexed.insert(ch);
    if (entries.size() != chunk_counts[ch]) {
      failure("message index", at,
              "channel " + std::to_string(ch) + " has " + std::to_string(entries.size()) + " entries, the chunk has " +
                  std::to_string(chunk_counts[ch]) + " messages");
    }
    for (const auto& e : entries) {
      auto it = chunk_msgs.find(e.offset);
      if (it == chunk_msgs.end() || it->second.channel != ch || it->second.log_time != e.log_time) {
        failure("message index", at,
                "entry (log_time " + std::to_string(e.log_time) + ", offset " + std::to_string(e.offset) +
                    ") does not match a message of channel " + std::to_string(ch));
        break;
      }
    }
  }

  void check_data_end(const RecordRef& rec, std::uint64_t at, std::uint64_t next) {
    const std::uint32_t want = detail::parse_data_end(rec.content);
    if (want != 0) {
      r.data_section_crc_checked = true;
      const std::uint32_t crc = detail::crc32(m.buf.first(at));
      if (crc != want) failure("data section CRC", at, "computed " + hex32(crc) + ", DataEnd says " + hex32(want));
    }
    if (m.footer && m.footer->summary_start != 0 && m.footer->summary_start != next) {
      failure("structure", at,
              "summary_start " + std::to_string(m.footer->summary_start) + " is not right after DataEnd (" +
                  std::to_string(next) + ")");
    }
  }

  void check_chunk_indexes() {
    for (const auto& ci : m.chunk_indexes) {
      auto it = chunks_found.find(ci.chunk_start_offset);
      if (it == chunks_found.end()) {
        failure("chunk index", ci.chunk_start_offset, "no Chunk record at this offset");
        continue;
      }
      const auto& f = it->second;
      if (f.length != ci.chunk_length || f.header.compression != ci.compression ||
          f.header.records.size() != ci.compressed_size || f.header.uncompressed_size != ci.uncompressed_size ||
          f.header.message_start_time != ci.message_start_time || f.header.message_end_time != ci.message_end_time) {
        failure("chunk index", ci.chunk_start_offset, "ChunkIndex fields differ from the Chunk record");
      }
      for (const auto& [ch, off] : ci.message_index_offsets) {
        auto mi = message_indexes_found.find(off);
        if (mi == message_indexes_found.end() || mi->second != ch) {
          failure("chunk index", ci.chunk_start_offset,
                  "message_index_offsets[" + std::to_string(ch) + "] = " + std::to_string(off) +
                      " is not a MessageIndex of that channel");
        }
      }
    }
    if (m.chunk_indexes.size() != chunks_found.size() && !m.chunk_indexes.empty()) {
      failure("chunk index", m.footer->summary_start,
              std::to_string(m.chunk_indexes.size()) + " ChunkIndex records for " +
                  std::to_string(chunks_found.size()) + " chunks");
    }
  }

  void check_statistics() {
    const auto& s = *m.statistics;
    if (s.message_count != r.messages_checked) {
      failure("statistics", m.footer->summary_start,
              "message_count " + std::to_string(s.message_count) + ", file has " + std::to_string(r.messages_checked));
    }
    if (s.chunk_count != chunks_found.size()) {
      failure("statistics", m.footer->summary_start,
              "chunk_count " + std::to_string(s.chunk_count) + ", file has " + std::to_string(chunks_found.size()));
    }
    for (const auto& [ch, count] : per_channel) {
      auto it = s.channel_message_counts.find(ch);
      if (!s.channel_message_counts.empty() && (it == s.channel_message_counts.end() || it->second != count)) {
        failure("statistics", m.footer->summary_start,
                "channel " + std::to_string(ch) + " count differs from the " + std::to_string(count) +
                    " messages in the chunks");
      }
    }
  }
};

VerifyReport Reader::verify() const {
  Impl::Verifier v(*impl_);
  v.check_summary_present();
  v.check_data_section();
  if (impl_->has_summary) {
    v.check_chunk_indexes();
    if (impl_->statistics) v.check_statistics();
  }
  return std::move(v.r);
}

}  // namespace sa::mcap
