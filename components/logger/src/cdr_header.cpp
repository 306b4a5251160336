#include "sa/logger/cdr_header.hpp"

#include <cstring>

namespace sa::logger {
namespace {

struct Cursor {
  std::span<const std::byte> data;  // payload after the encapsulation header
  size_t pos = 0;
  bool big_endian = false;
  size_t max_align = 8;

  bool align(size_t n) noexcept {
    const size_t a = n < max_align ? n : max_align;
    const size_t p = (pos + a - 1) / a * a;
    if (p > data.size()) return false;
    pos = p;
    return true;
  }
  template <class T>
  bool read(T& v) noexcept {
    if (!align(sizeof(T)) || data.size() - pos < sizeof(T)) return false;
    unsigned char b[sizeof(T)];
    std::memcpy(b, data.data() + pos, sizeof(T));
    if (big_endian) {
      for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    }
    std::memcpy(&v, b, sizeof(T));
    pos += sizeof(T);
    return true;
  }
};

// Sets up the cursor after the encapsulation header (and a DHEADER for D_CDR2).
bool open_cursor(std::span<const std::byte> cdr, Cursor& c) noexcept {
  if (cdr.size() < 4) return false;
  const auto b0 = static_cast<unsigned char>(cdr[0]);
  const auto b1 = static_cast<unsigned char>(cdr[1]);
  if (b0 != 0) return false;
  c.data = cdr.subspan(4);
  c.pos = 0;
  switch (b1) {
    case 0x00: c.big_endian = true; c.max_align = 8; return true;
    case 0x01: c.big_endian = false; c.max_align = 8; return true;
    case 0x06: c.big_endian = true; c.max_align = 4; return true;
    case 0x07: c.big_endian = false; c.max_align = 4; return true;
    case 0x08:
    case 0x09: {
      c.big_endian = b1 == 0x08;
      c.max_align = 4;
      uint32_t dheader = 0;
      return c.read(dheader);
    }
    default: return false;
  }
}

}  // namespace

bool parse_sample_header(std::span<const std::byte> cdr, SampleHeader& out) noexcept {
  Cursor c;
  if (!open_cursor(cdr, c)) return false;
  uint32_t len = 0;  // string length including the terminating NUL
  if (!c.read(len) || len == 0 || len > 32 || c.data.size() - c.pos < len) return false;
  const char* chars = reinterpret_cast<const char*>(c.data.data() + c.pos);
  if (chars[len - 1] != '\0') return false;
  out.source = std::string_view(chars, std::strlen(chars));
  c.pos += len;
  uint64_t seq = 0;
  int64_t stamp = 0;
  if (!c.read(seq) || !c.read(stamp)) return false;
  out.seq = seq;
  out.stamp_ns = stamp;
  return true;
}

bool parse_image_stamp(std::span<const std::byte> cdr, int64_t& stamp_ns) noexcept {
  Cursor c;
  if (!open_cursor(cdr, c)) return false;
  uint32_t sec = 0, nsec = 0;
  if (!c.read(sec) || !c.read(nsec) || nsec >= 1'000'000'000u) return false;
  stamp_ns = static_cast<int64_t>(sec) * 1'000'000'000 + nsec;
  return true;
}

}  // namespace sa::logger
