#pragma once
// Image buffers and frame views shared by the frame sources, the encoder and the viewer.
//
// Pixel layout: row-major, top row first, no padding between rows. rgb8 is 3 bytes per
// pixel (R, G, B); yuyv is 2 bytes per pixel (Y0 U Y1 V per pixel pair, BT.601 limited
// range as UVC webcams deliver it); jpeg is a complete JFIF/EXIF byte stream.
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

namespace sa::camera_relay {

enum class PixelFormat { rgb8, yuyv, jpeg };
std::string_view to_string(PixelFormat f);

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
};

// An owning RGB8 image. Resizing allocates; the steady state reuses the buffer.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> pixels;  // width * height * 3

  RgbImage() = default;
  RgbImage(int w, int h) { resize(w, h); }
  void resize(int w, int h) {
    width = w;
    height = h;
    pixels.resize(static_cast<size_t>(w) * static_cast<size_t>(h) * 3);
  }
  uint8_t* row(int y) { return pixels.data() + static_cast<size_t>(y) * static_cast<size_t>(width) * 3; }
  const uint8_t* row(int y) const { return pixels.data() + static_cast<size_t>(y) * static_cast<size_t>(width) * 3; }
  Rgb at(int x, int y) const {
    const uint8_t* p = row(y) + 3 * x;
    return {p[0], p[1], p[2]};
  }
};

// A captured frame as a view: the memory belongs to the source and stays valid until the
// source's next capture. `capture_ns` is on the deployment clock (wall or simulated).
struct Frame {
  PixelFormat format = PixelFormat::rgb8;
  int width = 0;
  int height = 0;
  const uint8_t* data = nullptr;
  size_t size = 0;  // bytes
  int64_t capture_ns = 0;
};

// BT.601 limited-range YUYV (4:2:2) to RGB8. `width` must be even; `out` holds width*height*3.
void yuyv_to_rgb(const uint8_t* yuyv, int width, int height, uint8_t* out) noexcept;

}  // namespace sa::camera_relay
