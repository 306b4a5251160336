// sa bench ...: benchmarks that print a figure next to its anchor.
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "sa/bench/anchors.hpp"
#include "sa/bench/bench.hpp"
#include "sa/tools/bench_sim.hpp"
#include "sa/preflight/netns.hpp"
#include "sa/tools/checks.hpp"
#include "sa/tools/command.hpp"

namespace {

std::string self_exe() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  buf[n > 0 ? n : 0] = '\0';
  return buf;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

double json_number(const nlohmann::ordered_json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : 0.0;
}

void print_json(const nlohmann::ordered_json& j) { std::printf("%s\n", j.dump().c_str()); }

// `sa bench rtt --netns`: two namespaces joined by a veth pair stand in for the two
// hosts. The ping side runs as `ip netns exec A sa bench rtt --pong-netns B ...` (the
// single-host benchmark with its pong side, and ddsperf pong, wrapped in namespace B),
// so both figures cross the same veth pair with the same Cyclone configuration.
int run_rtt_netns(double duration, uint32_t domain, bool json) {
  std::string why;
  if (!sa::preflight::NetnsPair::available(&why)) {
    std::fprintf(stderr, "bench rtt --netns: %s\n", why.c_str());
    return 2;
  }
  sa::preflight::NetnsPair pair("sab");
  char tmpl[] = "/tmp/sa-rtt-netns-XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  const std::string xml = dir + "/cyclonedds.xml";
  std::ofstream(xml) << pair.dds_xml();
  if (domain == 0) domain = 150 + static_cast<uint32_t>(getpid()) % 70;
  char cmd[1024];
  std::snprintf(cmd, sizeof(cmd), "%s%s bench rtt --json --duration %.3f --domain %u --pong-netns %s --dds-xml %s",
                pair.exec_prefix(0).c_str(), self_exe().c_str(), duration, domain, pair.name(1).c_str(), xml.c_str());
  const std::string out = sa::bench::capture(cmd);
  pair.remove();
  std::system(("rm -rf " + dir).c_str());
  // The ping side's result is its last line of output.
  std::string last = out;
  while (!last.empty() && (last.back() == '\n' || last.back() == ' ')) last.pop_back();
  last = last.substr(last.rfind('\n') == std::string::npos ? 0 : last.rfind('\n') + 1);
  nlohmann::ordered_json r = nlohmann::ordered_json::parse(last, nullptr, /*allow_exceptions=*/false);
  if (!r.is_object()) {
    std::fprintf(stderr, "bench rtt --netns: the ping side printed no result:\n%s\n", out.c_str());
    return 1;
  }
  if (json) {
    r["netns"] = true;
    r["ping_address"] = pair.address(0);
    r["pong_address"] = pair.address(1);
    print_json(r);
  } else {
    std::printf("round trip across two network namespaces (%s <-> %s over a veth pair, unicast peers), %.0f-byte "
                "sample, best effort\n",
                pair.address(0).c_str(), pair.address(1).c_str(), json_number(r, "payload_bytes"));
    std::printf("  %-10s p50 %8.1f us  p99 %8.1f us  (%.0f round trips, %.0f lost)\n", "sa::dds",
                json_number(r, "project_p50_us"), json_number(r, "project_p99_us"), json_number(r, "project_samples"),
                json_number(r, "project_lost"));
    std::printf("  %-10s p50 %8.1f us  p99 %8.1f us  (%.0f round trips; half round trips doubled)\n", "ddsperf",
                json_number(r, "ddsperf_p50_us"), json_number(r, "ddsperf_p99_us"), json_number(r, "ddsperf_samples"));
    std::printf("  ratio      p50 %8.2f     p99 %8.2f\n", json_number(r, "ratio_p50"), json_number(r, "ratio_p99"));
  }
  return json_number(r, "project_samples") > 0 && json_number(r, "ddsperf_samples") > 0 ? 0 : 1;
}

// `sa bench rtt --secure`: the same round trip plain (with its ddsperf anchor), then with DDS
// Security, topics signed, and signed with the payload encrypted: credentials made for the run.
int run_rtt_secure(double duration, uint32_t domain, bool json) {
  sa::bench::RttOptions o;
  o.duration_s = duration;
  o.domain = domain;
  o.self_exe = self_exe();
  const auto plain = sa::bench::run_rtt(o);
  struct Secured {
    const char* protection;
    sa::bench::RttResult r;
  };
  std::vector<Secured> runs;
  for (const char* prot : {"sign", "encrypt"}) {
    char tmpl[] = "/tmp/sa-rtt-sec-XXXXXX";
    const std::string dir = mkdtemp(tmpl);
    sa::bench::make_rtt_security(dir, prot);
    sa::bench::RttOptions so = o;
    so.security_dir = dir;
    so.ddsperf = false;
    if (so.domain != 0) so.domain = (so.domain + 1) % 230;
    runs.push_back({prot, sa::bench::run_rtt(so)});
    std::system(("rm -rf " + dir).c_str());
  }
  auto ratio = [](double a, double b) { return b > 0 ? a / b : 0.0; };
  if (json) {
    nlohmann::ordered_json j = {{"plain_p50_us", plain.project.p50_us},
                                {"plain_p99_us", plain.project.p99_us},
                                {"ddsperf_p50_us", plain.ddsperf.p50_us},
                                {"ddsperf_p99_us", plain.ddsperf.p99_us}};
    for (const auto& s : runs) {
      const std::string p = s.protection;
      j[p + "_p50_us"] = s.r.project.p50_us;
      j[p + "_p99_us"] = s.r.project.p99_us;
      j[p + "_ratio_p50"] = ratio(s.r.project.p50_us, plain.project.p50_us);
      j[p + "_ratio_p99"] = ratio(s.r.project.p99_us, plain.project.p99_us);
      j[p + "_samples"] = s.r.project.count;
    }
    j["plain_samples"] = plain.project.count;
    j["payload_bytes"] = plain.payload_bytes;
    j["target_ratio_p50"] = 1.3;
    print_json(j);
  } else {
    std::printf("round trip, %u-byte sample, best effort, loopback; DDS Security next to plain "
                "(target p50 ratio <= 1.3)\n",
                plain.payload_bytes);
    std::printf("  %-22s p50 %8.1f us  p99 %8.1f us  (%llu round trips)\n", "plain", plain.project.p50_us,
                plain.project.p99_us, static_cast<unsigned long long>(plain.project.count));
    for (const auto& s : runs) {
      std::printf("  %-22s p50 %8.1f us  p99 %8.1f us  (%llu round trips)  ratio p50 %.2f p99 %.2f\n",
                  std::string(s.protection) == "sign" ? "secure, signed" : "secure, encrypted", s.r.project.p50_us,
                  s.r.project.p99_us, static_cast<unsigned long long>(s.r.project.count),
                  ratio(s.r.project.p50_us, plain.project.p50_us), ratio(s.r.project.p99_us, plain.project.p99_us));
    }
    std::printf("  %-22s p50 %8.1f us  p99 %8.1f us  (anchor, plain)\n", "ddsperf", plain.ddsperf.p50_us,
                plain.ddsperf.p99_us);
  }
  bool ok = plain.project.count > 0;
  for (const auto& s : runs) ok = ok && s.r.project.count > 0;
  return ok ? 0 : 1;
}

void print_rtt(const sa::bench::RttResult& r, bool json) {
  const double r50 = r.ddsperf.p50_us > 0 ? r.project.p50_us / r.ddsperf.p50_us : 0.0;
  const double r99 = r.ddsperf.p99_us > 0 ? r.project.p99_us / r.ddsperf.p99_us : 0.0;
  if (json) {
    print_json({{"project_p50_us", r.project.p50_us},
                {"project_p99_us", r.project.p99_us},
                {"ddsperf_p50_us", r.ddsperf.p50_us},
                {"ddsperf_p99_us", r.ddsperf.p99_us},
                {"ratio_p50", r50},
                {"ratio_p99", r99},
                {"payload_bytes", r.payload_bytes},
                {"project_samples", r.project.count},
                {"project_lost", r.project.lost},
                {"ddsperf_samples", r.ddsperf.count},
                {"project_p99_all_us", r.project_all_p99_us}});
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
}

void print_loop(const sa::bench::LoopResult& without, const sa::bench::LoopResult& with, bool json, double duration) {
  if (json) {
    auto one = [](const sa::bench::LoopResult& r) {
      nlohmann::ordered_json j = {{"jitter_p50_us", r.jitter_p50_us}, {"jitter_p99_us", r.jitter_p99_us},
                                  {"jitter_max_us", r.jitter_max_us}, {"periods", r.periods},
                                  {"overruns", r.overruns},         {"sched_fifo", r.fifo},
                                  {"memory_locked", r.memory_locked}, {"cpu", r.cpu}};
      if (r.cyclictest_max_us) {
        j["cyclictest_avg_us"] = *r.cyclictest_avg_us;
        j["cyclictest_max_us"] = *r.cyclictest_max_us;
        j["cyclictest"] = r.cyclictest_command;
      }
      return j;
    };
    print_json(nlohmann::ordered_json{{"rate_hz", 1000}, {"without_setup", one(without)}, {"with_setup", one(with)}});
  } else {
    std::printf("1 kHz loop, %.0f s per run (target p99 < 100 us)\n", duration);
    for (const auto* r : {&without, &with}) {
      std::printf("%s set-up: %s, %llu periods\n", r == &without ? "without" : "with   ", r->setup.c_str(),
                  static_cast<unsigned long long>(r->periods));
      std::printf("  period jitter  p50 %6.1f us  p99 %6.1f us  max %7.1f us  overruns %llu\n", r->jitter_p50_us,
                  r->jitter_p99_us, r->jitter_max_us, static_cast<unsigned long long>(r->overruns));
      if (r->cyclictest_max_us) {
        std::printf("  cyclictest     avg %6.1f us               max %7.1f us  (%s)\n", *r->cyclictest_avg_us,
                    *r->cyclictest_max_us, r->cyclictest_command.c_str());
      } else {
        std::printf("  anchor: %s\n", r->anchor_note.c_str());
      }
    }
  }
}

void add_rtt(CLI::App& bench) {
  struct RttArgs {
    double duration = 5.0;
    bool json = false;
    uint32_t domain = 0;
    double idle = 3.0;
    bool netns = false;
    bool secure = false;
    std::string pong_netns, dds_xml, security;
  };
  auto ra = std::make_shared<RttArgs>();
  auto* rtt = bench.add_subcommand(
      "rtt", "Two-process round trip of a 7-joint state sample through sa::dds, next to ddsperf ping-pong");
  rtt->add_option("--duration", ra->duration, "Seconds per side (default 5)");
  rtt->add_option("--domain", ra->domain, "DDS domain (default: derived from the pid)");
  rtt->add_flag("--json", ra->json, "Machine-readable output");
  rtt->add_flag("--netns", ra->netns,
                "Across two network namespaces joined by a veth pair (the two-host round trip; needs root)");
  rtt->add_flag("--secure", ra->secure,
                "Also with DDS Security (authentication + access control), topics signed and encrypted, next to "
                "plain (target ratio <= 1.3 at p50)");
  rtt->add_option("--pong-netns", ra->pong_netns)->group("");  // internal: the ping side of --netns
  rtt->add_option("--dds-xml", ra->dds_xml)->group("");
  rtt->callback([ra] {
    if (ra->netns) {
      sa::tools::set_exit_code(run_rtt_netns(ra->duration, ra->domain, ra->json));
      return;
    }
    if (ra->secure) {
      sa::tools::set_exit_code(run_rtt_secure(ra->duration, ra->domain, ra->json));
      return;
    }
    sa::bench::RttOptions o;
    o.duration_s = ra->duration;
    o.domain = ra->domain;
    o.self_exe = self_exe();
    o.pong_netns = ra->pong_netns;
    if (!ra->dds_xml.empty()) o.dds_xml = read_text(ra->dds_xml);
    const auto r = sa::bench::run_rtt(o);
    print_rtt(r, ra->json);
    sa::tools::set_exit_code(r.project.count > 0 && r.ddsperf.count > 0 ? 0 : 1);
  });

  auto* pong = bench.add_subcommand("rtt-pong", "Echo side of `sa bench rtt`");
  pong->group("");
  pong->add_option("--domain", ra->domain)->required();
  pong->add_option("--idle", ra->idle, "Exit after this many seconds without a ping");
  pong->add_option("--security", ra->security, "Security directory (identity rtt_pong)");
  pong->callback([ra] { sa::tools::set_exit_code(sa::bench::run_rtt_pong(ra->domain, ra->idle, ra->security)); });

}

void add_loop(CLI::App& bench) {
  struct LoopArgs {
    double duration = 10.0;
    int fifo = 80;
    int cpu = -1;
    bool json = false;
    bool no_anchor = false;
  };
  auto la = std::make_shared<LoopArgs>();
  auto* loop = bench.add_subcommand(
      "loop", "Period jitter of the real-time executor at 1 kHz without and with the real-time set-up, next to "
              "cyclictest run the same way");
  loop->add_option("--duration", la->duration, "Seconds per run (default 10)");
  loop->add_option("--fifo", la->fifo, "SCHED_FIFO priority of the run with the set-up (default 80)")->check(sa::tools::int_in(0, 99));
  loop->add_option("--cpu", la->cpu, "CPU of the run with the set-up (default: the last)")->check(sa::tools::int_in(-1, 1023));
  loop->add_flag("--no-anchor", la->no_anchor, "Skip cyclictest");
  loop->add_flag("--json", la->json, "Machine-readable output");
  loop->callback([la] {
    sa::bench::LoopOptions o;
    o.duration_s = la->duration;
    o.fifo_priority = la->fifo;
    o.cpu = la->cpu;
    o.anchor = !la->no_anchor;
    // Without first: the set-up locks this process's memory for the rest of its life.
    o.setup = false;
    const auto without = sa::bench::run_loop(o);
    o.setup = true;
    const auto with = sa::bench::run_loop(o);
    print_loop(without, with, la->json, la->duration);
  });
}

void setup(CLI::App& app) {
  auto* bench = sa::tools::ensure_subcommand(app, "bench", "Benchmarks (figures next to their anchors)");
  bench->require_subcommand(1);
  sa::tools::add_bench_sim(*bench);

  add_rtt(*bench);
  add_loop(*bench);
}

}  // namespace

SA_COMMAND(bench, 80, setup);
