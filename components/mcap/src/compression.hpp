#pragma once
// zstd and LZ4-frame compression of chunk records (internal).
#include <cstddef>
#include <memory>
#include <span>

#include "sa/mcap/types.hpp"

namespace sa::mcap::detail {

// Reusable compressor: keeps its codec context between chunks so that compressing
// a chunk allocates nothing once `out` has grown.
class Compressor {
 public:
  Compressor(Compression c, int zstd_level);
  ~Compressor();
  Compressor(const Compressor&) = delete;
  Compressor& operator=(const Compressor&) = delete;

  Compression compression() const noexcept { return compression_; }
  // Upper bound of the compressed size of `n` input bytes.
  std::size_t bound(std::size_t n) const noexcept;
  // Compresses `in` into out[0, bound(in.size())); returns the compressed size.
  // Throws ParseError (as a codec failure) on error; `none` copies.
  std::size_t compress(std::span<const std::byte> in, std::byte* out, std::size_t capacity);

 private:
  struct Contexts;
  Compression compression_;
  int level_;
  std::unique_ptr<Contexts> ctx_;
};

// Decompresses `in` into `out` (resized to `size`), requiring exactly `size` bytes.
void decompress(Compression c, std::span<const std::byte> in, std::size_t size, Bytes& out);

}  // namespace sa::mcap::detail
