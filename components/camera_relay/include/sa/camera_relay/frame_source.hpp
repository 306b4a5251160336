#pragma once
// Frame sources behind one interface, chosen per camera in the deployment file:
//   sim    renders the simulated follower scene (SceneModel) from a camera pose
//   v4l2   a Linux video device (v4l2.hpp)
//   files  a folder of JPEG/PNG frames or a single image, replayed at a rate
//
// capture() is noexcept and reports through its return value and counters (warn once,
// then count: a bad file or a device hiccup never throws out of the camera loop).
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "sa/camera_relay/image.hpp"
#include "sa/camera_relay/jpeg.hpp"
#include "sa/camera_relay/renderer.hpp"
#include "sa/camera_relay/scene.hpp"

namespace sa::camera_relay {

enum class CaptureStatus {
  frame,     // `out` holds a new frame
  none,      // nothing new (not due yet, timeout, or a finished non-looping playlist)
  error,     // a failure, counted in errors(); warning() says what (first time)
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual std::string_view kind() const = 0;
  // True: the device paces frames and capture() waits up to timeout_ns for the next one.
  // False: the caller paces frames (the component's rate) and capture() returns at once.
  virtual bool device_paced() const { return false; }
  // Opens devices / starts streaming. Throws ConfigError or RuntimeError with a clear message.
  virtual void start() {}
  virtual void stop() noexcept {}
  // Produces the frame for deployment time now_ns. `out` views memory owned by the source,
  // valid until the next capture() call.
  virtual CaptureStatus capture(int64_t now_ns, int64_t timeout_ns, Frame& out) noexcept = 0;

  // Capture failures, skipped files included (safe to read from another thread).
  uint64_t errors() const { return errors_.load(std::memory_order_relaxed); }
  // The most recent warning not yet taken (empty if none): the caller logs it once.
  std::string take_warning();

 protected:
  void warn(std::string text) noexcept;
  std::atomic<uint64_t> errors_{0};

 private:
  std::mutex warning_mutex_;
  std::string warning_;
};

// ---- sim -----------------------------------------------------------------------------

// What the sim camera renders: the scene model and the arm pose at capture time.
struct SimSnapshot {
  std::shared_ptr<const SceneModel> scene;
  ArmPose arm{};
  bool have_arm = false;  // false: the arm is left out (no joint state yet), the peg too
  bool draw_arm = true;   // false: the peg only (links and hand left out)
};

class SimSource final : public FrameSource {
 public:
  // O_T_C camera pose in the base frame (camera z forward, x right, y down).
  SimSource(const Intrinsics& k, const Eigen::Isometry3d& O_T_C);
  std::string_view kind() const override { return "sim"; }
  // Sets what the next capture renders (copied; call from the thread that calls capture()).
  void set_snapshot(const SimSnapshot& s) { snapshot_ = s; }
  CaptureStatus capture(int64_t now_ns, int64_t timeout_ns, Frame& out) noexcept override;
  const Eigen::Isometry3d& pose() const { return O_T_C_; }
  const Renderer& renderer() const { return renderer_; }
  double last_render_ms() const { return last_render_ms_; }

 private:
  Renderer renderer_;
  Eigen::Isometry3d O_T_C_;
  SimSnapshot snapshot_;
  double last_render_ms_ = 0.0;
};

// ---- files ---------------------------------------------------------------------------

struct FilesSourceConfig {
  std::string path;   // a directory of .jpg/.jpeg/.png files (played in name order) or one file
  double fps = 30.0;  // playback rate, frames per second of deployment time
  bool loop = true;   // start over at the end; false: stop after the last file
};

class FilesSource final : public FrameSource {
 public:
  // Lists the files; throws ConfigError if the path does not exist or holds no image files.
  explicit FilesSource(FilesSourceConfig config);
  std::string_view kind() const override { return "files"; }
  // Frame k of the playlist is due at t0 + k / fps (t0 = the first call). Due frames that
  // were never shown because capture() was called too rarely are counted in dropped().
  // A file that cannot be read or decoded is skipped (counted, warned once) and taken off
  // the playlist; the next file fills its slot.
  CaptureStatus capture(int64_t now_ns, int64_t timeout_ns, Frame& out) noexcept override;

  size_t file_count() const { return files_.size(); }
  size_t playable_count() const { return playlist_.size(); }
  uint64_t skipped_files() const { return skipped_.load(std::memory_order_relaxed); }
  uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }
  bool finished() const { return finished_; }
  // Path of the file shown by the last frame.
  const std::string& current_file() const { return current_; }

 private:
  FilesSourceConfig config_;
  std::vector<std::string> files_;
  std::vector<size_t> playlist_;  // indices into files_ not known to be bad
  JpegDecoder decoder_;
  std::vector<uint8_t> bytes_;
  RgbImage image_;
  std::string current_;
  bool started_ = false;
  bool finished_ = false;
  int64_t t0_ = 0;
  int64_t last_index_ = -1;
  std::atomic<uint64_t> skipped_{0};
  std::atomic<uint64_t> dropped_{0};
};

// Image files in `path` (directory, sorted by name) or `path` itself; throws ConfigError.
std::vector<std::string> list_image_files(const std::string& path);

}  // namespace sa::camera_relay
