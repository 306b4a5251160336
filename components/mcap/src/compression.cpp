#include "compression.hpp"

#include <lz4frame.h>
#define ZSTD_STATIC_LINKING_ONLY  // ZSTD_decompressBound
#include <zstd.h>

#include <cstring>
#include <string>

#include "wire.hpp"

namespace sa::mcap::detail {

struct Compressor::Contexts {
  ZSTD_CCtx* zstd = nullptr;
  LZ4F_cctx* lz4 = nullptr;
  ~Contexts() {
    if (zstd != nullptr) ZSTD_freeCCtx(zstd);
    if (lz4 != nullptr) LZ4F_freeCompressionContext(lz4);
  }
};

namespace {

LZ4F_preferences_t lz4_prefs(std::size_t content_size) {
  LZ4F_preferences_t p;
  std::memset(&p, 0, sizeof p);
  p.frameInfo.blockSizeID = LZ4F_max4MB;
  p.frameInfo.blockMode = LZ4F_blockLinked;
  p.frameInfo.contentSize = content_size;                    // lets decoders size their output
  p.frameInfo.contentChecksumFlag = LZ4F_noContentChecksum;  // the chunk CRC covers it
  p.compressionLevel = 0;                                    // default fast mode
  return p;
}

}  // namespace

Compressor::Compressor(Compression c, int zstd_level)
    : compression_(c), level_(zstd_level), ctx_(std::make_unique<Contexts>()) {
  if (c == Compression::zstd) {
    ctx_->zstd = ZSTD_createCCtx();
    if (ctx_->zstd == nullptr) throw ParseError("ZSTD_createCCtx failed");
    ZSTD_CCtx_setParameter(ctx_->zstd, ZSTD_c_compressionLevel, level_);
    ZSTD_CCtx_setParameter(ctx_->zstd, ZSTD_c_contentSizeFlag, 1);
    ZSTD_CCtx_setParameter(ctx_->zstd, ZSTD_c_checksumFlag, 0);
  } else if (c == Compression::lz4) {
    if (LZ4F_isError(LZ4F_createCompressionContext(&ctx_->lz4, LZ4F_VERSION))) {
      throw ParseError("LZ4F_createCompressionContext failed");
    }
  }
}

Compressor::~Compressor() = default;

std::size_t Compressor::bound(std::size_t n) const noexcept {
  switch (compression_) {
    case Compression::zstd:
      return ZSTD_compressBound(n);
    case Compression::lz4: {
      const auto p = lz4_prefs(n);
      return LZ4F_compressFrameBound(n, &p);
    }
    case Compression::none:
      break;
  }
  return n;
}

std::size_t Compressor::compress(std::span<const std::byte> in, std::byte* out, std::size_t capacity) {
  switch (compression_) {
    case Compression::zstd: {
      const std::size_t r = ZSTD_compress2(ctx_->zstd, out, capacity, in.data(), in.size());
      if (ZSTD_isError(r)) throw ParseError(std::string("zstd compression failed: ") + ZSTD_getErrorName(r));
      return r;
    }
    case Compression::lz4: {
      const auto p = lz4_prefs(in.size());
      // Begin/update/end on a kept context: LZ4F_compressFrame would allocate one per call.
      std::size_t n = LZ4F_compressBegin(ctx_->lz4, out, capacity, &p);
      if (LZ4F_isError(n)) throw ParseError(std::string("lz4 compression failed: ") + LZ4F_getErrorName(n));
      std::size_t total = n;
      n = LZ4F_compressUpdate(ctx_->lz4, out + total, capacity - total, in.data(), in.size(), nullptr);
      if (LZ4F_isError(n)) throw ParseError(std::string("lz4 compression failed: ") + LZ4F_getErrorName(n));
      total += n;
      n = LZ4F_compressEnd(ctx_->lz4, out + total, capacity - total, nullptr);
      if (LZ4F_isError(n)) throw ParseError(std::string("lz4 compression failed: ") + LZ4F_getErrorName(n));
      return total + n;
    }
    case Compression::none:
      break;
  }
  if (in.size() > capacity) throw ParseError("output buffer too small");
  if (!in.empty()) std::memcpy(out, in.data(), in.size());
  return in.size();
}

namespace {

void decompress_zstd(std::span<const std::byte> in, std::size_t size, Bytes& out) {
  const unsigned long long declared = ZSTD_getFrameContentSize(in.data(), in.size());
  if (declared == ZSTD_CONTENTSIZE_ERROR) throw ParseError("zstd data is not a zstd frame");
  if (declared != ZSTD_CONTENTSIZE_UNKNOWN && declared != size) {
    throw ParseError("zstd frame holds " + std::to_string(declared) + " bytes, chunk says " + std::to_string(size));
  }
  // Never allocate more than the frame can possibly produce (hostile sizes).
  const unsigned long long bound = ZSTD_decompressBound(in.data(), in.size());
  if (bound == ZSTD_CONTENTSIZE_ERROR || size > bound) {
    throw ParseError("zstd data cannot decompress to the chunk's " + std::to_string(size) + " bytes");
  }
  out.resize(size);
  const std::size_t r = ZSTD_decompress(out.data(), out.size(), in.data(), in.size());
  if (ZSTD_isError(r)) throw ParseError(std::string("zstd decompression failed: ") + ZSTD_getErrorName(r));
  if (r != size) {
    throw ParseError("zstd decompressed " + std::to_string(r) + " bytes, chunk says " + std::to_string(size));
  }
}

void decompress_lz4(std::span<const std::byte> in, std::size_t size, Bytes& out) {
  LZ4F_dctx* dctx = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&dctx, LZ4F_VERSION))) {
    throw ParseError("LZ4F_createDecompressionContext failed");
  }
  struct Free {
    LZ4F_dctx* d;
    ~Free() { LZ4F_freeDecompressionContext(d); }
  } guard{dctx};
  // LZ4 cannot expand input more than 255:1 (plus frame overhead): reject
  // hostile sizes before allocating.
  if (size > in.size() * 255 + 65536) {
    throw ParseError("lz4 data of " + std::to_string(in.size()) + " bytes cannot decompress to the chunk's " +
                     std::to_string(size) + " bytes");
  }
  out.resize(size);
  std::size_t in_pos = 0;
  std::size_t out_pos = 0;
  // Several concatenated frames are allowed; stop when the input is used up.
  while (in_pos < in.size()) {
    std::size_t dst = out.size() - out_pos;
    std::size_t src = in.size() - in_pos;
    const std::size_t r = LZ4F_decompress(dctx, out.data() + out_pos, &dst, in.data() + in_pos, &src, nullptr);
    if (LZ4F_isError(r)) throw ParseError(std::string("lz4 decompression failed: ") + LZ4F_getErrorName(r));
    in_pos += src;
    out_pos += dst;
    if (r != 0 && src == 0 && dst == 0) {
      throw ParseError("lz4 data decompresses to more than the chunk's " + std::to_string(size) + " bytes");
    }
    if (r != 0 && in_pos == in.size()) throw ParseError("lz4 frame is truncated");
  }
  if (out_pos != size) {
    throw ParseError("lz4 decompressed " + std::to_string(out_pos) + " bytes, chunk says " + std::to_string(size));
  }
}

}  // namespace

void decompress(Compression c, std::span<const std::byte> in, std::size_t size, Bytes& out) {
  switch (c) {
    case Compression::zstd:
      decompress_zstd(in, size, out);
      return;
    case Compression::lz4:
      decompress_lz4(in, size, out);
      return;
    case Compression::none:
      break;
  }
  if (in.size() != size) {
    throw ParseError("uncompressed chunk holds " + std::to_string(in.size()) + " bytes, chunk says " +
                     std::to_string(size));
  }
  out.assign(in.begin(), in.end());
}

}  // namespace sa::mcap::detail
