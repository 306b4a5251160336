// `sa bench record [--duration S] [--cameras N] [--image-kb K] [--compression C] [--json]`
#include <cstdio>

#include "sa/bench/record.hpp"
#include "sa/tools/command.hpp"

namespace {

struct Args {
  sa::logger::RecordBenchOptions o;
  std::string compression = "zstd";
  double image_kb = 60;
  bool json = false;
};

void setup(CLI::App& app) {
  auto* bench = sa::tools::ensure_subcommand(app, "bench", "Benchmarks (figures next to their anchors)");
  auto a = std::make_shared<Args>();
  auto* c = bench->add_subcommand(
      "record", "Logger: sustained recording rate and lost samples at the full control-topic load plus cameras");
  c->add_option("--duration", a->o.duration_s, "Seconds of load")->capture_default_str();
  c->add_option("--control-hz", a->o.control_hz, "Rate of every control topic, Hz")->capture_default_str();
  c->add_option("--cameras", a->o.cameras, "Image streams")->check(CLI::Range(0, 8))->capture_default_str();
  c->add_option("--fps", a->o.camera_fps, "Image stream rate, Hz")->capture_default_str();
  c->add_option("--image-kb", a->image_kb, "Bytes per image, kB (a 640x480 JPEG: 40-70)")->capture_default_str();
  c->add_option("--poll-hz", a->o.poll_hz, "Recorder take rate, Hz")->capture_default_str();
  c->add_option("--compression", a->compression, "zstd | lz4 | none")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}))
      ->capture_default_str();
  c->add_option("--zstd-level", a->o.zstd_level, "zstd level")->check(CLI::Range(1, 22))->capture_default_str();
  c->add_option("--capacity", a->o.capacity_s, "Seconds of the writer-capacity phase (0: skip)")->capture_default_str();
  c->add_option("--domain", a->o.domain, "DDS domain (default: derived from the pid)");
  c->add_option("--dir", a->o.dir, "Directory for the recording (default: a temporary one)");
  c->add_flag("--keep", a->o.keep_file, "Keep the recording");
  c->add_flag("--json", a->json, "Machine-readable output");
  c->callback([a] {
    sa::logger::RecordBenchOptions o = a->o;
    o.compression = a->compression == "zstd"  ? sa::mcap::Compression::zstd
                    : a->compression == "lz4" ? sa::mcap::Compression::lz4
                                              : sa::mcap::Compression::none;
    o.image_bytes = static_cast<size_t>(a->image_kb * 1024);
    const auto r = sa::logger::run_record_bench(o);
    if (a->json) {
      std::printf("%s\n", sa::logger::to_json(r, o).c_str());
    } else {
      std::printf("logger under load: %d control topics at %.0f Hz + %d x %.0f fps images of %.0f kB, %.0f s, %s\n",
                  r.control_topics, o.control_hz, o.cameras, o.camera_fps, a->image_kb, o.duration_s,
                  r.compression.c_str());
      std::printf("  sustained %.0f messages/s, %.2f MB/s (file %.1f MB), recorder CPU %.1f%% of one core, peak queue %.1f MB\n",
                  r.messages_per_s, r.mb_per_s, r.file_mb, r.cpu_percent, r.peak_queue_mb);
      std::printf("  published %llu, recorded %llu: lost %llu (recorder's own count %llu, queue drops %llu)  target 0\n",
                  static_cast<unsigned long long>(r.published), static_cast<unsigned long long>(r.recorded),
                  static_cast<unsigned long long>(r.lost), static_cast<unsigned long long>(r.lost_recorder),
                  static_cast<unsigned long long>(r.dropped));
      if (o.capacity_s > 0) {
        std::printf("  writer capacity (same mix, no DDS): %.0f messages/s, %.1f MB/s\n", r.capacity_messages_per_s,
                    r.capacity_mb_per_s);
      }
      if (!r.error.empty()) std::printf("  ERROR: %s\n", r.error.c_str());
    }
    sa::tools::set_exit_code(r.error.empty() ? 0 : 1);
  });
}

}  // namespace

SA_COMMAND(bench_record, 92, setup);
