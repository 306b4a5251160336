#pragma once
// Linux video devices (/dev/videoN) through V4L2: webcams and RealSense colour streams,
// MJPEG or YUYV, memory-mapped streaming I/O.
//
// Mode negotiation is pure code (choose_mode) so that it is tested without a device:
//   1. formats: MJPEG (fourcc MJPG or JPEG) and YUYV; "auto" prefers MJPEG (no encoding
//      needed, less USB bandwidth), a named format allows only that one;
//   2. size: the exact requested size, else the smallest mode covering it (both sides >=),
//      else the largest mode;
//   3. frame rate: the smallest offered rate >= the request, else the highest offered.
// The driver may still adjust the mode in VIDIOC_S_FMT; the source reports what it got.
#include <cstdint>
#include <string>
#include <vector>

#include "sa/camera_relay/frame_source.hpp"
#include "sa/common/time.hpp"

namespace sa::camera_relay {

constexpr uint32_t make_fourcc(char a, char b, char c, char d) {
  return static_cast<uint32_t>(static_cast<uint8_t>(a)) | (static_cast<uint32_t>(static_cast<uint8_t>(b)) << 8) |
         (static_cast<uint32_t>(static_cast<uint8_t>(c)) << 16) | (static_cast<uint32_t>(static_cast<uint8_t>(d)) << 24);
}
inline constexpr uint32_t kFourccMjpg = make_fourcc('M', 'J', 'P', 'G');
inline constexpr uint32_t kFourccJpeg = make_fourcc('J', 'P', 'E', 'G');
inline constexpr uint32_t kFourccYuyv = make_fourcc('Y', 'U', 'Y', 'V');
std::string fourcc_string(uint32_t fourcc);

// One frame size of one pixel format as a device offers it, with its frame rates (fps).
struct V4l2Mode {
  uint32_t fourcc = 0;
  uint32_t width = 0, height = 0;
  std::vector<double> fps;  // empty: the device does not say (the request is used)
};

struct V4l2Request {
  uint32_t width = 640, height = 480;
  double fps = 30.0;
  std::string pixel_format = "auto";  // auto | mjpeg | yuyv
};

struct V4l2Choice {
  uint32_t fourcc = 0;
  uint32_t width = 0, height = 0;
  double fps = 0.0;
  bool exact = false;  // size and rate as requested
};

// Throws ConfigError (prefixed with `where`) if pixel_format is unknown or the device offers
// none of the supported formats (the message lists what it offers).
V4l2Choice choose_mode(const std::vector<V4l2Mode>& modes, const V4l2Request& request, const std::string& where);

struct V4l2Config {
  std::string device = "/dev/video0";
  V4l2Request request;
  int buffers = 4;  // mmap buffers queued in the driver
};

class V4l2Source final : public FrameSource {
 public:
  // `clock`: the deployment clock, to stamp frames from the driver's monotonic timestamps.
  V4l2Source(V4l2Config config, const Clock& clock, std::string where);
  ~V4l2Source() override;
  std::string_view kind() const override { return "v4l2"; }
  bool device_paced() const override { return true; }
  // Opens the device, negotiates the mode, maps the buffers and starts streaming. Throws
  // ConfigError for a missing device, a non-capture device or no usable format.
  void start() override;
  void stop() noexcept override;
  // Waits up to timeout_ns for a frame; drains the queue and returns the newest one
  // (older queued frames count as dropped), copied out of the driver buffer.
  CaptureStatus capture(int64_t now_ns, int64_t timeout_ns, Frame& out) noexcept override;

  // The device's modes (valid after start()).
  const std::vector<V4l2Mode>& modes() const { return modes_; }
  const V4l2Choice& negotiated() const { return got_; }
  const std::string& card() const { return card_; }
  uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  std::vector<V4l2Mode> enumerate();

  V4l2Config config_;
  const Clock& clock_;
  std::string where_;
  int fd_ = -1;
  struct Buffer {
    void* start = nullptr;
    size_t length = 0;
  };
  std::vector<Buffer> buffers_;
  std::vector<uint8_t> copy_;
  std::vector<V4l2Mode> modes_;
  V4l2Choice got_;
  std::string card_;
  bool streaming_ = false;
  std::atomic<uint64_t> dropped_{0};
};

}  // namespace sa::camera_relay
