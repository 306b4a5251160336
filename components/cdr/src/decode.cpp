#include "sa/cdr/decode.hpp"

#include <algorithm>
#include <bit>
#include <cstdio>
#include <cstring>
#include <limits>

namespace sa::cdr {
namespace {

constexpr size_t kHeaderBytes = 4;

template <class T>
T byteswap(T v) noexcept {
  static_assert(std::is_trivially_copyable_v<T>);
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  std::reverse(b, b + sizeof(T));
  std::memcpy(&v, b, sizeof(T));
  return v;
}

// Elements that XCDR2 serialises without a DHEADER in front of a collection of them.
bool xcdr2_primitive(const Type& t) { return t.is_primitive() || t.kind == Kind::enumeration; }

class Decoder {
 public:
  Decoder(const std::byte* data, size_t size, const Encapsulation& enc)
      : p_(reinterpret_cast<const unsigned char*>(data)), size_(size), enc_(enc) {
    swap_ = enc.little_endian != (std::endian::native == std::endian::little);
    max_align_ = enc.version == EncodingVersion::xcdr2 ? 4 : 8;
  }

  void top(const Type& t, Value& out) {
    if (t.kind == Kind::structure) {
      structure(t, out, enc_.delimited);
    } else {
      value(t, out);
    }
  }

  size_t position() const { return pos_; }
  size_t remaining() const { return size_ - pos_; }

 private:
  struct PathElem {
    const std::string* name;
    size_t index;
  };

  [[noreturn]] void fail(const std::string& what) const {
    throw DecodeError(what + (path_.empty() ? std::string() : " (at '" + path_text() + "')") + ", byte " +
                          std::to_string(pos_ + kHeaderBytes),
                      pos_ + kHeaderBytes);
  }

  std::string path_text() const {
    std::string s;
    for (const auto& e : path_) {
      if (e.name) {
        if (!s.empty()) s += '.';
        s += *e.name;
      } else {
        s += "[" + std::to_string(e.index) + "]";
      }
    }
    return s;
  }

  void need(size_t n, const char* what) const {
    if (n > size_ - pos_) {
      fail("truncated input: need " + std::to_string(n) + " bytes for " + what + ", " + std::to_string(size_ - pos_) +
           " left");
    }
  }

  void align(size_t n) {
    const size_t a = std::min(n, max_align_);
    const size_t aligned = (pos_ + a - 1) / a * a;
    if (aligned > size_) fail("truncated input: alignment padding runs past the end");
    pos_ = aligned;
  }

  template <class T>
  T read(const char* what) {
    align(sizeof(T));
    need(sizeof(T), what);
    T v;
    std::memcpy(&v, p_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return swap_ ? byteswap(v) : v;
  }

  uint32_t read_u32(const char* what) { return read<uint32_t>(what); }

  // Smallest number of bytes one element of `t` can occupy (ignoring alignment), at least 1,
  // to reject element counts that cannot fit before allocating for them.
  size_t min_size(const Type& t) const {
    constexpr size_t kCap = std::numeric_limits<size_t>::max() / 4;
    switch (t.kind) {
      case Kind::string:
      case Kind::sequence: return 4;
      case Kind::enumeration: return enum_size(t);
      case Kind::array: {
        const size_t e = min_size(*t.element);
        return std::min(kCap, e * t.bound);
      }
      case Kind::structure: {
        size_t sum = (enc_.version == EncodingVersion::xcdr2 && t.extensibility == Extensibility::appendable) ? 4 : 0;
        for (const auto& m : t.members) sum = std::min(kCap, sum + min_size(*m.type));
        return std::max<size_t>(1, sum);
      }
      default: return t.primitive_size();
    }
  }

  size_t enum_size(const Type& t) const {
    if (enc_.version == EncodingVersion::xcdr1) return 4;
    return t.bit_bound <= 8 ? 1 : t.bit_bound <= 16 ? 2 : 4;
  }

  void value(const Type& t, Value& out) {
    out.type = &t;
    switch (t.kind) {
      case Kind::boolean: {
        need(1, "a boolean");
        const unsigned char b = p_[pos_++];
        if (b > 1) {
          --pos_;
          fail("invalid boolean value " + std::to_string(b));
        }
        out.scalar = b == 1;
        return;
      }
      case Kind::octet:
      case Kind::uint8: out.scalar = static_cast<uint64_t>(read<uint8_t>("a uint8")); return;
      case Kind::int8: out.scalar = static_cast<int64_t>(read<int8_t>("an int8")); return;
      case Kind::char8: out.scalar = std::string(1, static_cast<char>(read<uint8_t>("a char"))); return;
      case Kind::int16: out.scalar = static_cast<int64_t>(read<int16_t>("an int16")); return;
      case Kind::uint16: out.scalar = static_cast<uint64_t>(read<uint16_t>("a uint16")); return;
      case Kind::int32: out.scalar = static_cast<int64_t>(read<int32_t>("an int32")); return;
      case Kind::uint32: out.scalar = static_cast<uint64_t>(read<uint32_t>("a uint32")); return;
      case Kind::int64: out.scalar = read<int64_t>("an int64"); return;
      case Kind::uint64: out.scalar = read<uint64_t>("a uint64"); return;
      case Kind::float32: out.scalar = static_cast<double>(read<float>("a float")); return;
      case Kind::float64: out.scalar = read<double>("a double"); return;
      case Kind::enumeration: {
        const size_t n = enum_size(t);
        int64_t v = 0;
        if (n == 1) v = read<int8_t>("an enum");
        else if (n == 2) v = read<int16_t>("an enum");
        else v = read<int32_t>("an enum");
        out.scalar = v;
        return;
      }
      case Kind::string: string_value(t, out); return;
      case Kind::structure: structure(t, out, enc_.version == EncodingVersion::xcdr2 &&
                                                  t.extensibility == Extensibility::appendable);
        return;
      case Kind::sequence: collection(t, out, true); return;
      case Kind::array: collection(t, out, false); return;
    }
  }

  void string_value(const Type& t, Value& out) {
    const uint32_t len = read_u32("a string length");
    if (len == 0) {  // not valid CDR (the NUL is counted), but some writers send it for ""
      out.scalar = std::string();
      return;
    }
    if (len > size_ - pos_) {
      fail("string length " + std::to_string(len) + " runs past the end (" + std::to_string(size_ - pos_) +
           " bytes left)");
    }
    if (p_[pos_ + len - 1] != 0) fail("string of length " + std::to_string(len) + " is not NUL-terminated");
    if (t.bound != 0 && len - 1 > t.bound) {
      fail("string of " + std::to_string(len - 1) + " characters exceeds its bound " + std::to_string(t.bound));
    }
    out.scalar = std::string(reinterpret_cast<const char*>(p_ + pos_), len - 1);
    pos_ += len;
  }

  // XCDR2 DHEADER: byte length of what follows; returns the end position.
  size_t dheader(const char* what) {
    const uint32_t n = read_u32(what);
    if (n > size_ - pos_) {
      fail(std::string(what) + " says " + std::to_string(n) + " bytes, only " + std::to_string(size_ - pos_) + " left");
    }
    return pos_ + n;
  }

  void close_dheader(size_t end, const char* what) {
    if (pos_ > end) fail(std::string("content overruns its ") + what);
    pos_ = end;  // appendable: skip members this IDL does not know
  }

  void structure(const Type& t, Value& out, bool delimited) {
    out.type = &t;
    if (t.extensibility == Extensibility::mutable_) {
      fail("struct " + t.name + " is @mutable: mutable types cannot be decoded");
    }
    const size_t end = delimited ? dheader("the struct DHEADER") : 0;
    out.items.resize(t.members.size());
    for (size_t i = 0; i < t.members.size(); ++i) {
      path_.push_back(PathElem{&t.members[i].name, 0});
      value(*t.members[i].type, out.items[i]);
      path_.pop_back();
    }
    if (delimited) close_dheader(end, "struct DHEADER");
  }

  // `inner_dimension`: an array that is a further dimension of an enclosing array
  // (double m[2][3]); XCDR2 treats the whole as one array with one DHEADER at most.
  void collection(const Type& t, Value& out, bool is_sequence, bool inner_dimension = false) {
    out.type = &t;
    const Type& e = *t.element;
    const Type* base = &e;
    while (!is_sequence && base->kind == Kind::array) base = base->element;
    const bool with_dheader = enc_.version == EncodingVersion::xcdr2 && !inner_dimension && !xcdr2_primitive(*base);
    const size_t end = with_dheader ? dheader("the collection DHEADER") : 0;
    size_t n = t.bound;
    if (is_sequence) {
      n = read_u32("a sequence length");
      if (t.bound != 0 && n > t.bound) {
        fail("sequence length " + std::to_string(n) + " exceeds its bound " + std::to_string(t.bound));
      }
    }
    const size_t each = min_size(e);
    if (n > (size_ - pos_) / each) {
      fail(std::string(is_sequence ? "sequence" : "array") + " of " + std::to_string(n) + " elements (at least " +
           std::to_string(each) + " bytes each) runs past the end (" + std::to_string(size_ - pos_) + " bytes left)");
    }
    out.items.resize(n);
    for (size_t i = 0; i < n; ++i) {
      path_.push_back(PathElem{nullptr, i});
      if (!is_sequence && e.kind == Kind::array) {
        collection(e, out.items[i], false, true);
      } else {
        value(e, out.items[i]);
      }
      path_.pop_back();
    }
    if (with_dheader) close_dheader(end, "collection DHEADER");
  }

  const unsigned char* p_;
  size_t size_;
  size_t pos_ = 0;
  Encapsulation enc_;
  bool swap_ = false;
  size_t max_align_ = 8;
  std::vector<PathElem> path_;
};

}  // namespace

std::string encapsulation_name(uint16_t id) {
  switch (id) {
    case 0x0000: return "XCDR1 big-endian (CDR_BE)";
    case 0x0001: return "XCDR1 little-endian (CDR_LE)";
    case 0x0002: return "XCDR1 parameter list big-endian (PL_CDR_BE)";
    case 0x0003: return "XCDR1 parameter list little-endian (PL_CDR_LE)";
    case 0x0006: return "XCDR2 big-endian (CDR2_BE)";
    case 0x0007: return "XCDR2 little-endian (CDR2_LE)";
    case 0x0008: return "XCDR2 delimited big-endian (D_CDR2_BE)";
    case 0x0009: return "XCDR2 delimited little-endian (D_CDR2_LE)";
    case 0x000a: return "XCDR2 parameter list big-endian (PL_CDR2_BE)";
    case 0x000b: return "XCDR2 parameter list little-endian (PL_CDR2_LE)";
    default: {
      char buf[32];
      std::snprintf(buf, sizeof(buf), "unknown encapsulation 0x%04x", id);
      return buf;
    }
  }
}

Encapsulation read_encapsulation(std::span<const std::byte> data) {
  if (data.size() < kHeaderBytes) {
    throw DecodeError("input of " + std::to_string(data.size()) + " bytes is shorter than the 4-byte CDR encapsulation header", 0);
  }
  Encapsulation e;
  e.id = static_cast<uint16_t>((std::to_integer<unsigned>(data[0]) << 8) | std::to_integer<unsigned>(data[1]));
  e.options = static_cast<uint16_t>((std::to_integer<unsigned>(data[2]) << 8) | std::to_integer<unsigned>(data[3]));
  switch (e.id) {
    case 0x0000: e.little_endian = false; break;
    case 0x0001: break;
    case 0x0006: e.little_endian = false; e.version = EncodingVersion::xcdr2; break;
    case 0x0007: e.version = EncodingVersion::xcdr2; break;
    case 0x0008: e.little_endian = false; e.version = EncodingVersion::xcdr2; e.delimited = true; break;
    case 0x0009: e.version = EncodingVersion::xcdr2; e.delimited = true; break;
    case 0x0002:
    case 0x0003:
    case 0x000a:
    case 0x000b:
      throw DecodeError(encapsulation_name(e.id) + " is the encoding of @mutable types, which cannot be decoded", 0);
    default: throw DecodeError(encapsulation_name(e.id) + ": not CDR data", 0);
  }
  return e;
}

Value decode(const Type& type, std::span<const std::byte> data, const DecodeOptions& options) {
  const Encapsulation enc = read_encapsulation(data);
  Decoder d(data.data() + kHeaderBytes, data.size() - kHeaderBytes, enc);
  Value v;
  d.top(type, v);
  if (!options.allow_trailing && d.remaining() > 3) {
    throw DecodeError(std::to_string(d.remaining()) + " bytes left after a complete " + type.name +
                          ": the data is not of this type",
                      d.position() + kHeaderBytes);
  }
  return v;
}

}  // namespace sa::cdr
