#pragma once
// From a captured frame (rgb8, yuyv or jpeg) to the bytes that go on the image topic:
//   jpeg      JPEG at the configured quality; MJPEG device frames pass through unchanged
//             unless reencode_jpeg (then decoded and encoded again at `quality`)
//   raw_rgb8  the RGB8 pixels (YUYV converted, JPEG decoded)
// The strings are the CompressedImage `format` values ("jpeg", "raw_rgb8").
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "sa/camera_relay/image.hpp"
#include "sa/camera_relay/jpeg.hpp"

namespace sa::camera_relay {

enum class OutputFormat { jpeg, raw_rgb8 };
std::string_view to_string(OutputFormat f);
// Throws ConfigError naming the valid values.
OutputFormat output_format_from_string(std::string_view s, const std::string& where);

struct EncodedFrame {
  std::span<const uint8_t> bytes;  // valid until the next encode() (or the source's next capture)
  OutputFormat format = OutputFormat::jpeg;
  int width = 0;
  int height = 0;
  double encode_ms = 0.0;  // conversion + compression time of this frame
};

class FrameEncoder {
 public:
  FrameEncoder(OutputFormat format, int quality, int max_width, int max_height, bool reencode_jpeg = false);

  // False (error() says why) for a frame that cannot be converted, e.g. corrupt MJPEG data.
  bool encode(const Frame& in, EncodedFrame& out) noexcept;
  const std::string& error() const { return error_; }
  OutputFormat format() const { return format_; }

 private:
  OutputFormat format_;
  bool reencode_;
  JpegEncoder jpeg_;
  JpegDecoder decoder_;
  RgbImage scratch_;
  std::string error_;
};

}  // namespace sa::camera_relay
