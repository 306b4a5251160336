#include "sa/camera_relay/jpeg.hpp"

#include <turbojpeg.h>

#include <new>

#include "sa/common/error.hpp"

namespace sa::camera_relay {

JpegEncoder::JpegEncoder(int quality, int max_width, int max_height) : quality_(quality) {
  if (quality < 1 || quality > 100) throw ConfigError("JPEG quality " + std::to_string(quality) + " must be in 1..100");
  handle_ = tjInitCompress();
  if (handle_ == nullptr) throw RuntimeError(std::string("tjInitCompress failed: ") + tjGetErrorStr2(nullptr));
  if (!reserve(max_width, max_height)) {
    tjDestroy(handle_);
    throw RuntimeError("cannot allocate the JPEG buffer");
  }
}

JpegEncoder::~JpegEncoder() {
  if (buffer_ != nullptr) tjFree(buffer_);
  if (handle_ != nullptr) tjDestroy(handle_);
}

bool JpegEncoder::reserve(int width, int height) noexcept {
  const unsigned long need = tjBufSize(width, height, TJSAMP_420);
  if (need == static_cast<unsigned long>(-1)) {
    error_ = "invalid image size";
    return false;
  }
  if (need <= capacity_) return true;
  unsigned char* b = tjAlloc(static_cast<int>(need));
  if (b == nullptr) {
    error_ = "out of memory";
    return false;
  }
  if (buffer_ != nullptr) tjFree(buffer_);
  buffer_ = b;
  capacity_ = need;
  return true;
}

bool JpegEncoder::encode_rgb(const uint8_t* rgb, int width, int height, std::span<const uint8_t>& out) noexcept {
  if (rgb == nullptr || width <= 0 || height <= 0) {
    error_ = "empty image";
    return false;
  }
  if (!reserve(width, height)) return false;
  unsigned long size = capacity_;
  unsigned char* buf = buffer_;
  // NOREALLOC: the buffer holds tjBufSize() bytes, the worst case for this size.
  const int rc = tjCompress2(handle_, rgb, width, 0, height, TJPF_RGB, &buf, &size, TJSAMP_420, quality_,
                             TJFLAG_NOREALLOC | TJFLAG_FASTDCT);
  if (rc != 0) {
    error_ = tjGetErrorStr2(handle_);
    return false;
  }
  out = std::span<const uint8_t>(buffer_, size);
  return true;
}

JpegDecoder::JpegDecoder() {
  handle_ = tjInitDecompress();
  if (handle_ == nullptr) throw RuntimeError(std::string("tjInitDecompress failed: ") + tjGetErrorStr2(nullptr));
}

JpegDecoder::~JpegDecoder() {
  if (handle_ != nullptr) tjDestroy(handle_);
}

void JpegDecoder::reset() noexcept {
  // After a failed header read TurboJPEG 2.1 leaves the handle in a state where the next,
  // valid image fails too ("missing SOS marker"): start over with a fresh handle.
  tjhandle fresh = tjInitDecompress();
  if (fresh != nullptr) {
    tjDestroy(handle_);
    handle_ = fresh;
  }
}

bool JpegDecoder::header(const uint8_t* data, size_t size, int& width, int& height) noexcept {
  int subsamp = 0, colorspace = 0;
  if (data == nullptr || size < 4) {
    error_ = "not a JPEG image: no data";
    return false;
  }
  const bool ok = tjDecompressHeader3(handle_, data, static_cast<unsigned long>(size), &width, &height, &subsamp,
                                      &colorspace) == 0 &&
                  width > 0 && height > 0;
  if (!ok) {
    error_ = std::string("not a JPEG image: ") + tjGetErrorStr2(handle_);
    reset();
  }
  return ok;
}

bool JpegDecoder::decode_rgb(const uint8_t* data, size_t size, RgbImage& out) noexcept {
  try {
    int w = 0, h = 0;
    if (!header(data, size, w, h)) return false;
    if (w > 16384 || h > 16384) {
      error_ = "JPEG image too large (" + std::to_string(w) + "x" + std::to_string(h) + ")";
      return false;
    }
    out.resize(w, h);
    // STOPONWARNING: a truncated or corrupt stream is an error, not a half-grey picture.
    const int rc = tjDecompress2(handle_, data, static_cast<unsigned long>(size), out.pixels.data(), w, 0, h, TJPF_RGB,
                                 TJFLAG_STOPONWARNING);
    if (rc != 0) {
      error_ = std::string("corrupt JPEG data: ") + tjGetErrorStr2(handle_);
      reset();
      return false;
    }
    return true;
  } catch (const std::bad_alloc&) {
    error_ = "out of memory";
    return false;
  }
}

}  // namespace sa::camera_relay
