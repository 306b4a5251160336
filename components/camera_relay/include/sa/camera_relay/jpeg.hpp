#pragma once
// JPEG through libjpeg-turbo's TurboJPEG API, with preallocated buffers: encoding a frame
// no larger than the largest seen before does not allocate.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "sa/camera_relay/image.hpp"

namespace sa::camera_relay {

class JpegEncoder {
 public:
  // quality 1..100 (libjpeg scale); chroma subsampling 4:2:0. Throws RuntimeError if
  // TurboJPEG cannot be initialised, ConfigError for a quality out of range.
  explicit JpegEncoder(int quality = 80, int max_width = 640, int max_height = 480);
  ~JpegEncoder();
  JpegEncoder(const JpegEncoder&) = delete;
  JpegEncoder& operator=(const JpegEncoder&) = delete;

  int quality() const { return quality_; }

  // Encodes a width x height RGB8 image. On success `out` views the JPEG bytes (valid until
  // the next call). A frame larger than any before grows the buffer once (allocation);
  // returns false on failure (error()).
  bool encode_rgb(const uint8_t* rgb, int width, int height, std::span<const uint8_t>& out) noexcept;
  const char* error() const { return error_; }

 private:
  bool reserve(int width, int height) noexcept;

  void* handle_ = nullptr;
  int quality_;
  unsigned char* buffer_ = nullptr;
  unsigned long capacity_ = 0;
  const char* error_ = "";
};

class JpegDecoder {
 public:
  JpegDecoder();  // throws RuntimeError if TurboJPEG cannot be initialised
  ~JpegDecoder();
  JpegDecoder(const JpegDecoder&) = delete;
  JpegDecoder& operator=(const JpegDecoder&) = delete;

  // Image size from the JPEG header; false if the data is not a readable JPEG.
  bool header(const uint8_t* data, size_t size, int& width, int& height) noexcept;  // sets error()
  // Decodes to RGB8 into `out`, resizing it (allocates only when the size grows). Returns
  // false for data that is not a complete, valid JPEG (error() says why).
  bool decode_rgb(const uint8_t* data, size_t size, RgbImage& out) noexcept;
  const std::string& error() const { return error_; }

 private:
  void reset() noexcept;
  void* handle_ = nullptr;
  std::string error_;
};

}  // namespace sa::camera_relay
