// sa bench rtt: leader -> follower -> leader round trip between two processes through
// the project's DDS layer, next to Cyclone's ddsperf ping-pong with the same payload
// size, QoS (best effort, keep last 1) and configuration, measured in the same run.
#include <dds/ddsi/ddsi_serdata.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <tuple>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>

#include <spdlog/spdlog.h>

#include "sa/bench/anchors.hpp"
#include "sa/bench/bench.hpp"
#include "sa/common/stats.hpp"
#include "sa/common/time.hpp"
#include "sa/dds/endpoint.hpp"
#include "sa/dds/waitset.hpp"
#include "sa/security/security.hpp"

namespace sa::bench {

namespace {

LatencySummary summarize(const std::vector<double>& us, uint64_t lost) {
  LatencySummary s;
  s.count = us.size();
  s.lost = lost;
  if (us.empty()) return s;
  s.p50_us = percentile(us, 0.5);
  s.p99_us = percentile(us, 0.99);
  double sum = 0, mx = 0;
  for (double x : us) {
    sum += x;
    mx = std::max(mx, x);
  }
  s.mean_us = sum / static_cast<double>(us.size());
  s.max_us = mx;
  return s;
}

// Serialized size of one leader joint-state sample as it goes on the wire.
uint32_t serialized_size(dds::Participant& p, dds::Writer<sa_msg_JointState>& w) {
  auto topic = dds::topics::leader_joint_state();
  dds::QosOptions o;
  const auto qos = dds::make_qos(dds::QosProfile::control, o);
  const dds_entity_t r = dds_create_reader(p.handle(), p.topic(*topic.info, topic.name), qos.get(), nullptr);
  dds::Entity reader(dds::check(r, "dds_create_reader(size probe)"));
  sa_msg_JointState s{};
  w.publish(s, 0);
  for (int i = 0; i < 1000; ++i) {
    struct ddsi_serdata* sd = nullptr;
    dds_sample_info_t info;
    if (dds_takecdr(reader.get(), &sd, 1, &info, DDS_ANY_STATE) == 1) {
      const uint32_t n = ddsi_serdata_size(sd);
      ddsi_serdata_unref(sd);
      return n;
    }
    usleep(1000);
  }
  return 0;
}

using Interval = std::tuple<double, double, double, uint64_t>;  // p50, p99, max, count

// Count-weighted median of a per-interval percentile (idx 0: p50, 1: p99).
double weighted_median(const std::vector<Interval>& intervals, int idx) {
  std::vector<std::pair<double, uint64_t>> v;
  uint64_t total = 0;
  for (const auto& t : intervals) {
    v.emplace_back(idx == 0 ? std::get<0>(t) : std::get<1>(t), std::get<3>(t));
    total += std::get<3>(t);
  }
  std::sort(v.begin(), v.end());
  uint64_t acc = 0;
  for (const auto& [x, n] : v) {
    acc += n;
    if (acc * 2 >= total) return x;
  }
  return 0.0;
}

std::string env_prefix(const std::string& xml_path, const std::string& netns) {
  std::string s = netns.empty() ? "" : "ip netns exec " + netns + " ";
  return s + "env CYCLONEDDS_URI=file://" + xml_path + " ";
}

}  // namespace

void make_rtt_security(const std::string& dir, const std::string& protection) {
  security::InitSpec spec;
  spec.deployment = "bench_rtt";
  spec.protection = security::protection_from_string(protection);
  spec.validity_days = 1;
  const std::string ping = dds::topics::leader_joint_state().name, pong = dds::topics::follower_joint_state().name;
  spec.identities = {{"rtt_ping", {ping}, {ping, pong}}, {"rtt_pong", {pong}, {ping}}};
  security::init(spec, dir);
}

int run_rtt_pong(uint32_t domain, double idle_timeout_s, const std::string& security_dir) {
  dds::DomainConfig dc = dds::default_domain_config(domain);
  if (!security_dir.empty()) dc.security = dds::load_identity(security_dir, "rtt_pong");
  dds::Participant p(dc);
  dds::Reader<sa_msg_JointState> in(p, dds::topics::leader_joint_state());
  dds::Writer<sa_msg_JointState> out(p, dds::topics::follower_joint_state(), {}, "rtt_pong");
  dds::WaitSet ws(p);
  ws.attach_data(in.handle());
  int64_t last = monotonic_now_ns();
  while (ns_to_s(monotonic_now_ns() - last) < idle_timeout_s) {
    if (ws.wait(DDS_MSECS(100)) == 0) continue;
    sa_msg_JointState s{};
    if (in.take_latest(s) > 0) {
      out.publish(s, s.header.stamp_ns);
      last = monotonic_now_ns();
    }
  }
  return 0;
}

namespace {

// The project's round trip: leader joint state out, the pong's echo on the follower topic
// back; the per-second aggregation as ddsperf's.
void ping_project(const RttOptions& o, uint32_t domain, const std::string& xml, RttResult& res) {
  if (!o.ping_netns.empty()) {
    throw RuntimeError("--netns ping side must run inside its namespace (use `ip netns exec`)");
  }
  dds::DomainConfig dc{domain, false, xml, std::nullopt};
  if (!o.security_dir.empty()) dc.security = dds::load_identity(o.security_dir, "rtt_ping");
  dds::Participant p(dc);
  dds::Writer<sa_msg_JointState> out(p, dds::topics::leader_joint_state(), {}, "rtt_ping");
  dds::Reader<sa_msg_JointState> in(p, dds::topics::follower_joint_state());
  dds::WaitSet ws(p);
  ws.attach_data(in.handle());
  const int64_t match_deadline = monotonic_now_ns() + 15 * kNsPerSec;
  // The size probe's reader is local: wait for the remote one (two matches).
  res.payload_bytes = serialized_size(p, out);
  while ((out.matched_readers() < 1 || in.matched_writers() < 1) && monotonic_now_ns() < match_deadline) usleep(1000);
  if (in.matched_writers() < 1) throw RuntimeError("rtt: the pong process was not discovered within 15 s");

  std::vector<double> rtts;
  std::vector<std::vector<double>> per_second(1);
  int64_t next_second = monotonic_now_ns() + kNsPerSec;
  uint64_t lost = 0, k = 0;
  const int64_t end = monotonic_now_ns() + s_to_ns(o.duration_s);
  sa_msg_JointState s{};
  for (int j = 0; j < 7; ++j) s.q[j] = 0.1 * j;
  while (monotonic_now_ns() < end) {
    ++k;
    s.dq[0] = static_cast<double>(k);
    const int64_t t0 = monotonic_now_ns();
    out.publish(s, t0);
    bool got = false;
    while (!got) {
      if (ws.wait(DDS_MSECS(100)) == 0) break;
      in.take_each([&](const sa_msg_JointState& b, const dds_sample_info_t&) {
        if (b.dq[0] == static_cast<double>(k)) got = true;
      });
    }
    const int64_t t1 = monotonic_now_ns();
    if (!got) {
      ++lost;
      continue;
    }
    if (t1 >= next_second) {
      per_second.emplace_back();
      next_second += kNsPerSec;
    }
    if (k > o.warmup) {
      rtts.push_back(1e-3 * static_cast<double>(t1 - t0));
      per_second.back().push_back(rtts.back());
    }
  }
  res.project = summarize(rtts, lost);
  res.project_all_p99_us = res.project.p99_us;
  // Aggregate exactly as ddsperf's figures are: per-second percentiles, the first
  // second dropped, count-weighted median over the seconds.
  std::vector<std::tuple<double, double, double, uint64_t>> secs;
  for (size_t i = 1; i < per_second.size(); ++i) {
    if (per_second[i].empty()) continue;
    secs.emplace_back(percentile(per_second[i], 0.5), percentile(per_second[i], 0.99), 0.0, per_second[i].size());
  }
  if (!secs.empty()) {
    res.project.p50_us = weighted_median(secs, 0);
    res.project.p99_us = weighted_median(secs, 1);
  }
}

// ddsperf's round trip with the same payload size, best effort, waitset triggering.
void ping_ddsperf(const RttOptions& o, uint32_t domain, const std::string& xml_path, const std::string& dir,
                  RttResult& res) {
  const int dur = std::max(2, static_cast<int>(std::lround(o.duration_s)) + 1);
  const std::string common = " -D " + std::to_string(dur) + " -u -i " + std::to_string(domain) + " ";
  const std::string dpong = env_prefix(xml_path, o.pong_netns) + "ddsperf" +
                            " -D " + std::to_string(dur + 3) + " -u -i " + std::to_string(domain) +
                            " pong waitset > " + dir + "/ddsperf_pong.log 2>&1 &";
  std::system(dpong.c_str());
  const uint32_t size = res.payload_bytes > 4 ? res.payload_bytes - 4 : 12;
  const std::string out = capture(env_prefix(xml_path, o.ping_netns) + "ddsperf" + common + "ping size " +
                                  std::to_string(size) + " waitset 2>&1");
  // Per-second lines: "... size N mean Xus min Xus 50% Xus 90% Xus 99% Xus max Xus cnt N".
  const std::regex line(R"(50% ([0-9.]+)us 90% [0-9.]+us 99% ([0-9.]+)us max ([0-9.]+)us cnt ([0-9]+))");
  std::vector<std::tuple<double, double, double, uint64_t>> intervals;
  std::istringstream lines(out);
  for (std::string l; std::getline(lines, l);) {
    std::smatch m;
    if (std::regex_search(l, m, line)) {
      intervals.emplace_back(std::stod(m[1]), std::stod(m[2]), std::stod(m[3]), std::stoull(m[4]));
    }
  }
  if (intervals.size() > 1) intervals.erase(intervals.begin());  // warm-up second
  if (!intervals.empty()) {
    // ddsperf's ping mode records (t_now - t_sent) / 2 (ddsperf.c, process_pong ->
    // update_roundtrip): half the round trip. Double it to compare round trips.
    res.ddsperf.p50_us = 2.0 * weighted_median(intervals, 0);
    res.ddsperf.p99_us = 2.0 * weighted_median(intervals, 1);
    for (const auto& t : intervals) {
      res.ddsperf.count += std::get<3>(t);
      res.ddsperf.max_us = std::max(res.ddsperf.max_us, 2.0 * std::get<2>(t));
    }
    res.ddsperf_note = "ddsperf prints half round trips per 1 s interval; shown doubled, count-weighted median of " +
                       std::to_string(intervals.size()) + " intervals (first second dropped as warm-up)";
  } else {
    res.ddsperf_note = "ddsperf produced no latency lines: " + out.substr(0, 300);
  }
}

}  // namespace

RttResult run_rtt(const RttOptions& o) {
  RttResult res;
  const uint32_t domain = o.domain != 0 ? o.domain : 150 + static_cast<uint32_t>(getpid()) % 70;
  const std::string xml = o.dds_xml.empty() ? dds::loopback_domain_xml() : o.dds_xml;
  char tmpl[] = "/tmp/sa-rtt-XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  const std::string xml_path = dir + "/cyclonedds.xml";
  std::ofstream(xml_path) << xml;

  const std::string pong_cmd = env_prefix(xml_path, o.pong_netns) + o.self_exe + " bench rtt-pong --domain " +
                               std::to_string(domain) + " --idle 3" +
                               (o.security_dir.empty() ? "" : " --security " + o.security_dir) + " > " + dir +
                               "/pong.log 2>&1 & echo $!";
  const std::string pid_text = capture(pong_cmd);
  const pid_t pong_pid = static_cast<pid_t>(std::atol(pid_text.c_str()));
  ping_project(o, domain, xml, res);
  if (pong_pid > 0) {
    kill(pong_pid, SIGTERM);
  }
  if (o.ddsperf) ping_ddsperf(o, domain, xml_path, dir, res);
  std::system(("rm -rf " + dir).c_str());
  return res;
}

}  // namespace sa::bench
