// sa camera view | snapshot | stat | render: the camera streams from the operator's side.
#include <sys/stat.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "sa/bench/camera.hpp"
#include "sa/camera_relay/camera_viewer.hpp"
#include "sa/camera_relay/image_io.hpp"
#include "sa/common/error.hpp"
#include "sa/runtime/deployment.hpp"
#include "sa/runtime/process_host.hpp"
#include "sa/tools/command.hpp"

namespace {

using namespace sa::camera_relay;

struct CameraArgs {
  std::vector<std::string> cams{"left", "right"};
  int domain = -1;
  // view
  uint16_t port = 8080;
  std::string bind = "127.0.0.1";
  double duration = 0.0;
  double late_ms = 100.0;
  // snapshot
  std::string out;
  double timeout = 5.0;
  // stat
  double wait = 10.0;
  int slow_ms = 0;
  bool json = false;
  // render
  std::string task = "C";
  std::vector<double> heights{50.0, 0.0, -25.0};
};

uint32_t domain_of(const CameraArgs& a) {
  return a.domain >= 0 ? static_cast<uint32_t>(a.domain) : sa::runtime::default_domain();
}

void add_common(CLI::App* c, CameraArgs& a) {
  c->add_option("--cams", a.cams, "Camera names, comma separated")->delimiter(',')->capture_default_str();
  c->add_option("--domain", a.domain, "DDS domain (default: $SA_DOMAIN or 42)");
}

int view(const CameraArgs& a) {
  sa::dds::Participant p(domain_of(a));
  sa::WallClock clock;
  ReceiverOptions ro;
  ro.late_s = 1e-3 * a.late_ms;
  CameraReceiver rx(p, clock, ro);
  for (const auto& c : a.cams) rx.add_camera(c);
  rx.start();
  ViewerOptions vo;
  vo.bind_address = a.bind;
  vo.port = a.port;
  CameraViewer viewer(rx, vo);
  std::printf("camera viewer for %s on %s (Ctrl-C to stop)\n", fmt::format("{}", fmt::join(a.cams, ", ")).c_str(),
              viewer.url().c_str());
  if (a.bind != "127.0.0.1") std::printf("  note: serving on %s, not only this host\n", a.bind.c_str());
  std::fflush(stdout);
  sa::runtime::StopToken stop;
  sa::runtime::install_stop_signals(stop);
  const int64_t end = a.duration > 0 ? sa::monotonic_now_ns() + sa::s_to_ns(a.duration) : INT64_MAX;
  int64_t next_line = sa::monotonic_now_ns() + 5 * sa::kNsPerSec;
  while (!stop.requested() && sa::monotonic_now_ns() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (sa::monotonic_now_ns() >= next_line) {
      next_line += 5 * sa::kNsPerSec;
      for (const auto& s : rx.stats()) {
        std::printf("  %-8s %5.1f fps  latency p50 %6.1f ms  p99 %6.1f ms  received %llu  late %llu  missed %llu\n",
                    s.camera.c_str(), s.fps, s.latency_ms_p50, s.latency_ms_p99,
                    static_cast<unsigned long long>(s.received), static_cast<unsigned long long>(s.late),
                    static_cast<unsigned long long>(s.missed));
      }
      std::fflush(stdout);
    }
  }
  viewer.stop();
  rx.stop();
  return 0;
}

int snapshot(const CameraArgs& a) {
  if (a.out.empty()) throw sa::ConfigError("snapshot: --out DIR is required");
  ::mkdir(a.out.c_str(), 0755);
  sa::dds::Participant p(domain_of(a));
  sa::WallClock clock;
  CameraReceiver rx(p, clock);
  for (const auto& c : a.cams) rx.add_camera(c);
  rx.start();
  rx.wait_frames(a.timeout);
  rx.stop();
  int missing = 0;
  for (const auto& c : a.cams) {
    ReceivedFrame f;
    if (!rx.latest(c, f)) {
      std::fprintf(stderr, "no frame from camera '%s' within %.1f s (is a camera_relay running on domain %u? "
                           "`sa camera stat` shows what arrives)\n",
                   c.c_str(), a.timeout, domain_of(a));
      ++missing;
      continue;
    }
    std::string path;
    if (f.format == "raw_rgb8") {
      RgbImage im;
      if (f.width <= 0 || f.data.size() != static_cast<size_t>(f.width) * f.height * 3) {
        std::fprintf(stderr, "camera '%s': raw frame without a matching size in its frame info\n", c.c_str());
        ++missing;
        continue;
      }
      im.width = f.width;
      im.height = f.height;
      im.pixels = f.data;
      path = a.out + "/" + c + ".png";
      write_png(path, im);
    } else {
      path = a.out + "/" + c + ".jpg";
      write_bytes(path, f.data.data(), f.data.size());
    }
    std::printf("%s  %dx%d %s, %zu bytes, captured %.3f s ago\n", path.c_str(), f.width, f.height, f.format.c_str(),
                f.data.size(), sa::ns_to_s(clock.now_ns() - f.capture_ns));
  }
  return missing == 0 ? 0 : 1;
}

int stat(const CameraArgs& a) {
  sa::dds::Participant p(domain_of(a));
  ReceiverOptions ro;
  ro.late_s = 1e-3 * a.late_ms;
  ro.keep_frames = false;
  ro.take_delay_ms = a.slow_ms;
  const StreamMeasurement m = measure_streams(p, a.cams, a.wait, a.duration > 0 ? a.duration : 10.0, ro);
  if (a.json) {
    std::printf("%s\n", to_json(m).c_str());
  } else {
    std::printf("camera streams over %.1f s%s\n", m.duration_s, a.slow_ms > 0 ? " (deliberately slow subscriber)" : "");
    for (const auto& s : m.cameras) {
      std::printf("  %-8s received %5.1f fps (publisher %5.1f fps)  latency p50 %6.2f ms  p99 %6.2f ms  max %6.2f ms  "
                  "late %llu  missed %llu  %dx%d  %.0f kB/s\n",
                  s.camera.c_str(), s.sustained_fps, s.publisher_fps, s.latency_ms_p50, s.latency_ms_p99,
                  s.latency_ms_max, static_cast<unsigned long long>(s.late), static_cast<unsigned long long>(s.missed),
                  s.width, s.height, 1e-3 * static_cast<double>(s.bytes) / m.duration_s);
    }
    if (!m.all_seen) std::printf("  some camera sent nothing within %.1f s\n", a.wait);
  }
  return m.all_seen ? 0 : 1;
}

void setup(CLI::App& app) {
  auto a = std::make_shared<CameraArgs>();
  auto* cam = app.add_subcommand("camera", "Camera streams: live viewer, snapshots, statistics, offline renders");
  cam->require_subcommand(1);

  auto* v = cam->add_subcommand("view", "Serve the live camera streams as MJPEG on a local web page");
  add_common(v, *a);
  v->add_option("--port", a->port, "HTTP port")->capture_default_str();
  v->add_option("--bind", a->bind, "Address to listen on (default: this host only)")->capture_default_str();
  v->add_option("--duration", a->duration, "Stop after this many seconds (default: until Ctrl-C)");
  v->add_option("--late-ms", a->late_ms, "Latency above which a frame counts as late")->capture_default_str();
  v->callback([a] { sa::tools::set_exit_code(view(*a)); });

  auto* s = cam->add_subcommand("snapshot", "Save the latest frame of each camera (DIR/<camera>.jpg)");
  add_common(s, *a);
  s->add_option("--out", a->out, "Output directory")->required();
  s->add_option("--timeout", a->timeout, "Seconds to wait for a frame of every camera")->capture_default_str();
  s->callback([a] { sa::tools::set_exit_code(snapshot(*a)); });

  auto* st = cam->add_subcommand("stat", "Received frame rate, latency, late and missed frames per camera");
  add_common(st, *a);
  st->add_option("--duration", a->duration, "Seconds to measure (default 10)");
  st->add_option("--wait", a->wait, "Seconds to wait for the first frame of every camera")->capture_default_str();
  st->add_option("--late-ms", a->late_ms, "Latency above which a frame counts as late")->capture_default_str();
  st->add_option("--slow-ms", a->slow_ms, "Sleep this long after every take: act as a slow subscriber");
  st->add_flag("--json", a->json, "Machine-readable output");
  st->callback([a] { sa::tools::set_exit_code(stat(*a)); });

  auto* r = cam->add_subcommand("render", "Render the sim cameras' view of a task offline (PNG files)");
  r->add_option("--out", a->out, "Output directory")->required();
  r->add_option("--task", a->task, "Task name or file")->capture_default_str();
  r->add_option("--heights-mm", a->heights, "Peg tip heights above the hole mouth (negative: inserted)")
      ->delimiter(',');
  r->callback([a] {
    ::mkdir(a->out.c_str(), 0755);
    PreviewOptions o;
    o.task = a->task;
    o.out_dir = a->out;
    o.heights_mm = a->heights;
    for (const auto& path : render_preview(o)) std::printf("%s\n", path.c_str());
    sa::tools::set_exit_code(0);
  });
}

}  // namespace

SA_COMMAND(camera, 45, setup);
