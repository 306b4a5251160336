#include "sa/camera_relay/encoder.hpp"

#include <new>

#include "sa/common/error.hpp"
#include "sa/common/time.hpp"

namespace sa::camera_relay {

std::string_view to_string(OutputFormat f) { return f == OutputFormat::jpeg ? "jpeg" : "raw_rgb8"; }

OutputFormat output_format_from_string(std::string_view s, const std::string& where) {
  if (s == "jpeg") return OutputFormat::jpeg;
  if (s == "raw" || s == "raw_rgb8") return OutputFormat::raw_rgb8;
  throw ConfigError(where + ": format '" + std::string(s) + "' must be one of: jpeg, raw");
}

FrameEncoder::FrameEncoder(OutputFormat format, int quality, int max_width, int max_height, bool reencode_jpeg)
    : format_(format), reencode_(reencode_jpeg), jpeg_(quality, max_width, max_height) {
  scratch_.resize(max_width, max_height);
  scratch_.pixels.reserve(static_cast<size_t>(max_width) * static_cast<size_t>(max_height) * 3);
}

bool FrameEncoder::encode(const Frame& in, EncodedFrame& out) noexcept {
  const int64_t t0 = monotonic_now_ns();
  out.width = in.width;
  out.height = in.height;
  out.format = format_;
  const uint8_t* rgb = nullptr;
  try {
    switch (in.format) {
      case PixelFormat::rgb8:
        if (in.size < static_cast<size_t>(in.width) * static_cast<size_t>(in.height) * 3) {
          error_ = "short rgb8 frame";
          return false;
        }
        rgb = in.data;
        break;
      case PixelFormat::yuyv:
        if (in.width % 2 != 0 || in.size < static_cast<size_t>(in.width) * static_cast<size_t>(in.height) * 2) {
          error_ = "short or odd-width yuyv frame";
          return false;
        }
        scratch_.resize(in.width, in.height);
        yuyv_to_rgb(in.data, in.width, in.height, scratch_.pixels.data());
        rgb = scratch_.pixels.data();
        break;
      case PixelFormat::jpeg:
        if (format_ == OutputFormat::jpeg && !reencode_) {
          out.bytes = std::span<const uint8_t>(in.data, in.size);
          out.encode_ms = 1e-6 * static_cast<double>(monotonic_now_ns() - t0);
          return true;
        }
        if (!decoder_.decode_rgb(in.data, in.size, scratch_)) {
          error_ = decoder_.error();
          return false;
        }
        out.width = scratch_.width;
        out.height = scratch_.height;
        rgb = scratch_.pixels.data();
        break;
    }
  } catch (const std::bad_alloc&) {
    error_ = "out of memory";
    return false;
  }
  if (format_ == OutputFormat::raw_rgb8) {
    out.bytes = std::span<const uint8_t>(rgb, static_cast<size_t>(out.width) * static_cast<size_t>(out.height) * 3);
  } else if (!jpeg_.encode_rgb(rgb, out.width, out.height, out.bytes)) {
    error_ = jpeg_.error();
    return false;
  }
  out.encode_ms = 1e-6 * static_cast<double>(monotonic_now_ns() - t0);
  return true;
}

}  // namespace sa::camera_relay
