#include <algorithm>

#include "sa/camera_relay/image.hpp"

namespace sa::camera_relay {
namespace {

inline uint8_t clamp8(int x) { return static_cast<uint8_t>(std::clamp(x, 0, 255)); }

}  // namespace

std::string_view to_string(PixelFormat f) {
  switch (f) {
    case PixelFormat::rgb8: return "rgb8";
    case PixelFormat::yuyv: return "yuyv";
    case PixelFormat::jpeg: return "jpeg";
  }
  return "?";
}

void yuyv_to_rgb(const uint8_t* in, int width, int height, uint8_t* out) noexcept {
  // BT.601 limited range in 8.8 fixed point:
  //   R = 1.164 (Y-16) + 1.596 (V-128)
  //   G = 1.164 (Y-16) - 0.392 (U-128) - 0.813 (V-128)
  //   B = 1.164 (Y-16) + 2.017 (U-128)
  const size_t pairs = static_cast<size_t>(width / 2) * static_cast<size_t>(height);
  for (size_t i = 0; i < pairs; ++i) {
    const uint8_t* p = in + 4 * i;
    const int u = p[1] - 128, v = p[3] - 128;
    const int r = 409 * v, g = -100 * u - 208 * v, b = 516 * u;
    for (int k = 0; k < 2; ++k) {
      const int y = 298 * (p[2 * k] - 16) + 128;
      uint8_t* o = out + 6 * i + 3 * k;
      o[0] = clamp8((y + r) >> 8);
      o[1] = clamp8((y + g) >> 8);
      o[2] = clamp8((y + b) >> 8);
    }
  }
}

}  // namespace sa::camera_relay
