#pragma once
// The receiving side of the camera streams (DDS): CameraReceiver keeps the newest frame
// of each camera and its statistics (FrameMonitor); CameraViewer serves them as MJPEG on a
// local web page (`sa camera view`).
//
// HTTP routes of the viewer:
//   /                  both streams side by side, frame rate and latency overlaid as text
//   /stream/<camera>   multipart/x-mixed-replace MJPEG stream
//   /frame/<camera>    the newest frame as one JPEG
//   /stats             JSON: per camera fps, received, late, missed, latency p50/p99/last (ms)
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "sa/camera_relay/frame_monitor.hpp"
#include "sa/camera_relay/http_server.hpp"
#include "sa/camera_relay/jpeg.hpp"
#include "sa/common/time.hpp"
#include "sa/dds/endpoint.hpp"
#include "sa/dds/waitset.hpp"

namespace sa::camera_relay {

struct ReceivedFrame {
  std::string format;          // "jpeg" or "raw_rgb8" as published
  std::vector<uint8_t> data;   // the published bytes
  std::vector<uint8_t> jpeg;   // JPEG bytes (= data for jpeg; encoded here for raw frames)
  int width = 0, height = 0;   // from the frame info (0 if not seen yet)
  int64_t capture_ns = 0;
  int64_t receive_ns = 0;
  uint64_t number = 0;         // frames received so far on this camera (1, 2, ...)
};

struct CameraStats {
  std::string camera;
  double fps = 0.0;            // received frames per second, recent window
  double publisher_fps = 0.0;  // the publisher's rate from frame-info sequence numbers
  double sustained_fps = 0.0;  // received / duration (measure_streams only)
  uint64_t received = 0, late = 0, missed = 0;
  double latency_ms_p50 = 0.0, latency_ms_p99 = 0.0, latency_ms_max = 0.0, latency_ms_last = 0.0;
  int width = 0, height = 0;
  uint64_t bytes = 0;
};

struct ReceiverOptions {
  double late_s = 0.1;       // latency above this counts as late
  bool keep_frames = true;   // copy the newest frame (viewer, snapshot); false: statistics only
  int take_delay_ms = 0;     // > 0: sleep this long after each take (a deliberately slow subscriber)
};

class CameraReceiver {
 public:
  // `clock` stamps receive times (the deployment clock: wall time for tools).
  CameraReceiver(dds::Participant& participant, const Clock& clock, ReceiverOptions options = {});
  ~CameraReceiver();
  CameraReceiver(const CameraReceiver&) = delete;
  CameraReceiver& operator=(const CameraReceiver&) = delete;

  // Subscribes to sa/camera/<name>/image and .../frame_info (call before start()).
  void add_camera(const std::string& name);
  // Adds a camera with readers made elsewhere (a component's context lists them in its status).
  void add_camera(const std::string& name, dds::Reader<foxglove_CompressedImage> image,
                  dds::Reader<sa_msg_CameraFrameInfo> info);
  const std::vector<std::string>& cameras() const { return names_; }

  // Threaded mode: a receive thread waits on the readers (accurate receive stamps).
  void start();
  void stop() noexcept;
  // Polling mode (lockstep components): takes what is there now. Returns frames taken.
  int poll() noexcept;

  // The newest frame of `camera`; false if none yet. Copies.
  bool latest(const std::string& camera, ReceivedFrame& out) const;
  // Waits until every camera has at least one frame; false on timeout.
  bool wait_frames(double timeout_s) const;
  // Waits until `camera` has a frame numbered > after; returns its number (0 on timeout/stop).
  uint64_t wait_newer(size_t index, uint64_t after, double timeout_s, ReceivedFrame* out) const;
  std::vector<CameraStats> stats() const;
  std::string stats_json() const;
  void reset_stats() noexcept;
  size_t index_of(const std::string& camera) const;  // npos if unknown
  bool stopped() const;  // stop() was called

 private:
  struct Cam;
  int take(Cam& c) noexcept;
  void run() noexcept;

  dds::Participant& participant_;
  const Clock& clock_;
  ReceiverOptions options_;
  std::vector<std::string> names_;
  std::vector<std::unique_ptr<Cam>> cams_;
  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;
  std::unique_ptr<dds::WaitSet> waitset_;
  std::thread thread_;
  bool running_ = false;
  bool stopping_ = false;
};

// Waits up to wait_s until every camera delivers, then counts for duration_s (statistics
// reset at the start). `all_seen` false: some camera sent nothing within wait_s.
struct StreamMeasurement {
  std::vector<CameraStats> cameras;
  double duration_s = 0.0;
  bool all_seen = false;
};
StreamMeasurement measure_streams(dds::Participant& participant, const std::vector<std::string>& cameras,
                                  double wait_s, double duration_s, const ReceiverOptions& options = {});
std::string to_json(const StreamMeasurement& m);

struct ViewerOptions {
  std::string bind_address = "127.0.0.1";
  uint16_t port = 8080;  // 0: ephemeral
  int max_clients = 16;
};

class CameraViewer {
 public:
  // Serves the receiver's cameras; the receiver must outlive the viewer and be started.
  CameraViewer(CameraReceiver& receiver, const ViewerOptions& options);
  ~CameraViewer();
  uint16_t port() const { return server_->port(); }
  std::string url() const;
  void stop() noexcept;

  // The index page (exposed for tests).
  static std::string index_html(const std::vector<std::string>& cameras);

 private:
  void handle(const HttpRequest& req, HttpConnection& conn);
  CameraReceiver& receiver_;
  std::unique_ptr<HttpServer> server_;
};

}  // namespace sa::camera_relay
