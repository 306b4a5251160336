#include "sa/camera_relay/frame_source.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>

#include "sa/camera_relay/image_io.hpp"
#include "sa/common/error.hpp"
#include "sa/common/time.hpp"

namespace sa::camera_relay {

std::string FrameSource::take_warning() {
  std::lock_guard lock(warning_mutex_);
  std::string w;
  w.swap(warning_);
  return w;
}

void FrameSource::warn(std::string text) noexcept {
  try {
    std::lock_guard lock(warning_mutex_);
    warning_ = std::move(text);
  } catch (...) {
  }
}

// ---- sim -----------------------------------------------------------------------------

SimSource::SimSource(const Intrinsics& k, const Eigen::Isometry3d& O_T_C) : renderer_(k), O_T_C_(O_T_C) {}

CaptureStatus SimSource::capture(int64_t now_ns, int64_t /*timeout_ns*/, Frame& out) noexcept {
  if (!snapshot_.scene) {
    ++errors_;
    return CaptureStatus::error;
  }
  const int64_t t0 = monotonic_now_ns();
  if (snapshot_.have_arm) {
    snapshot_.scene->render(renderer_, O_T_C_, snapshot_.arm, snapshot_.draw_arm);
  } else {
    // No joint state yet: the table and the fixture only (an arm at a made-up pose would be
    // worse than none in a recording).
    ArmPose far{};
    for (auto& T : far) T = Eigen::Translation3d(0.0, 0.0, -100.0) * Eigen::Isometry3d::Identity();
    snapshot_.scene->render(renderer_, O_T_C_, far, false);
  }
  last_render_ms_ = 1e-6 * static_cast<double>(monotonic_now_ns() - t0);
  const RgbImage& img = renderer_.image();
  out.format = PixelFormat::rgb8;
  out.width = img.width;
  out.height = img.height;
  out.data = img.pixels.data();
  out.size = img.pixels.size();
  out.capture_ns = now_ns;
  return CaptureStatus::frame;
}

// ---- files ---------------------------------------------------------------------------

namespace {

bool has_image_extension(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png";
}

}  // namespace

std::vector<std::string> list_image_files(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw ConfigError("files source: path '" + path + "' does not exist");
  std::vector<std::string> out;
  if (fs::is_directory(st)) {
    for (const auto& e : fs::directory_iterator(path, ec)) {
      if (e.is_regular_file() && has_image_extension(e.path())) out.push_back(e.path().string());
    }
    if (ec) throw ConfigError("files source: cannot list '" + path + "': " + ec.message());
    std::sort(out.begin(), out.end());
    if (out.empty()) throw ConfigError("files source: no .jpg, .jpeg or .png files in '" + path + "'");
  } else {
    out.push_back(path);
  }
  return out;
}

FilesSource::FilesSource(FilesSourceConfig config) : config_(std::move(config)) {
  if (!(config_.fps > 0.0 && config_.fps <= 1000.0)) {
    throw ConfigError("files source: fps " + std::to_string(config_.fps) + " must be in (0, 1000]");
  }
  files_ = list_image_files(config_.path);
  for (size_t i = 0; i < files_.size(); ++i) playlist_.push_back(i);
}

CaptureStatus FilesSource::capture(int64_t now_ns, int64_t /*timeout_ns*/, Frame& out) noexcept {
  if (!started_) {
    started_ = true;
    t0_ = now_ns;
  }
  if (finished_ || playlist_.empty()) return CaptureStatus::none;
  // 1 us of tolerance: a caller at an integer-nanosecond period must not miss a due frame
  // by rounding (3 x 33333333 ns is "0.1 s").
  const auto due = static_cast<int64_t>(std::floor(ns_to_s(now_ns - t0_ + 1000) * config_.fps));
  if (due <= last_index_) return CaptureStatus::none;
  if (last_index_ >= 0) dropped_ += static_cast<uint64_t>(due - last_index_ - 1);
  last_index_ = due;
  while (!playlist_.empty()) {
    if (!config_.loop && static_cast<size_t>(due) >= playlist_.size()) {
      finished_ = true;
      return CaptureStatus::none;
    }
    const size_t slot = static_cast<size_t>(due) % playlist_.size();
    const std::string& file = files_[playlist_[slot]];
    std::string error;
    if (read_file_bytes(file, bytes_, error) && decode_image(bytes_.data(), bytes_.size(), decoder_, image_, error)) {
      try {
        current_ = file;
      } catch (...) {
      }
      out.format = PixelFormat::rgb8;
      out.width = image_.width;
      out.height = image_.height;
      out.data = image_.pixels.data();
      out.size = image_.pixels.size();
      out.capture_ns = now_ns;
      return CaptureStatus::frame;
    }
    ++skipped_;
    ++errors_;
    warn("skipping '" + file + "': " + error);
    playlist_.erase(playlist_.begin() + static_cast<std::ptrdiff_t>(slot));
  }
  ++errors_;
  warn("no readable image left in '" + config_.path + "'");
  return CaptureStatus::error;
}

}  // namespace sa::camera_relay
