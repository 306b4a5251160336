// sa bench ...: benchmarks that print a figure next to its anchor.
#include <unistd.h>

#include <cstdio>

#include "sa/bench/bench.hpp"
#include "sa/tools/command.hpp"

namespace {

std::string self_exe() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  buf[n > 0 ? n : 0] = '\0';
  return buf;
}

void setup(CLI::App& app) {
  auto* bench = sa::tools::ensure_subcommand(app, "bench", "Benchmarks (figures next to their anchors)");
  bench->require_subcommand(1);

  struct RttArgs {
    double duration = 5.0;
    bool json = false;
    uint32_t domain = 0;
    double idle = 3.0;
  };
  auto ra = std::make_shared<RttArgs>();
  auto* rtt = bench->add_subcommand(
      "rtt", "Two-process round trip of a 7-joint state sample through sa::dds, next to ddsperf ping-pong");
  rtt->add_option("--duration", ra->duration, "Seconds per side (default 5)");
  rtt->add_option("--domain", ra->domain, "DDS domain (default: derived from the pid)");
  rtt->add_flag("--json", ra->json, "Machine-readable output");
  rtt->callback([ra] {
    sa::bench::RttOptions o;
    o.duration_s = ra->duration;
    o.domain = ra->domain;
    o.self_exe = self_exe();
    const auto r = sa::bench::run_rtt(o);
    const double r50 = r.ddsperf.p50_us > 0 ? r.project.p50_us / r.ddsperf.p50_us : 0.0;
    const double r99 = r.ddsperf.p99_us > 0 ? r.project.p99_us / r.ddsperf.p99_us : 0.0;
    if (ra->json) {
      std::printf(
          "{\"project_p50_us\":%.2f,\"project_p99_us\":%.2f,\"ddsperf_p50_us\":%.2f,\"ddsperf_p99_us\":%.2f,"
          "\"ratio_p50\":%.3f,\"ratio_p99\":%.3f,\"payload_bytes\":%u,\"project_samples\":%llu,"
          "\"project_lost\":%llu,\"ddsperf_samples\":%llu,\"project_p99_all_us\":%.2f}\n",
          r.project.p50_us, r.project.p99_us, r.ddsperf.p50_us, r.ddsperf.p99_us, r50, r99, r.payload_bytes,
          static_cast<unsigned long long>(r.project.count), static_cast<unsigned long long>(r.project.lost),
          static_cast<unsigned long long>(r.ddsperf.count), r.project_all_p99_us);
    } else {
      std::printf("round trip, %u-byte sample, best effort, loopback (target ratio <= 1.5)\n", r.payload_bytes);
      std::printf("  %-10s p50 %8.1f us  p99 %8.1f us  (%llu round trips, %llu lost)\n", "sa::dds", r.project.p50_us,
                  r.project.p99_us, static_cast<unsigned long long>(r.project.count),
                  static_cast<unsigned long long>(r.project.lost));
      std::printf("  %-10s p50 %8.1f us  p99 %8.1f us  (%llu round trips)\n", "ddsperf", r.ddsperf.p50_us,
                  r.ddsperf.p99_us, static_cast<unsigned long long>(r.ddsperf.count));
      std::printf("  ratio      p50 %8.2f     p99 %8.2f\n", r50, r99);
      std::printf("  both sides: per-second percentiles, count-weighted median over the seconds (sa::dds p99 over\n"
                  "  all round trips: %.1f us)\n  note: %s\n", r.project_all_p99_us, r.ddsperf_note.c_str());
    }
    sa::tools::set_exit_code(r.project.count > 0 && r.ddsperf.count > 0 ? 0 : 1);
  });

  auto* pong = bench->add_subcommand("rtt-pong", "Echo side of `sa bench rtt`");
  pong->group("");
  pong->add_option("--domain", ra->domain)->required();
  pong->add_option("--idle", ra->idle, "Exit after this many seconds without a ping");
  pong->callback([ra] { sa::tools::set_exit_code(sa::bench::run_rtt_pong(ra->domain, ra->idle)); });

  struct LoopArgs {
    double duration = 10.0;
    int fifo = 0;
    int cpu = -1;
    bool json = false;
    bool no_anchor = false;
  };
  auto la = std::make_shared<LoopArgs>();
  auto* loop = bench->add_subcommand("loop", "Period jitter of the real-time executor at 1 kHz, next to cyclictest");
  loop->add_option("--duration", la->duration, "Seconds (default 10)");
  loop->add_option("--fifo", la->fifo, "SCHED_FIFO priority (0: default scheduler)");
  loop->add_option("--cpu", la->cpu, "Pin the loop to this CPU");
  loop->add_flag("--no-anchor", la->no_anchor, "Skip cyclictest");
  loop->add_flag("--json", la->json, "Machine-readable output");
  loop->callback([la] {
    sa::bench::LoopOptions o;
    o.duration_s = la->duration;
    o.fifo_priority = la->fifo;
    o.cpu = la->cpu;
    o.anchor = !la->no_anchor;
    const auto r = sa::bench::run_loop(o);
    if (la->json) {
      std::printf("{\"rate_hz\":1000,\"jitter_p50_us\":%.1f,\"jitter_p99_us\":%.1f,\"jitter_max_us\":%.1f,"
                  "\"periods\":%llu,\"overruns\":%llu,\"sched_fifo\":%s",
                  r.jitter_p50_us, r.jitter_p99_us, r.jitter_max_us, static_cast<unsigned long long>(r.periods),
                  static_cast<unsigned long long>(r.overruns), r.fifo ? "true" : "false");
      if (r.cyclictest_max_us) {
        std::printf(",\"cyclictest_avg_us\":%.1f,\"cyclictest_max_us\":%.1f", *r.cyclictest_avg_us,
                    *r.cyclictest_max_us);
      }
      std::printf("}\n");
    } else {
      std::printf("1 kHz loop, %llu periods, %s (target p99 < 100 us)\n", static_cast<unsigned long long>(r.periods),
                  r.fifo ? "SCHED_FIFO" : "default scheduler");
      std::printf("  period jitter  p50 %6.1f us  p99 %6.1f us  max %7.1f us  overruns %llu\n", r.jitter_p50_us,
                  r.jitter_p99_us, r.jitter_max_us, static_cast<unsigned long long>(r.overruns));
      if (r.cyclictest_max_us) {
        std::printf("  cyclictest     avg %6.1f us               max %7.1f us  (%s)\n", *r.cyclictest_avg_us,
                    *r.cyclictest_max_us, r.anchor_note.c_str());
      } else {
        std::printf("  anchor: %s\n", r.anchor_note.c_str());
      }
    }
  });
}

}  // namespace

SA_COMMAND(bench, 80, setup);
