#pragma once
// Reading the few fields the logger needs straight from serialized samples, without
// decoding the whole type: the leading sa::msg::SampleHeader {string<31> source; uint64 seq;
// int64 stamp_ns} of every project sample, and the capture time of a
// foxglove::CompressedImage (which has no header).
//
// Input: one serialized sample *including* its 4-byte encapsulation header, exactly as
// dds_takecdr + ddsi_serdata_to_ser give it. Supported encapsulations:
//   00 00 / 00 01  XCDR1 big / little endian (8-byte alignment of 64-bit fields)
//   00 06 / 00 07  PLAIN_CDR2 big / little endian (alignment at most 4)
//   00 08 / 00 09  DELIMITED_CDR2 (a 4-byte DHEADER precedes the top-level struct)
// Alignment is relative to the first byte after the encapsulation header.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace sa::logger {

struct SampleHeader {
  std::string_view source;  // points into the input bytes (without the NUL)
  uint64_t seq = 0;
  int64_t stamp_ns = 0;     // deployment clock, ns
};

// Parses the leading SampleHeader. Returns false (and leaves `out` unspecified) when the bytes
// are too short, the encapsulation is unknown, or the source string is malformed
// (length 0 or above 32 including the NUL, or no terminating NUL). Never reads out of bounds.
bool parse_sample_header(std::span<const std::byte> cdr, SampleHeader& out) noexcept;

// Parses foxglove::CompressedImage.timestamp {uint32 sec; uint32 nsec} into ns.
// Returns false for short input, an unknown encapsulation or nsec >= 1e9.
bool parse_image_stamp(std::span<const std::byte> cdr, int64_t& stamp_ns) noexcept;

}  // namespace sa::logger
