#pragma once
// Helpers shared by the MCAP tests: a temporary directory, random recordings and
// an independent little-endian record walker (so structure checks do not go
// through the library's own parser).
#include <stdlib.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "sa/mcap/writer.hpp"

namespace sa::mcap::test {

class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "sa_mcap_test_XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline std::vector<std::byte> read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::vector<char> c((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> b(c.size());
  if (!c.empty()) std::memcpy(b.data(), c.data(), c.size());
  return b;
}

inline void write_bytes(const std::filesystem::path& p, std::span<const std::byte> b) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

inline std::uint64_t le(std::span<const std::byte> b, std::size_t at, int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(b[at + static_cast<std::size_t>(i)]) << (8 * i);
  return v;
}

// Top-level record as seen by the independent walker.
struct RawRecord {
  std::uint8_t opcode;
  std::size_t offset;  // of the opcode byte
  std::size_t content_size;
};

// Walks records from `pos` to `end`; stops at the first one that does not fit.
inline std::vector<RawRecord> walk(std::span<const std::byte> b, std::size_t pos, std::size_t end) {
  std::vector<RawRecord> out;
  while (pos + 9 <= end) {
    const std::uint64_t len = le(b, pos + 1, 8);
    if (len > end - pos - 9) break;
    out.push_back(RawRecord{static_cast<std::uint8_t>(b[pos]), pos, static_cast<std::size_t>(len)});
    pos += 9 + static_cast<std::size_t>(len);
  }
  return out;
}

struct Written {
  std::uint16_t channel = 0;
  std::uint32_t sequence = 0;
  Timestamp log_time = 0;
  Timestamp publish_time = 0;
  std::vector<std::byte> data;
};

inline std::vector<std::byte> random_payload(std::mt19937_64& rng, std::size_t n) {
  std::vector<std::byte> d(n);
  for (auto& x : d) x = std::byte(static_cast<std::uint8_t>(rng() & 0x3F));  // compressible
  return d;
}

}  // namespace sa::mcap::test

namespace sa::mcap::test {

struct Recording {
  std::vector<Written> messages;
  std::vector<Schema> schemas;
  std::vector<Channel> channels;  // the last one never gets a message
};

inline std::span<const std::byte> as_bytes(std::string_view s) {
  return {reinterpret_cast<const std::byte*>(s.data()), s.size()};
}

// Writes `n` messages on four channels (two schemas, one schemaless channel) plus a
// fifth channel without messages. Payload sizes are random in 0..400 bytes, with
// every 50th empty and every 97th larger than `big` bytes. log_time grows by 1 ms
// per message with up to 3 ms of jitter, so chunks overlap slightly in time.
inline Recording write_recording(const std::filesystem::path& path, const WriterOptions& options, std::size_t n,
                                 std::uint64_t seed, std::size_t big = 10000) {
  std::mt19937_64 rng(seed);
  Recording rec;
  Writer w;
  w.open(path, options);
  const std::string idl_a = "module sa { module msg { struct A { double x; }; }; };";
  const std::string idl_b = "module sa { module msg { struct B { sequence<octet> data; }; }; };";
  const auto sa = w.add_schema("sa::msg::A", "omgidl", idl_a);
  const auto sb = w.add_schema("sa::msg::B", "omgidl", idl_b);
  rec.schemas.push_back(Schema{sa, "sa::msg::A", "omgidl", {as_bytes(idl_a).begin(), as_bytes(idl_a).end()}});
  rec.schemas.push_back(Schema{sb, "sa::msg::B", "omgidl", {as_bytes(idl_b).begin(), as_bytes(idl_b).end()}});
  const std::vector<std::tuple<std::uint16_t, std::string, std::string, KeyValueMap>> specs = {
      {sa, "/leader/state", "cdr", {{"qos", "best_effort"}, {"rate_hz", "1000"}}},
      {sb, "/follower/state", "cdr", {}},
      {sa, "/camera/info", "cdr", {{"frame", "camera"}}},
      {0, "/raw", "", {}},
      {sb, "/unused", "cdr", {}},
  };
  for (const auto& [sid, topic, enc, md] : specs) {
    const auto id = w.add_channel(sid, topic, enc, md);
    rec.channels.push_back(Channel{id, sid, topic, enc, md});
  }
  std::vector<std::uint32_t> seq(rec.channels.size(), 0);
  for (std::size_t i = 0; i < n; ++i) {
    Written m;
    const std::size_t c = static_cast<std::size_t>(rng() % 4);
    m.channel = rec.channels[c].id;
    m.sequence = ++seq[c];
    m.log_time = 1'000'000'000ull + i * 1'000'000ull + rng() % 3'000'000ull;
    m.publish_time = m.log_time - rng() % 1000;
    std::size_t size = static_cast<std::size_t>(rng() % 401);
    if (i % 50 == 0) size = 0;
    if (i % 97 == 96) size = big + static_cast<std::size_t>(rng() % 1000);
    m.data = random_payload(rng, size);
    if (!w.write_message(m.channel, m.sequence, m.log_time, m.publish_time, m.data)) {
      throw std::runtime_error("write_message failed: " + w.error());
    }
    rec.messages.push_back(std::move(m));
  }
  w.close();
  return rec;
}

}  // namespace sa::mcap::test
