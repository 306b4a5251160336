#include "sa/preflight/preflight.hpp"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <net/if.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>

namespace sa::preflight {
namespace {

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof(b), f, v);
  return b;
}

std::string join(const std::vector<std::string>& v, const std::string& sep = ", ") {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

}  // namespace

std::string_view to_string(Verdict v) {
  switch (v) {
    case Verdict::pass: return "PASS";
    case Verdict::warn: return "WARN";
    case Verdict::fail: return "FAIL";
    case Verdict::skip: return "SKIP";
  }
  return "?";
}

bool Report::failed() const { return count(Verdict::fail) > 0; }

int Report::count(Verdict v) const {
  return static_cast<int>(std::count_if(items.begin(), items.end(), [v](const CheckItem& i) { return i.verdict == v; }));
}

std::string Report::format() const {
  size_t w = 0;
  for (const auto& i : items) w = std::max(w, i.name.size());
  std::string out;
  for (const auto& i : items) {
    out += "  " + std::string(to_string(i.verdict)) + "  " + i.name + std::string(w - i.name.size() + 2, ' ') +
           i.detail + "\n";
  }
  return out;
}

std::string Report::summary() const {
  return std::to_string(count(Verdict::pass)) + " pass, " + std::to_string(count(Verdict::warn)) + " warn, " +
         std::to_string(count(Verdict::fail)) + " fail, " + std::to_string(count(Verdict::skip)) + " skip";
}

std::vector<LocalInterface> local_interfaces() {
  std::vector<LocalInterface> out;
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return out;
  for (ifaddrs* a = list; a != nullptr; a = a->ifa_next) {
    if (a->ifa_addr == nullptr || a->ifa_addr->sa_family != AF_INET || !(a->ifa_flags & IFF_UP)) continue;
    char buf[INET_ADDRSTRLEN] = {};
    inet_ntop(AF_INET, &reinterpret_cast<const sockaddr_in*>(a->ifa_addr)->sin_addr, buf, sizeof(buf));
    out.push_back({a->ifa_name, buf});
  }
  freeifaddrs(list);
  return out;
}

std::string detect_host(const runtime::DeploymentSpec& d, const std::vector<LocalInterface>& local) {
  std::vector<std::string> match;
  for (const auto& h : d.hosts) {
    const bool hit = std::any_of(local.begin(), local.end(), [&](const LocalInterface& l) {
      return h.address.empty() ? l.name == h.interface : l.address == h.address;
    });
    if (hit) match.push_back(h.name);
  }
  return match.size() == 1 ? match.front() : "";
}

CheckItem check_deployment(const runtime::DeploymentSpec& d, const std::string& host) {
  CheckItem it{"deployment", Verdict::pass, ""};
  std::vector<std::string> mine;
  for (const auto* p : d.processes_on(host)) mine.push_back(p->name);
  it.detail = d.name + " (" + d.file + ", hash " + d.content_hash + "): " + std::to_string(d.processes.size()) +
              " process" + (d.processes.size() == 1 ? "" : "es");
  if (!d.hosts.empty()) {
    it.detail += " on " + std::to_string(d.hosts.size()) + " hosts";
    if (host.empty()) {
      it.detail += "; no --host given and this machine has none of the hosts' addresses";
    } else {
      it.detail += "; host '" + host + "' runs " + join(mine);
    }
  }
  if (!d.hosts.empty() && !host.empty() && mine.empty()) {
    it.verdict = Verdict::fail;
    it.detail += "nothing (no process has host: " + host + ")";
  }
  return it;
}

CheckItem check_network(const runtime::DeploymentSpec& d, const std::string& host,
                        const std::vector<LocalInterface>& local) {
  CheckItem it{"network", Verdict::pass, ""};
  if (d.hosts.empty()) {
    it.detail = "single host: DDS on the loopback interface, no multicast";
    return it;
  }
  std::vector<std::string> here;
  for (const auto& l : local) here.push_back(l.name + " " + l.address);
  const runtime::HostSpec* h = d.find_host(host);
  if (h == nullptr) {
    it.verdict = Verdict::skip;
    it.detail = "this machine is none of the hosts (its addresses: " + join(here) +
                "); run with --host NAME on each host";
    return it;
  }
  const LocalInterface* by_name = nullptr;
  const LocalInterface* by_addr = nullptr;
  for (const auto& l : local) {
    if (!h->interface.empty() && l.name == h->interface) by_name = &l;
    if (!h->address.empty() && l.address == h->address) by_addr = &l;
  }
  if (!h->interface.empty() && by_name == nullptr) {
    it.verdict = Verdict::fail;
    it.detail = "interface " + h->interface + " of host '" + host + "' is not up here (interfaces: " + join(here) +
                "); fix interface: in the deployment file or bring it up";
  } else if (!h->address.empty() && by_addr == nullptr) {
    it.verdict = Verdict::fail;
    it.detail = "address " + h->address + " of host '" + host + "' is not configured here (addresses: " +
                join(here) + "); is this machine host '" + host + "'? fix address: in the deployment file";
  } else {
    const LocalInterface* l = by_name ? by_name : by_addr;
    it.detail = "host '" + host + "' is " + l->name + " " + l->address;
    if (by_name && !h->address.empty() && by_name->address != h->address && by_addr == nullptr) {
      it.verdict = Verdict::warn;
      it.detail += "; but the file says address " + h->address + ", which the other hosts use as peer";
    }
  }
  return it;
}

CheckItem check_dds_config(const runtime::DeploymentSpec& d, const std::string& host) {
  CheckItem it{"dds config", Verdict::pass, ""};
  const runtime::DdsPorts ports = runtime::dds_ports(d);
  if (d.hosts.empty()) {
    it.detail = "domain " + std::to_string(d.domain) + ", loopback, unicast discovery via 127.0.0.1";
    return it;
  }
  std::vector<std::string> peers;
  for (const auto& h : d.hosts) {
    if (!h.address.empty()) peers.push_back(h.address);
  }
  const runtime::HostSpec* h = d.find_host(host);
  it.detail = "domain " + std::to_string(d.domain) + ", generated" +
              (h ? " for '" + host + "': interface " + (h->interface.empty() ? h->address : h->interface) : "") +
              ", multicast " + (d.multicast ? "on" : "off") + ", peers " + join(peers, " ") +
              ", participant index auto (max " + std::to_string(runtime::max_participant_index(d)) +
              "), UDP " + std::to_string(ports.unicast_first) + "-" + std::to_string(ports.unicast_last) +
              (d.multicast ? " and " + std::to_string(ports.multicast_discovery) + "-" +
                                 std::to_string(ports.multicast_data)
                           : std::string()) +
              " (sa launch --print-dds-config)";
  return it;
}

CheckItem check_realtime(const runtime::DeploymentSpec& d, const runtime::RealtimeCapabilities& caps,
                         std::string_view kernel) {
  CheckItem it{"real-time", Verdict::pass, ""};
  const bool preempt_rt = kernel.find("PREEMPT_RT") != std::string_view::npos;
  const std::string k = preempt_rt ? "PREEMPT_RT kernel" : "kernel without PREEMPT_RT";
  if (caps.fifo_permitted) {
    it.detail = "SCHED_FIFO permitted (max priority " + std::to_string(caps.fifo_max_priority) + "), " + k +
                (d.fifo_priority > 0 ? "; loops run at priority " + std::to_string(d.fifo_priority)
                                     : "; the deployment does not ask for it (realtime: {priority: 0})");
  } else {
    // A deployment with realtime: {required: true} would refuse to run its loops: say so first.
    const bool refused = d.realtime_required && d.fifo_priority > 0;
    it.verdict = refused ? Verdict::fail : Verdict::warn;
    it.detail = "SCHED_FIFO not permitted, " + k +
                (refused ? "; the deployment requires it (realtime: required: true)"
                         : d.fifo_priority > 0 ? "; loops fall back to the default scheduler" : "") +
                "; allow it with `rtprio 99` in /etc/security/limits.d/ (group of the user) or CAP_SYS_NICE";
  }
  return it;
}

std::vector<std::string> read_cpu_governors() {
  std::vector<std::string> out;
  const long n = sysconf(_SC_NPROCESSORS_CONF);
  for (long i = 0; i < n; ++i) {
    std::ifstream f("/sys/devices/system/cpu/cpu" + std::to_string(i) + "/cpufreq/scaling_governor");
    std::string g;
    if (f) std::getline(f, g);
    out.push_back(g);
  }
  return out;
}

CheckItem check_governor(const std::vector<std::string>& governors) {
  CheckItem it{"cpu governor", Verdict::pass, ""};
  std::map<std::string, int> count;
  for (const auto& g : governors) ++count[g.empty() ? "?" : g];
  if (governors.empty() || (count.size() == 1 && count.count("?"))) {
    it.verdict = Verdict::skip;
    it.detail = "not exposed here (no cpufreq: virtual machine or container); check it on the real PCs";
    return it;
  }
  std::vector<std::string> parts;
  for (const auto& [g, n] : count) parts.push_back(g + " x" + std::to_string(n));
  it.detail = join(parts);
  if (count.size() != 1 || !count.count("performance")) {
    it.verdict = Verdict::warn;
    it.detail += "; frequency scaling adds wake-up latency to 1 kHz loops: `cpupower frequency-set -g performance`";
  }
  return it;
}

std::string kernel_version() {
  utsname u{};
  if (uname(&u) != 0) return "";
  return std::string(u.release) + " " + u.version;
}

CheckItem qos_item(const QosCheck& q) {
  CheckItem it{"qos", Verdict::pass, ""};
  if (!q.not_configured_here.empty()) {
    it.verdict = Verdict::fail;
    it.detail = "cannot configure this host's components: " + join(q.not_configured_here, "; ");
    return it;
  }
  if (!q.incompatible.empty()) {
    it.verdict = Verdict::fail;
    std::vector<std::string> v;
    for (const auto& f : q.incompatible) v.push_back(f.topic + ": " + f.writer + " -> " + f.reader + ": " + f.why);
    it.detail = std::to_string(q.incompatible.size()) + " of " + std::to_string(q.pairs) +
                " reader/writer pairs cannot match (nothing would arrive): " + join(v, "; ");
    return it;
  }
  it.detail = std::to_string(q.pairs) + " reader/writer pairs on " + std::to_string(q.topics) + " topics compatible (" +
              std::to_string(q.cross_host_pairs) + " cross-host), " + std::to_string(q.components) + " components";
  if (!q.unwritten.empty()) it.detail += "; read, written only by tools: " + join(q.unwritten, " ");
  if (!q.not_configured.empty()) {
    it.verdict = Verdict::warn;
    it.detail += "; not checked (cannot configure here, other host): " + join(q.not_configured, "; ");
  }
  return it;
}

ClockEstimate estimate_clock(std::span<const PingSample> samples) {
  ClockEstimate e;
  std::vector<double> rtts;
  double best = INFINITY;
  for (const auto& s : samples) {
    const double rtt = 1e-9 * static_cast<double>((s.t4_ns - s.t1_ns) - (s.t3_ns - s.t2_ns));
    if (!(rtt >= 0)) continue;
    // Differences first: the stamps are ~1.7e18 ns, beyond a double's exact integers.
    const double theta = 0.5e-9 * (static_cast<double>(s.t2_ns - s.t1_ns) + static_cast<double>(s.t3_ns - s.t4_ns));
    rtts.push_back(rtt);
    if (rtt < best) {
      best = rtt;
      e.offset_s = theta;
    }
  }
  if (rtts.empty()) return e;
  std::sort(rtts.begin(), rtts.end());
  e.valid = true;
  e.samples = static_cast<int>(rtts.size());
  e.rtt_min_s = rtts.front();
  e.rtt_max_s = rtts.back();
  e.rtt_p50_s = rtts[rtts.size() / 2];
  e.error_bound_s = 0.5 * best;
  return e;
}

CheckItem clock_item(const std::string& peer, const ClockEstimate& e, double warn_s) {
  CheckItem it{"clock " + peer, Verdict::pass, ""};
  if (!e.valid) {
    it.verdict = Verdict::fail;
    it.detail = "no ping answered by host '" + peer + "'";
    return it;
  }
  it.detail = "offset " + fmt("%+.3f", 1e3 * e.offset_s) + " ms (+-" + fmt("%.3f", 1e3 * e.error_bound_s) +
              " ms), DDS round trip min " + fmt("%.0f", 1e6 * e.rtt_min_s) + " us, median " +
              fmt("%.0f", 1e6 * e.rtt_p50_s) + " us (" + std::to_string(e.samples) + " pings)";
  if (std::abs(e.offset_s) > warn_s) {
    it.verdict = Verdict::warn;
    it.detail += "; above " + fmt("%.1f", 1e3 * warn_s) +
                 " ms: stamps from both hosts go into one recording, synchronise the clocks (chrony or PTP, "
                 "docs/two_host.md)";
  }
  return it;
}

}  // namespace sa::preflight
