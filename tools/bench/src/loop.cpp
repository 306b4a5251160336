// sa bench loop: period jitter of the real-time executor at 1 kHz, next to
// cyclictest's wake-up latency (rt-tests) measured in the same run.
#include <unistd.h>

#include <regex>
#include <thread>

#include "sa/bench/anchors.hpp"
#include "sa/bench/bench.hpp"
#include "sa/runtime/executor.hpp"

namespace sa::bench {

namespace {

// A component that does a little arithmetic: the loop's own cost stays visible.
class Idle final : public runtime::Component {
 public:
  void configure(runtime::ComponentContext&, Params&) override {}
  void step(const runtime::TickInfo& t) noexcept override { acc_ += static_cast<double>(t.index) * 1e-9; }

 private:
  double acc_ = 0.0;
};

}  // namespace

LoopResult run_loop(const LoopOptions& o) {
  LoopResult r;
  dds::Participant p(dds::DomainConfig{200 + static_cast<uint32_t>(getpid()) % 30, true, {}, {}});
  WallClock clock;
  runtime::StopToken stop;
  runtime::ContextInfo info;
  info.name = "bench_loop";
  info.type = "bench_loop";
  info.rate_hz = o.rate_hz;
  runtime::ComponentRunner runner(std::make_unique<Idle>(), info, Params(), p, clock, stop);
  runner.configure();
  runner.activate();
  runtime::RealtimeOptions ro;
  const int ncpu = static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN));
  if (o.setup) {
    ro.fifo_priority = o.fifo_priority;
    ro.lock_memory = true;
    r.cpu = o.cpu >= 0 ? o.cpu : ncpu - 1;
    ro.cpus = {r.cpu};
  }
  runtime::RealtimeExecutor exec(stop, ro);
  exec.add(runner);
  std::thread timer([&] {
    const int64_t end = monotonic_now_ns() + s_to_ns(o.duration_s);
    while (monotonic_now_ns() < end) usleep(10000);
    stop.request("done");
  });
  exec.run();
  timer.join();
  const runtime::RealtimeSetup& got = exec.setups().front();
  r.fifo = got.fifo;
  r.memory_locked = got.memory_locked;
  r.setup = got.summary();
  const auto& h = runner.period_jitter_us();
  r.jitter_p50_us = h.percentile(0.5);
  r.jitter_p99_us = h.percentile(0.99);
  r.jitter_max_us = h.max_seen();
  r.periods = h.count();
  r.overruns = runner.overruns();
  runner.deactivate();

  if (o.anchor) {
    // The same way: -p (SCHED_FIFO), -m (mlockall) and -a (affinity) only with the set-up.
    const long loops = static_cast<long>(o.duration_s * o.rate_hz);
    r.cyclictest_command = "cyclictest -q -t1 -i" + std::to_string(static_cast<long>(1e6 / o.rate_hz)) + " -l" +
                           std::to_string(loops) +
                           (o.setup ? " -m -p" + std::to_string(o.fifo_priority) + " -a" + std::to_string(r.cpu)
                                    : std::string());
    const std::string out = capture(r.cyclictest_command + " 2>&1");
    std::smatch m;
    const std::regex re(R"(Avg:\s*([0-9]+)\s+Max:\s*([0-9]+))");
    if (std::regex_search(out, m, re)) {
      r.cyclictest_avg_us = std::stod(m[1]);
      r.cyclictest_max_us = std::stod(m[2]);
      r.anchor_note = "cyclictest wake-up latency (scheduled vs actual wake-up), same period, duration and set-up";
    } else {
      r.anchor_note = "cyclictest unavailable: " + out.substr(0, 200);
    }
  }
  return r;
}

}  // namespace sa::bench
