// `sa bench camera [--duration S] [--cameras N] [--width W --height H] [--fps F] [--quality Q] [--json]`
#include <unistd.h>

#include <cstdio>
#include <memory>
#include <string>

#include "sa/bench/camera.hpp"
#include "sa/tools/command.hpp"

namespace {

std::string self_exe() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  buf[n > 0 ? n : 0] = '\0';
  return buf;
}

struct Args {
  sa::camera_relay::CameraBenchOptions o;
  bool json = false;
  bool no_e2e = false;
};

void setup(CLI::App& app) {
  auto* bench = sa::tools::ensure_subcommand(app, "bench", "Benchmarks (figures next to their anchors)");
  auto a = std::make_shared<Args>();
  auto* c = bench->add_subcommand(
      "camera", "Camera path: render and encode ms/frame, sustained fps and capture-to-receive latency over DDS");
  c->add_option("--duration", a->o.duration_s, "Seconds of end-to-end measurement")->capture_default_str();
  c->add_option("--cameras", a->o.cameras, "Number of sim cameras (1-4)")->capture_default_str();
  c->add_option("--width", a->o.width, "Image width, px")->capture_default_str();
  c->add_option("--height", a->o.height, "Image height, px")->capture_default_str();
  c->add_option("--fps", a->o.fps, "Camera rate, Hz")->capture_default_str();
  c->add_option("--quality", a->o.quality, "JPEG quality 1-100")->capture_default_str();
  c->add_option("--task", a->o.task, "Task whose scene is rendered")->capture_default_str();
  c->add_option("--domain", a->o.domain, "DDS domain (default: derived from the pid)");
  c->add_flag("--no-end-to-end", a->no_e2e, "Only time rendering and encoding");
  c->add_flag("--json", a->json, "Machine-readable output");
  c->callback([a] {
    sa::camera_relay::CameraBenchOptions o = a->o;
    if (!a->no_e2e) o.self_exe = self_exe();
    const auto r = sa::camera_relay::run_camera_bench(o);
    if (a->json) {
      std::printf("%s\n", sa::camera_relay::to_json(r).c_str());
    } else {
      std::printf("camera path, %d x %dx%d at %.0f fps, JPEG q%d (target: sustained >= %.0f fps alongside the demo)\n",
                  r.cameras, r.width, r.height, r.target_fps, r.quality, r.target_fps);
      std::printf("  render   %6.2f ms/frame (p99 %6.2f)   encode %6.2f ms/frame (p99 %6.2f)   %.1f kB/frame\n",
                  r.render_ms_mean, r.render_ms_p99, r.encode_ms_mean, r.encode_ms_p99, 1e-3 * r.jpeg_bytes_mean);
      std::printf("  one core could do %.0f frames/s of render + encode\n",
                  1e3 / (r.render_ms_mean + r.encode_ms_mean));
      if (r.end_to_end) {
        std::printf("  over DDS (receiver in another process): sustained %.2f fps per camera (slowest), publisher %.2f fps\n",
                    r.sustained_fps_min, r.publisher_fps_min);
        std::printf("  latency capture -> receive  p50 %6.2f ms  p99 %6.2f ms   late %llu  missed %llu of %llu\n",
                    r.latency_ms_p50, r.latency_ms_p99, static_cast<unsigned long long>(r.late),
                    static_cast<unsigned long long>(r.missed), static_cast<unsigned long long>(r.received));
        std::printf("  publisher CPU %.1f%% of one core\n", r.cpu_percent);
      }
      if (!r.note.empty()) std::printf("  note: %s\n", r.note.c_str());
    }
    sa::tools::set_exit_code(r.end_to_end || a->no_e2e ? 0 : 1);
  });
}

}  // namespace

SA_COMMAND(bench_camera, 81, setup);
