#pragma once
// `sa bench camera`: what the camera path costs and delivers for N cameras at W x H.
//   1. render and encode time per frame of the default sim scene (peg moving into the
//      hole), single-threaded, measured frame by frame;
//   2. end to end over DDS: a camera_relay on the real-time executor in this process (its
//      cameras on their worker threads) and a receiver in a child process (`sa camera
//      stat`), for duration_s: sustained received fps per camera, the publisher's rate,
//      capture-to-receive latency p50/p99, and this process's CPU time (the publisher's
//      cost, as a share of one core).
#include <cstdint>
#include <string>
#include <vector>

namespace sa::camera_relay {

struct CameraBenchOptions {
  double duration_s = 10.0;   // end-to-end measurement
  int width = 640, height = 480;
  double fps = 30.0;
  int quality = 80;
  int cameras = 2;            // 1..4, placed as the default left/right pair and then around the hole
  int micro_frames = 150;     // frames per camera for the render/encode timing
  std::string task = "C";
  uint32_t domain = 0;        // 0: derived from the pid
  std::string self_exe;       // the `sa` binary (for the receiver child); empty: skip end to end
};

struct CameraBenchResult {
  int cameras = 0, width = 0, height = 0;
  double target_fps = 0.0;
  int quality = 0;
  double render_ms_mean = 0.0, render_ms_p99 = 0.0;
  double encode_ms_mean = 0.0, encode_ms_p99 = 0.0;
  double jpeg_bytes_mean = 0.0;
  // End to end (all cameras pooled for the latency; fps = the slowest camera).
  bool end_to_end = false;
  double sustained_fps_min = 0.0;
  std::vector<double> sustained_fps;  // per camera
  double publisher_fps_min = 0.0;
  double latency_ms_p50 = 0.0, latency_ms_p99 = 0.0;  // worst camera
  uint64_t received = 0, late = 0, missed = 0;
  double cpu_percent = 0.0;  // of one core, publisher process
  std::string note;
};

CameraBenchResult run_camera_bench(const CameraBenchOptions& options);
std::string to_json(const CameraBenchResult& r);

// `sa camera render`: the default sim cameras' view of a task with the peg at given heights
// of its tip above the hole mouth (negative: inserted), the arm placed by inverse
// kinematics. Writes <out_dir>/<camera>_<height>mm.png and returns the paths.
struct PreviewOptions {
  std::string task = "C";
  std::string out_dir;
  std::vector<double> heights_mm{50.0, 0.0, -25.0};
  int width = 640, height = 480;
};
std::vector<std::string> render_preview(const PreviewOptions& options);

}  // namespace sa::camera_relay
