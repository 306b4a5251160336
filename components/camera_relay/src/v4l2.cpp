#include "sa/camera_relay/v4l2.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <set>

#include <fmt/format.h>

#include "sa/common/error.hpp"

namespace sa::camera_relay {
namespace {

int xioctl(int fd, unsigned long request, void* arg) {
  int r;
  do {
    r = ioctl(fd, request, arg);
  } while (r == -1 && errno == EINTR);
  return r;
}

bool is_jpeg_fourcc(uint32_t f) { return f == kFourccMjpg || f == kFourccJpeg; }

uint64_t area(uint32_t w, uint32_t h) { return static_cast<uint64_t>(w) * h; }

uint32_t clamp_step(uint32_t want, uint32_t lo, uint32_t hi, uint32_t step) {
  uint32_t v = std::clamp(want, lo, hi);
  if (step > 1) v = lo + (v - lo) / step * step;
  return v;
}

}  // namespace

std::string fourcc_string(uint32_t f) {
  std::string s;
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((f >> (8 * i)) & 0xFF);
    s += (c >= 32 && c < 127) ? c : '?';
  }
  return s;
}

V4l2Choice choose_mode(const std::vector<V4l2Mode>& modes, const V4l2Request& req, const std::string& where) {
  bool want_jpeg = true, want_yuyv = true;
  if (req.pixel_format == "mjpeg") {
    want_yuyv = false;
  } else if (req.pixel_format == "yuyv") {
    want_jpeg = false;
  } else if (req.pixel_format != "auto") {
    throw ConfigError(where + ": pixel_format '" + req.pixel_format + "' must be one of: auto, mjpeg, yuyv");
  }
  const auto allowed = [&](uint32_t f) { return (want_jpeg && is_jpeg_fourcc(f)) || (want_yuyv && f == kFourccYuyv); };
  // Rank: size class (0 exact, 1 smallest covering, 2 largest), then the area distance, then
  // the format preference (MJPEG first).
  const V4l2Mode* best = nullptr;
  std::tuple<int, uint64_t, int> best_rank{};
  const uint64_t want_area = area(req.width, req.height);
  for (const auto& m : modes) {
    if (!allowed(m.fourcc)) continue;
    int cls;
    uint64_t dist;
    if (m.width == req.width && m.height == req.height) {
      cls = 0;
      dist = 0;
    } else if (m.width >= req.width && m.height >= req.height) {
      cls = 1;
      dist = area(m.width, m.height) - want_area;
    } else {
      cls = 2;
      dist = UINT64_MAX - area(m.width, m.height);  // larger is better
    }
    const std::tuple<int, uint64_t, int> rank{cls, dist, is_jpeg_fourcc(m.fourcc) ? 0 : 1};
    if (best == nullptr || rank < best_rank) {
      best = &m;
      best_rank = rank;
    }
  }
  if (best == nullptr) {
    std::set<std::string> offered;
    for (const auto& m : modes) offered.insert(fourcc_string(m.fourcc));
    std::string list;
    for (const auto& s : offered) list += (list.empty() ? "" : ", ") + s;
    throw ConfigError(where + ": the device offers no " +
                      (req.pixel_format == "auto" ? std::string("MJPEG or YUYV") : req.pixel_format) +
                      " format (it offers: " + (list.empty() ? std::string("nothing") : list) + ")");
  }
  V4l2Choice c;
  c.fourcc = best->fourcc;
  c.width = best->width;
  c.height = best->height;
  if (best->fps.empty()) {
    c.fps = req.fps;
  } else {
    double above = 0.0, highest = 0.0;
    for (double f : best->fps) {
      highest = std::max(highest, f);
      if (f >= req.fps - 1e-6 && (above == 0.0 || f < above)) above = f;
    }
    c.fps = above > 0.0 ? above : highest;
  }
  c.exact = std::get<0>(best_rank) == 0 && std::abs(c.fps - req.fps) < 1e-6;
  return c;
}

V4l2Source::V4l2Source(V4l2Config config, const Clock& clock, std::string where)
    : config_(std::move(config)), clock_(clock), where_(std::move(where)) {
  if (config_.buffers < 2 || config_.buffers > 32) {
    throw ConfigError(where_ + ": buffers = " + std::to_string(config_.buffers) + " must be in 2..32");
  }
}

V4l2Source::~V4l2Source() { stop(); }

std::vector<V4l2Mode> V4l2Source::enumerate() {
  std::vector<V4l2Mode> out;
  const V4l2Request& req = config_.request;
  for (uint32_t i = 0;; ++i) {
    v4l2_fmtdesc fd{};
    fd.index = i;
    fd.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(fd_, VIDIOC_ENUM_FMT, &fd) != 0) break;
    std::vector<std::pair<uint32_t, uint32_t>> sizes;
    for (uint32_t j = 0;; ++j) {
      v4l2_frmsizeenum fs{};
      fs.index = j;
      fs.pixel_format = fd.pixelformat;
      if (xioctl(fd_, VIDIOC_ENUM_FRAMESIZES, &fs) != 0) break;
      if (fs.type == V4L2_FRMSIZE_TYPE_DISCRETE) {
        sizes.emplace_back(fs.discrete.width, fs.discrete.height);
      } else {
        // Stepwise or continuous: the request, fitted into the range.
        const auto& s = fs.stepwise;
        sizes.emplace_back(clamp_step(req.width, s.min_width, s.max_width, s.step_width),
                           clamp_step(req.height, s.min_height, s.max_height, s.step_height));
        break;
      }
    }
    if (sizes.empty()) sizes.emplace_back(req.width, req.height);  // the driver does not enumerate
    for (const auto& [w, h] : sizes) {
      V4l2Mode m;
      m.fourcc = fd.pixelformat;
      m.width = w;
      m.height = h;
      for (uint32_t k = 0;; ++k) {
        v4l2_frmivalenum fi{};
        fi.index = k;
        fi.pixel_format = fd.pixelformat;
        fi.width = w;
        fi.height = h;
        if (xioctl(fd_, VIDIOC_ENUM_FRAMEINTERVALS, &fi) != 0) break;
        if (fi.type == V4L2_FRMIVAL_TYPE_DISCRETE) {
          if (fi.discrete.numerator > 0) m.fps.push_back(static_cast<double>(fi.discrete.denominator) / fi.discrete.numerator);
        } else {
          const auto& s = fi.stepwise;
          const double fmax = s.min.numerator > 0 ? static_cast<double>(s.min.denominator) / s.min.numerator : 0.0;
          const double fmin = s.max.numerator > 0 ? static_cast<double>(s.max.denominator) / s.max.numerator : 0.0;
          if (req.fps >= fmin && req.fps <= fmax) m.fps.push_back(req.fps);
          if (fmax > 0.0) m.fps.push_back(fmax);
          break;
        }
      }
      out.push_back(std::move(m));
    }
  }
  return out;
}

void V4l2Source::start() {
  if (fd_ >= 0) return;
  const std::string& dev = config_.device;
  fd_ = ::open(dev.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) {
    const int e = errno;
    throw ConfigError(fmt::format("{}: cannot open video device '{}': {}{}", where_, dev, std::strerror(e),
                                  e == ENOENT ? " (list the devices with `ls /dev/video*` or `v4l2-ctl --list-devices`)"
                                  : e == EACCES ? " (add the user to the 'video' group)"
                                                : ""));
  }
  try {
    v4l2_capability cap{};
    if (xioctl(fd_, VIDIOC_QUERYCAP, &cap) != 0) {
      throw ConfigError(fmt::format("{}: '{}' is not a V4L2 device ({})", where_, dev, std::strerror(errno)));
    }
    card_ = reinterpret_cast<const char*>(cap.card);
    const uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
    if (!(caps & V4L2_CAP_VIDEO_CAPTURE)) {
      throw ConfigError(fmt::format("{}: '{}' ({}) is not a video capture device (a metadata or output node? "
                                    "RealSense and many webcams expose several /dev/video nodes)",
                                    where_, dev, card_));
    }
    if (!(caps & V4L2_CAP_STREAMING)) {
      throw ConfigError(fmt::format("{}: '{}' ({}) does not support streaming I/O", where_, dev, card_));
    }
    modes_ = enumerate();
    const V4l2Choice want = choose_mode(modes_, config_.request, fmt::format("{} ({} {})", where_, dev, card_));

    v4l2_format f{};
    f.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    f.fmt.pix.width = want.width;
    f.fmt.pix.height = want.height;
    f.fmt.pix.pixelformat = want.fourcc;
    f.fmt.pix.field = V4L2_FIELD_ANY;
    if (xioctl(fd_, VIDIOC_S_FMT, &f) != 0) {
      throw ConfigError(fmt::format("{}: VIDIOC_S_FMT {} {}x{} on '{}' failed: {}", where_, fourcc_string(want.fourcc),
                                    want.width, want.height, dev, std::strerror(errno)));
    }
    got_.fourcc = f.fmt.pix.pixelformat;
    got_.width = f.fmt.pix.width;
    got_.height = f.fmt.pix.height;
    if (!is_jpeg_fourcc(got_.fourcc) && got_.fourcc != kFourccYuyv) {
      throw ConfigError(fmt::format("{}: the driver switched '{}' to unsupported format {}", where_, dev,
                                    fourcc_string(got_.fourcc)));
    }
    v4l2_streamparm sp{};
    sp.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    sp.parm.capture.timeperframe.numerator = 1000;
    sp.parm.capture.timeperframe.denominator = static_cast<uint32_t>(std::lround(want.fps * 1000.0));
    got_.fps = want.fps;
    if (xioctl(fd_, VIDIOC_S_PARM, &sp) == 0 && sp.parm.capture.timeperframe.numerator > 0) {
      got_.fps = static_cast<double>(sp.parm.capture.timeperframe.denominator) / sp.parm.capture.timeperframe.numerator;
    }
    got_.exact = got_.width == config_.request.width && got_.height == config_.request.height &&
                 std::abs(got_.fps - config_.request.fps) < 1e-3;

    v4l2_requestbuffers rb{};
    rb.count = static_cast<uint32_t>(config_.buffers);
    rb.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    rb.memory = V4L2_MEMORY_MMAP;
    if (xioctl(fd_, VIDIOC_REQBUFS, &rb) != 0 || rb.count < 2) {
      throw ConfigError(fmt::format("{}: '{}' cannot provide mmap buffers: {}", where_, dev, std::strerror(errno)));
    }
    size_t max_len = 0;
    for (uint32_t i = 0; i < rb.count; ++i) {
      v4l2_buffer b{};
      b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      b.memory = V4L2_MEMORY_MMAP;
      b.index = i;
      if (xioctl(fd_, VIDIOC_QUERYBUF, &b) != 0) throw RuntimeError(where_ + ": VIDIOC_QUERYBUF failed: " + std::strerror(errno));
      void* p = mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, b.m.offset);
      if (p == MAP_FAILED) throw RuntimeError(where_ + ": mmap of a video buffer failed: " + std::strerror(errno));
      buffers_.push_back({p, b.length});
      max_len = std::max<size_t>(max_len, b.length);
      if (xioctl(fd_, VIDIOC_QBUF, &b) != 0) throw RuntimeError(where_ + ": VIDIOC_QBUF failed: " + std::strerror(errno));
    }
    copy_.reserve(max_len);
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(fd_, VIDIOC_STREAMON, &type) != 0) {
      throw ConfigError(fmt::format("{}: VIDIOC_STREAMON on '{}' failed: {} (device busy?)", where_, dev, std::strerror(errno)));
    }
    streaming_ = true;
  } catch (...) {
    stop();
    throw;
  }
}

void V4l2Source::stop() noexcept {
  if (fd_ < 0) return;
  if (streaming_) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    xioctl(fd_, VIDIOC_STREAMOFF, &type);
    streaming_ = false;
  }
  for (auto& b : buffers_) munmap(b.start, b.length);
  buffers_.clear();
  ::close(fd_);
  fd_ = -1;
}

CaptureStatus V4l2Source::capture(int64_t /*now_ns*/, int64_t timeout_ns, Frame& out) noexcept {
  if (fd_ < 0 || !streaming_) {
    ++errors_;
    return CaptureStatus::error;
  }
  pollfd p{fd_, POLLIN, 0};
  const int rc = ::poll(&p, 1, static_cast<int>(std::max<int64_t>(0, timeout_ns / kNsPerMs)));
  if (rc == 0) return CaptureStatus::none;
  if (rc < 0) {
    if (errno == EINTR) return CaptureStatus::none;
    ++errors_;
    warn(where_ + ": poll failed: " + std::strerror(errno));
    return CaptureStatus::error;
  }
  // Drain: keep the newest buffer, hand the older ones straight back to the driver.
  v4l2_buffer newest{};
  bool have = false;
  for (;;) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    if (xioctl(fd_, VIDIOC_DQBUF, &b) != 0) {
      if (errno == EAGAIN) break;
      ++errors_;
      warn(where_ + ": VIDIOC_DQBUF failed: " + std::strerror(errno) + " (device unplugged?)");
      if (have) xioctl(fd_, VIDIOC_QBUF, &newest);
      return CaptureStatus::error;
    }
    if (have) {
      xioctl(fd_, VIDIOC_QBUF, &newest);
      ++dropped_;
    }
    newest = b;
    have = true;
  }
  if (!have) return CaptureStatus::none;
  const Buffer& buf = buffers_[newest.index];
  const size_t n = std::min<size_t>(newest.bytesused, buf.length);
  const bool yuyv = got_.fourcc == kFourccYuyv;
  const bool short_frame = yuyv ? n < static_cast<size_t>(got_.width) * got_.height * 2 : n < 4;
  if ((newest.flags & V4L2_BUF_FLAG_ERROR) || short_frame) {
    xioctl(fd_, VIDIOC_QBUF, &newest);
    ++errors_;
    warn(where_ + ": the driver delivered a corrupt or short frame (" + std::to_string(n) + " bytes)");
    return CaptureStatus::error;
  }
  copy_.assign(static_cast<const uint8_t*>(buf.start), static_cast<const uint8_t*>(buf.start) + n);
  int64_t stamp = clock_.now_ns();
  if ((newest.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC) {
    const int64_t t_ns = static_cast<int64_t>(newest.timestamp.tv_sec) * kNsPerSec + newest.timestamp.tv_usec * 1000;
    const int64_t age = monotonic_now_ns() - t_ns;
    if (age > 0 && age < kNsPerSec) stamp -= age;  // exposure time in the deployment clock
  }
  xioctl(fd_, VIDIOC_QBUF, &newest);
  out.format = yuyv ? PixelFormat::yuyv : PixelFormat::jpeg;
  out.width = static_cast<int>(got_.width);
  out.height = static_cast<int>(got_.height);
  out.data = copy_.data();
  out.size = copy_.size();
  out.capture_ns = stamp;
  return CaptureStatus::frame;
}

}  // namespace sa::camera_relay
