#pragma once
// CDR decoding against a run-time Type. Input is one serialized sample *including* its
// 4-byte encapsulation header, as dds_takecdr + ddsi_serdata_to_ser or an MCAP `cdr`
// message give it.
//
//   header        encoding                 decoded as
//   00 00 / 00 01 CDR (XCDR1) BE / LE      final and appendable structs, 8-byte alignment
//   00 06 / 00 07 PLAIN_CDR2 BE / LE       final structs, 4-byte max alignment, DHEADER before
//                                          sequences/arrays of non-primitive elements
//   00 08 / 00 09 DELIMITED_CDR2 BE / LE   as PLAIN_CDR2, appendable structs carry a DHEADER
//   00 02/03, 0a/0b PL_CDR(2)              rejected: mutable types are not supported
// Alignment is relative to the first byte after the header. Enums are 4 bytes in XCDR1
// and bit_bound/8 bytes in XCDR2; booleans must be 0 or 1.
//
// Malformed input (truncated buffers, lengths past the end, sequences longer than their
// bound, unterminated strings, invalid booleans, unread trailing bytes) throws DecodeError
// naming the field and byte offset; it never reads out of bounds and never allocates more
// than the input size justifies.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "sa/cdr/types.hpp"
#include "sa/cdr/value.hpp"
#include "sa/common/error.hpp"

namespace sa::cdr {

class DecodeError : public sa::RuntimeError {
 public:
  DecodeError(const std::string& what, size_t offset) : sa::RuntimeError(what), offset_(offset) {}
  // Byte offset into the input (including the 4-byte header) where decoding failed.
  size_t offset() const noexcept { return offset_; }

 private:
  size_t offset_;
};

enum class EncodingVersion : uint8_t { xcdr1, xcdr2 };

struct Encapsulation {
  uint16_t id = 0;          // representation identifier, e.g. 0x0001
  uint16_t options = 0;     // low 2 bits: padding bytes at the end (XCDR2)
  bool little_endian = true;
  EncodingVersion version = EncodingVersion::xcdr1;
  bool delimited = false;   // D_CDR2: appendable top-level type
};

// Reads and checks the 4-byte header. Throws DecodeError for short input and for the
// parameter-list encodings (mutable types).
Encapsulation read_encapsulation(std::span<const std::byte> data);

// Human-readable name of a representation identifier ("XCDR1 little-endian").
std::string encapsulation_name(uint16_t id);

struct DecodeOptions {
  // Accept bytes left over after the sample. By default at most 3 (alignment padding)
  // are accepted: more means the data is not of this type.
  bool allow_trailing = false;
};

// Decodes one sample of `type` (a struct, or any other type). Throws DecodeError.
Value decode(const Type& type, std::span<const std::byte> data, const DecodeOptions& options = {});

inline Value decode(const Type& type, const void* data, size_t size, const DecodeOptions& options = {}) {
  return decode(type, std::span<const std::byte>(static_cast<const std::byte*>(data), size), options);
}

}  // namespace sa::cdr
