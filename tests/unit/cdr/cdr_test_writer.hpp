#pragma once
// A minimal CDR encoder for tests, written from the OMG CDR rules (alignment to the
// primitive's size relative to the byte after the encapsulation header, capped at 4 in
// XCDR2; strings as uint32 length including the NUL, then the bytes). It shares no code
// with the decoder under test.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace sa::cdr::test {

class CdrWriter {
 public:
  // `id`: encapsulation identifier (0x0001 XCDR1 LE, 0x0000 BE, 0x0007 XCDR2 LE, 0x0009 D_CDR2 LE ...).
  explicit CdrWriter(uint16_t id = 0x0001) : big_endian_((id & 1) == 0), max_align_(id >= 6 ? 4 : 8) {
    bytes_.push_back(static_cast<std::byte>(id >> 8));
    bytes_.push_back(static_cast<std::byte>(id & 0xff));
    bytes_.push_back(std::byte{0});
    bytes_.push_back(std::byte{0});
  }

  CdrWriter& u8(uint8_t v) { return raw(&v, 1); }
  CdrWriter& i8(int8_t v) { return raw(&v, 1); }
  CdrWriter& u16(uint16_t v) { return raw(&v, 2); }
  CdrWriter& i16(int16_t v) { return raw(&v, 2); }
  CdrWriter& u32(uint32_t v) { return raw(&v, 4); }
  CdrWriter& i32(int32_t v) { return raw(&v, 4); }
  CdrWriter& u64(uint64_t v) { return raw(&v, 8); }
  CdrWriter& i64(int64_t v) { return raw(&v, 8); }
  CdrWriter& f32(float v) { return raw(&v, 4); }
  CdrWriter& f64(double v) { return raw(&v, 8); }
  CdrWriter& boolean(bool v) { return u8(v ? 1 : 0); }
  CdrWriter& str(const std::string& s) {
    u32(static_cast<uint32_t>(s.size() + 1));
    for (char c : s) bytes_.push_back(static_cast<std::byte>(c));
    bytes_.push_back(std::byte{0});
    return *this;
  }
  // XCDR2 DHEADER: reserve the uint32 and fill it in with end_dheader().
  size_t begin_dheader() {
    u32(0);
    return bytes_.size();
  }
  void end_dheader(size_t start) {
    const uint32_t n = static_cast<uint32_t>(bytes_.size() - start);
    put_at(start - 4, n);
  }
  // Pads the payload to a multiple of 4, as writers do at the end of a sample.
  CdrWriter& pad4() {
    while ((bytes_.size() - 4) % 4) bytes_.push_back(std::byte{0});
    return *this;
  }

  const std::vector<std::byte>& bytes() const { return bytes_; }
  size_t payload_size() const { return bytes_.size() - 4; }

 private:
  CdrWriter& raw(const void* v, size_t n) {
    const size_t a = n < max_align_ ? n : max_align_;
    while ((bytes_.size() - 4) % a) bytes_.push_back(std::byte{0});
    unsigned char b[8];
    std::memcpy(b, v, n);
    // The test host is little-endian (x86/arm64 Linux); reverse for big-endian output.
    for (size_t i = 0; i < n; ++i) bytes_.push_back(static_cast<std::byte>(big_endian_ ? b[n - 1 - i] : b[i]));
    return *this;
  }
  void put_at(size_t offset, uint32_t v) {
    for (size_t i = 0; i < 4; ++i) {
      const unsigned shift = big_endian_ ? 8 * (3 - i) : 8 * i;
      bytes_[offset + i] = static_cast<std::byte>((v >> shift) & 0xff);
    }
  }

  std::vector<std::byte> bytes_;
  bool big_endian_;
  size_t max_align_;
};

}  // namespace sa::cdr::test
