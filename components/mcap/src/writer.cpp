#include "sa/mcap/writer.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstring>
#include <limits>
#include <mutex>
#include <optional>
#include <thread>

#include "compression.hpp"
#include "file.hpp"
#include "wire.hpp"

namespace sa::mcap {

using detail::Builder;

namespace {

constexpr Timestamp kNoTime = std::numeric_limits<Timestamp>::max();

// A chunk being filled (or waiting for the worker). Per-id tables are indexed by
// schema/channel id and sized when ids are registered, never on the hot path.
struct ChunkBuffer {
  Bytes records;
  std::vector<std::vector<MessageIndexEntry>> index;  // by channel id
  std::vector<std::uint8_t> channel_written;          // Channel record already in this chunk
  std::vector<std::uint8_t> schema_written;
  std::vector<std::uint16_t> channels_used;  // channels with messages here
  std::vector<std::uint16_t> schemas_marked;
  std::vector<std::uint16_t> channels_marked;
  Timestamp start_time = kNoTime;
  Timestamp end_time = 0;
  std::uint64_t messages = 0;

  bool empty() const noexcept { return records.empty(); }

  void resize_tables(std::size_t schema_slots, std::size_t channel_slots) {
    if (schema_written.size() < schema_slots) schema_written.resize(schema_slots, 0);
    if (channel_written.size() < channel_slots) {
      channel_written.resize(channel_slots, 0);
      index.resize(channel_slots);
    }
  }

  // Keeps capacities so the next chunk allocates nothing.
  void clear() noexcept {
    records.clear();
    for (auto id : channels_used) index[id].clear();
    for (auto id : schemas_marked) schema_written[id] = 0;
    for (auto id : channels_marked) channel_written[id] = 0;
    channels_used.clear();
    schemas_marked.clear();
    channels_marked.clear();
    start_time = kNoTime;
    end_time = 0;
    messages = 0;
  }
};

}  // namespace

struct Writer::Impl {
  // ---- owned by the calling thread -----------------------------------------
  WriterOptions options;
  std::string path;
  bool open = false;
  std::vector<std::optional<Schema>> schemas;    // by id
  std::vector<Bytes> schema_records;             // serialized, by id
  std::vector<std::optional<Channel>> channels;  // by id
  std::vector<Bytes> channel_records;
  std::vector<std::uint64_t> channel_counts;  // messages by channel id
  std::vector<std::uint8_t> schema_in_data;   // Schema record already in the data section
  std::vector<std::uint8_t> channel_in_data;
  std::uint32_t next_schema_id = 1;
  std::uint32_t next_channel_id = 1;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  Statistics stats;  // message/attachment/metadata/chunk counts and times
  ChunkBuffer buffers[2];
  int current = 0;
  std::vector<AttachmentIndex> attachment_indexes;
  std::vector<MetadataIndex> metadata_indexes;

  // ---- owned by whoever writes chunks (the worker while it runs) ------------
  detail::OutputFile file;
  std::uint64_t offset = 0;    // bytes in the file
  std::uint32_t data_crc = 0;  // running CRC of everything written before DataEnd
  std::unique_ptr<detail::Compressor> compressor;
  Bytes out;        // compressed chunk record, sized up to the largest seen
  Bytes index_out;  // message index records after the chunk
  std::vector<ChunkIndex> chunk_indexes;

  // ---- shared ---------------------------------------------------------------
  std::atomic<bool> failed{false};
  mutable std::mutex error_mutex;
  std::string error_text;

  std::thread worker;
  std::mutex mutex;
  std::condition_variable cv;
  ChunkBuffer* job = nullptr;
  bool stop = false;

  ~Impl() { stop_worker(); }

  void latch(const std::string& what) noexcept {
    try {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (error_text.empty()) error_text = what;
    } catch (...) {
    }
    failed.store(true, std::memory_order_release);
  }

  // Writes bytes at the end of the data section. Throws Error.
  void write_data(std::span<const std::byte> bytes) {
    data_crc = detail::crc32(bytes, data_crc);
    const std::string e = file.write_all(bytes);
    if (!e.empty()) throw Error(e);
    offset += bytes.size();
  }

  void write_summary_bytes(std::span<const std::byte> bytes) {
    const std::string e = file.write_all(bytes);
    if (!e.empty()) throw Error(e);
    offset += bytes.size();
  }

  // Compresses and writes one chunk and its message indexes. Never throws.
  void write_chunk(ChunkBuffer& c) noexcept {
    if (failed.load(std::memory_order_acquire)) return;
    try {
      const std::span<const std::byte> records(c.records);
      const std::uint32_t crc = detail::crc32(records);
      const std::string_view name = compression_name(options.compression);
      const std::size_t header_size = detail::kRecordHeaderSize + 8 + 8 + 8 + 4 + 4 + name.size() + 8;
      const std::size_t need = header_size + compressor->bound(records.size());
      if (out.size() < need) out.resize(need);  // grows once; never shrinks
      const std::size_t compressed = compressor->compress(records, out.data() + header_size, out.size() - header_size);

      // Fill the record header in front of the compressed bytes.
      std::byte* p = out.data();
      auto put = [&p](std::uint64_t v, int n) {
        for (int i = 0; i < n; ++i) *p++ = std::byte(v >> (8 * i));
      };
      const std::uint64_t chunk_length = header_size + compressed;
      put(static_cast<std::uint8_t>(Opcode::chunk), 1);
      put(chunk_length - detail::kRecordHeaderSize, 8);
      put(c.start_time, 8);
      put(c.end_time, 8);
      put(records.size(), 8);
      put(crc, 4);
      put(name.size(), 4);
      std::memcpy(p, name.data(), name.size());
      p += name.size();
      put(compressed, 8);

      ChunkIndex ci;
      ci.message_start_time = c.start_time;
      ci.message_end_time = c.end_time;
      ci.chunk_start_offset = offset;
      ci.chunk_length = chunk_length;
      ci.compression = std::string(name);
      ci.compressed_size = compressed;
      ci.uncompressed_size = records.size();

      // One MessageIndex per channel, ascending channel id, entries in log_time order.
      std::sort(c.channels_used.begin(), c.channels_used.end());
      index_out.clear();
      Builder b(index_out);
      for (const std::uint16_t id : c.channels_used) {
        auto& entries = c.index[id];
        if (!std::is_sorted(entries.begin(), entries.end(),
                            [](const auto& x, const auto& y) { return x.log_time < y.log_time; })) {
          std::stable_sort(entries.begin(), entries.end(),
                           [](const auto& x, const auto& y) { return x.log_time < y.log_time; });
        }
        ci.message_index_offsets[id] = offset + chunk_length + index_out.size();
        detail::write_message_index(b, id, entries);
      }
      ci.message_index_length = index_out.size();

      write_data(std::span<const std::byte>(out.data(), chunk_length));
      write_data(index_out);
      if (options.sync_chunks) {
        const std::string e = file.sync();
        if (!e.empty()) throw Error(e);
      }
      chunk_indexes.push_back(std::move(ci));
    } catch (const std::exception& e) {
      latch(detail::where(path, offset, std::string("writing chunk failed: ") + e.what()));
    }
  }

  void worker_loop() noexcept {
    std::unique_lock<std::mutex> lock(mutex);
    for (;;) {
      cv.wait(lock, [this] { return job != nullptr || stop; });
      if (job == nullptr) return;  // stop with nothing pending
      ChunkBuffer* c = job;
      lock.unlock();
      write_chunk(*c);
      c->clear();
      lock.lock();
      job = nullptr;
      cv.notify_all();
    }
  }

  // Waits until the worker has written everything handed to it.
  void drain() noexcept {
    if (!worker.joinable()) return;
    std::unique_lock<std::mutex> lock(mutex);
    cv.wait(lock, [this] { return job == nullptr; });
  }

  // Ends the current chunk: writes it now, or hands it to the worker.
  void finish_chunk() noexcept {
    ChunkBuffer& c = buffers[current];
    if (c.empty()) return;
    ++stats.chunk_count;
    if (!worker.joinable()) {
      write_chunk(c);
      c.clear();
      return;
    }
    std::unique_lock<std::mutex> lock(mutex);
    cv.wait(lock, [this] { return job == nullptr; });  // the other buffer is free again
    job = &c;
    current = 1 - current;
    cv.notify_all();
  }

  void stop_worker() noexcept {
    if (!worker.joinable()) return;
    {
      std::lock_guard<std::mutex> lock(mutex);
      stop = true;
    }
    cv.notify_all();
    worker.join();
  }

  void require_open(const char* what) const {
    if (!open) throw Error(std::string("mcap::Writer::") + what + ": writer is not open");
  }

  // Makes the per-id tables of both buffers big enough (worker drained first).
  void grow_tables() {
    drain();
    for (auto& b : buffers) b.resize_tables(schemas.size(), channels.size());
  }
};

Writer::Writer() : impl_(std::make_unique<Impl>()) {}

Writer::~Writer() {
  try {
    close();
  } catch (...) {
    // A destructor cannot report; close() is where errors surface.
  }
}

void Writer::open(const std::filesystem::path& path, const WriterOptions& options) {
  Impl& m = *impl_;
  if (m.open) throw Error(path.string() + ": mcap::Writer::open: already open on " + m.path);
  if (options.chunk_size == 0) throw Error(path.string() + ": mcap::Writer: chunk_size must be > 0");
  if (options.compression == Compression::zstd && (options.zstd_level < 1 || options.zstd_level > 22)) {
    throw Error(path.string() + ": mcap::Writer: zstd_level " + std::to_string(options.zstd_level) +
                " must be in 1..22");
  }
  impl_ = std::make_unique<Impl>();  // a Writer can be reopened after close()
  Impl& n = *impl_;
  n.options = options;
  n.path = path.string();
  n.compressor = std::make_unique<detail::Compressor>(options.compression, options.zstd_level);
  const std::string e = n.file.open(path);
  if (!e.empty()) throw Error(e);
  for (auto& b : n.buffers) b.records.reserve(options.chunk_size + options.chunk_size / 8 + 4096);

  Bytes head;
  Builder b(head);
  b.raw(std::span<const std::byte>(reinterpret_cast<const std::byte*>(kMagic), sizeof kMagic));
  detail::write_header(b, Header{options.profile, options.library});
  try {
    n.write_data(head);
  } catch (...) {
    (void)n.file.close();
    throw;
  }
  n.open = true;
  if (options.background_compression) {
    n.worker = std::thread([&n] { n.worker_loop(); });
  }
}

bool Writer::is_open() const noexcept { return impl_->open; }

std::uint16_t Writer::add_schema(std::string_view name, std::string_view encoding, std::span<const std::byte> data) {
  Impl& m = *impl_;
  m.require_open("add_schema");
  if (m.next_schema_id > 0xFFFF) throw Error(m.path + ": mcap::Writer: more than 65535 schemas");
  Schema s;
  s.id = static_cast<std::uint16_t>(m.next_schema_id);
  s.name = std::string(name);
  s.encoding = std::string(encoding);
  s.data.assign(data.begin(), data.end());
  add_schema(s);
  return s.id;
}

std::uint16_t Writer::add_schema(std::string_view name, std::string_view encoding, std::string_view data) {
  return add_schema(name, encoding,
                    std::span<const std::byte>(reinterpret_cast<const std::byte*>(data.data()), data.size()));
}

void Writer::add_schema(const Schema& schema) {
  Impl& m = *impl_;
  m.require_open("add_schema");
  if (schema.id == 0) throw Error(m.path + ": mcap::Writer: schema id 0 is reserved (\"" + schema.name + "\")");
  if (schema.id < m.schemas.size() && m.schemas[schema.id]) {
    if (*m.schemas[schema.id] == schema) return;
    throw Error(m.path + ": mcap::Writer: schema id " + std::to_string(schema.id) +
                " already registered with different content (\"" + m.schemas[schema.id]->name + "\")");
  }
  if (schema.id >= m.schemas.size()) {
    m.schemas.resize(schema.id + 1u);
    m.schema_records.resize(schema.id + 1u);
    m.schema_in_data.resize(schema.id + 1u, 0);
  }
  m.schemas[schema.id] = schema;
  Bytes rec;
  Builder b(rec);
  detail::write_schema(b, schema);
  m.schema_records[schema.id] = std::move(rec);
  ++m.schema_count;
  m.next_schema_id = std::max<std::uint32_t>(m.next_schema_id, schema.id + 1u);
  m.grow_tables();
}

std::uint16_t Writer::add_channel(std::uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
                                  const KeyValueMap& metadata) {
  Impl& m = *impl_;
  m.require_open("add_channel");
  if (m.next_channel_id > 0xFFFF) throw Error(m.path + ": mcap::Writer: more than 65535 channels");
  Channel c;
  c.id = static_cast<std::uint16_t>(m.next_channel_id);
  c.schema_id = schema_id;
  c.topic = std::string(topic);
  c.message_encoding = std::string(message_encoding);
  c.metadata = metadata;
  add_channel(c);
  return c.id;
}

void Writer::add_channel(const Channel& channel) {
  Impl& m = *impl_;
  m.require_open("add_channel");
  if (channel.schema_id != 0 && (channel.schema_id >= m.schemas.size() || !m.schemas[channel.schema_id])) {
    throw Error(m.path + ": mcap::Writer: channel \"" + channel.topic + "\" refers to unknown schema id " +
                std::to_string(channel.schema_id));
  }
  if (channel.id < m.channels.size() && m.channels[channel.id]) {
    if (*m.channels[channel.id] == channel) return;
    throw Error(m.path + ": mcap::Writer: channel id " + std::to_string(channel.id) +
                " already registered with different content (topic \"" + m.channels[channel.id]->topic + "\")");
  }
  if (channel.id >= m.channels.size()) {
    m.channels.resize(channel.id + 1u);
    m.channel_records.resize(channel.id + 1u);
    m.channel_counts.resize(channel.id + 1u, 0);
    m.channel_in_data.resize(channel.id + 1u, 0);
  }
  m.channels[channel.id] = channel;
  Bytes rec;
  Builder b(rec);
  detail::write_channel(b, channel);
  m.channel_records[channel.id] = std::move(rec);
  ++m.channel_count;
  m.next_channel_id = std::max<std::uint32_t>(m.next_channel_id, channel.id + 1u);
  m.grow_tables();
}

bool Writer::write_message(std::uint16_t channel_id, std::uint32_t sequence, Timestamp log_time, Timestamp publish_time,
                           std::span<const std::byte> data) noexcept {
  Impl& m = *impl_;
  if (!m.open || m.failed.load(std::memory_order_relaxed)) return false;
  if (channel_id >= m.channels.size() || !m.channels[channel_id]) return false;
  try {
    ChunkBuffer& c = m.buffers[m.current];
    Bytes& r = c.records;
    if (c.channel_written[channel_id] == 0) {
      // Make the chunk self-describing: Schema and Channel before the first message.
      const std::uint16_t sid = m.channels[channel_id]->schema_id;
      if (sid != 0 && c.schema_written[sid] == 0) {
        r.insert(r.end(), m.schema_records[sid].begin(), m.schema_records[sid].end());
        c.schema_written[sid] = 1;
        c.schemas_marked.push_back(sid);
        m.schema_in_data[sid] = 1;
      }
      r.insert(r.end(), m.channel_records[channel_id].begin(), m.channel_records[channel_id].end());
      c.channel_written[channel_id] = 1;
      c.channels_marked.push_back(channel_id);
      m.channel_in_data[channel_id] = 1;
    }
    auto& entries = c.index[channel_id];
    if (entries.empty()) c.channels_used.push_back(channel_id);
    entries.push_back(MessageIndexEntry{log_time, r.size()});

    std::byte head[detail::kRecordHeaderSize + 22];
    std::byte* p = head;
    auto put = [&p](std::uint64_t v, int n) {
      for (int i = 0; i < n; ++i) *p++ = std::byte(v >> (8 * i));
    };
    put(static_cast<std::uint8_t>(Opcode::message), 1);
    put(22 + data.size(), 8);
    put(channel_id, 2);
    put(sequence, 4);
    put(log_time, 8);
    put(publish_time, 8);
    r.insert(r.end(), head, head + sizeof head);
    r.insert(r.end(), data.begin(), data.end());

    c.start_time = std::min(c.start_time, log_time);
    c.end_time = std::max(c.end_time, log_time);
    ++c.messages;
    ++m.channel_counts[channel_id];
    if (m.stats.message_count == 0) {
      m.stats.message_start_time = log_time;
      m.stats.message_end_time = log_time;
    } else {
      m.stats.message_start_time = std::min(m.stats.message_start_time, log_time);
      m.stats.message_end_time = std::max(m.stats.message_end_time, log_time);
    }
    ++m.stats.message_count;

    if (r.size() >= m.options.chunk_size) m.finish_chunk();
  } catch (const std::exception& e) {
    m.latch(m.path + ": write_message failed: " + e.what());
    return false;
  }
  return !m.failed.load(std::memory_order_relaxed);
}

bool Writer::flush() noexcept {
  Impl& m = *impl_;
  if (!m.open) return false;
  m.finish_chunk();
  m.drain();
  return !m.failed.load(std::memory_order_acquire);
}

void Writer::add_attachment(const Attachment& attachment) {
  Impl& m = *impl_;
  m.require_open("add_attachment");
  m.drain();
  if (m.failed.load()) throw Error(error());
  Bytes rec;
  Builder b(rec);
  detail::write_attachment(b, attachment);
  AttachmentIndex ai;
  ai.offset = m.offset;
  ai.length = rec.size();
  ai.log_time = attachment.log_time;
  ai.create_time = attachment.create_time;
  ai.data_size = attachment.data.size();
  ai.name = attachment.name;
  ai.media_type = attachment.media_type;
  try {
    m.write_data(rec);
  } catch (const std::exception& e) {
    m.latch(e.what());
    throw;
  }
  m.attachment_indexes.push_back(std::move(ai));
  ++m.stats.attachment_count;
}

void Writer::add_metadata(std::string_view name, const KeyValueMap& metadata) {
  Impl& m = *impl_;
  m.require_open("add_metadata");
  m.drain();
  if (m.failed.load()) throw Error(error());
  Bytes rec;
  Builder b(rec);
  detail::write_metadata(b, Metadata{std::string(name), metadata});
  MetadataIndex mi{m.offset, rec.size(), std::string(name)};
  try {
    m.write_data(rec);
  } catch (const std::exception& e) {
    m.latch(e.what());
    throw;
  }
  m.metadata_indexes.push_back(std::move(mi));
  ++m.stats.metadata_count;
}

void Writer::close() {
  Impl& m = *impl_;
  if (!m.open) return;
  m.finish_chunk();
  m.drain();
  m.stop_worker();
  m.open = false;
  if (m.failed.load()) {
    (void)m.file.close();
    throw Error(error());
  }
  try {
    Bytes buf;
    Builder b(buf);
    // Schemas and channels that never went into a chunk (no messages) still get
    // their record in the data section, so the summary only repeats records.
    for (std::size_t id = 0; id < m.schemas.size(); ++id) {
      if (m.schemas[id] && m.schema_in_data[id] == 0) b.raw(m.schema_records[id]);
    }
    for (std::size_t id = 0; id < m.channels.size(); ++id) {
      if (m.channels[id] && m.channel_in_data[id] == 0) b.raw(m.channel_records[id]);
    }
    m.write_data(buf);
    buf.clear();
    detail::write_data_end(b, m.data_crc);
    m.write_summary_bytes(buf);

    const std::uint64_t summary_start = m.offset;
    buf.clear();
    std::vector<SummaryOffset> groups;
    auto group = [&](Opcode op, auto&& write_all) {
      const std::size_t begin = buf.size();
      write_all();
      if (buf.size() > begin) {
        groups.push_back(SummaryOffset{static_cast<std::uint8_t>(op), summary_start + begin, buf.size() - begin});
      }
    };
    group(Opcode::schema, [&] {
      for (const auto& s : m.schemas) {
        if (s) detail::write_schema(b, *s);
      }
    });
    group(Opcode::channel, [&] {
      for (const auto& c : m.channels) {
        if (c) detail::write_channel(b, *c);
      }
    });
    group(Opcode::statistics, [&] { detail::write_statistics(b, statistics()); });
    group(Opcode::chunk_index, [&] {
      for (const auto& ci : m.chunk_indexes) detail::write_chunk_index(b, ci);
    });
    group(Opcode::attachment_index, [&] {
      for (const auto& ai : m.attachment_indexes) detail::write_attachment_index(b, ai);
    });
    group(Opcode::metadata_index, [&] {
      for (const auto& mi : m.metadata_indexes) detail::write_metadata_index(b, mi);
    });
    const std::uint64_t summary_offset_start = summary_start + buf.size();
    for (const auto& g : groups) detail::write_summary_offset(b, g);

    // Footer: its CRC covers the summary through the footer's summary_offset_start.
    b.u8(static_cast<std::uint8_t>(Opcode::footer));
    b.u64(detail::kFooterContentSize);
    b.u64(summary_start);
    b.u64(summary_offset_start);
    b.u32(detail::crc32(buf));
    b.raw(std::span<const std::byte>(reinterpret_cast<const std::byte*>(kMagic), sizeof kMagic));
    m.write_summary_bytes(buf);
    if (m.options.sync_chunks) {
      const std::string e = m.file.sync();
      if (!e.empty()) throw Error(e);
    }
    const std::string e = m.file.close();
    if (!e.empty()) throw Error(e);
  } catch (const std::exception& e) {
    m.latch(e.what());
    (void)m.file.close();
    throw Error(detail::where(m.path, m.offset, std::string("closing failed: ") + e.what()));
  }
}

bool Writer::ok() const noexcept { return !impl_->failed.load(std::memory_order_acquire); }

std::string Writer::error() const {
  std::lock_guard<std::mutex> lock(impl_->error_mutex);
  return impl_->error_text;
}

Statistics Writer::statistics() const {
  const Impl& m = *impl_;
  Statistics s = m.stats;
  s.schema_count = m.schema_count;
  s.channel_count = m.channel_count;
  for (std::size_t id = 0; id < m.channels.size(); ++id) {
    if (m.channels[id]) s.channel_message_counts[static_cast<std::uint16_t>(id)] = m.channel_counts[id];
  }
  return s;
}

std::uint64_t Writer::bytes_written() const {
  impl_->drain();
  return impl_->offset;
}

}  // namespace sa::mcap
