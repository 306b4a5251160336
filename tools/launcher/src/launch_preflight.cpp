#include "launch_preflight.hpp"

#include <algorithm>
#include <cstdio>
#include <ctime>

#include <spdlog/spdlog.h>

#include "sa/common/time.hpp"
#include "sa/runtime/executor.hpp"

namespace sa::launcher {

void LaunchPreflight::local_checks(preflight::Report& r) const {
  r.add(preflight::check_deployment(spec_, host_));
  const auto local = preflight::local_interfaces();
  r.add(preflight::check_network(spec_, host_, local));
  r.add(preflight::check_dds_config(spec_, host_));
  r.add(preflight::check_realtime(spec_, runtime::probe_realtime_capabilities(), preflight::kernel_version()));
  r.add(preflight::check_governor(preflight::read_cpu_governors()));
  r.add(preflight::check_security(spec_, host_));
  const int64_t t0 = monotonic_now_ns();
  try {
    const preflight::QosCheck q = preflight::check_qos_graph(spec_, host_);
    spdlog::debug("QoS check took {:.3f} s", ns_to_s(monotonic_now_ns() - t0));
    r.add(preflight::qos_item(q));
  } catch (const std::exception& e) {  // e.g. no DDS domain for the check in this process
    r.add({"qos", preflight::Verdict::warn, std::string("not checked: ") + e.what()});
  }
}

void LaunchPreflight::peer_checks(preflight::Report& r, preflight::PeerLink* link) const {
  if (spec_.hosts.size() < 2) return;
  std::vector<std::string> others;
  for (const auto& h : spec_.hosts) {
    if (h.name != host_) others.push_back(h.name);
  }
  if (!link) {
    for (const auto& h : others) {
      r.add({"peer " + h, preflight::Verdict::skip, "this machine's host is unknown; run --check --host NAME"});
    }
    return;
  }
  const double timeout = o_.peer_timeout_s.value_or(o_.check_only ? 5.0 : 60.0);
  spdlog::info("waiting up to {:.0f} s for host{} {} on DDS (domain {})", timeout, others.size() == 1 ? "" : "s",
               others.front() + (others.size() > 1 ? ", ..." : ""), spec_.domain);
  const int64_t t0 = monotonic_now_ns();
  const auto peers = link->wait_for_peers(timeout, &stop_, [&](double elapsed, const std::vector<std::string>& m) {
    spdlog::info("still waiting for host '{}' ({:.0f} s): start `sa launch {} --host {}` there", m.front(), elapsed,
                 spec_.file, m.front());
  });
  for (const auto& h : others) check_peer(r, *link, h, peers, timeout, t0);
  if (const auto imp = link->impostor()) {
    r.add({"one launcher", o_.check_only ? preflight::Verdict::warn : preflight::Verdict::fail,
           "another launcher already runs host '" + host_ + "' (pid " + std::to_string(imp->pid) + ", " + imp->file +
               ")" + (o_.check_only ? "" : "; stop it first")});
  }
}

// Host `h`: did it answer (t0: when the wait began), does it run the same deployment and
// CA, and its clock offset.
void LaunchPreflight::check_peer(preflight::Report& r, preflight::PeerLink& link, const std::string& h,
                                 const std::map<std::string, preflight::PeerHello>& peers, double timeout,
                                 int64_t t0) const {
  const runtime::HostSpec* hs = spec_.find_host(h);
  const auto& self = link.self();
  auto it = peers.find(h);
  if (it == peers.end()) {
    r.add({"peer " + h, preflight::Verdict::fail, no_answer(h, timeout, self)});
    return;
  }
  const auto& p = it->second;
  char when[32];
  std::snprintf(when, sizeof(when), "%.2f", ns_to_s(std::max<int64_t>(0, p.first_seen_mono_ns - t0)));
  r.add({"peer " + h, preflight::Verdict::pass,
         "host '" + h + "' (" + hs->address + ") answered after " + when + " s (launcher pid " +
             std::to_string(p.pid) + ")"});
  if (p.hash != self.hash) {
    r.add({"same deployment", preflight::Verdict::fail,
           "deployment mismatch: this host '" + host_ + "' runs " + self.file + " (" + self.deployment + ", hash " +
               self.hash + "), host '" + h + "' runs " + p.file + " (" + p.deployment + ", hash " + p.hash +
               "); start both hosts with the same file and the same --set values"});
  } else {
    r.add({"same deployment", preflight::Verdict::pass,
           "hosts '" + host_ + "' and '" + h + "' both run " + self.file + " (hash " + self.hash + ")"});
  }
  if (p.ca != self.ca) {
    r.add({"same CA", preflight::Verdict::fail,
           "host '" + h + "' uses " + (p.ca.empty() ? std::string("no DDS Security") : "identity CA " + p.ca) +
               ", this host " + (self.ca.empty() ? std::string("none") : self.ca) +
               ": copy one `sa security init` directory to both hosts"});
  } else if (!self.ca.empty()) {
    r.add({"same CA", preflight::Verdict::pass, "both hosts' identities are issued by identity CA " + self.ca});
  }
  const auto samples = link.ping(h, 32, 0.01, 0.5);
  r.add(preflight::clock_item(h, preflight::estimate_clock(samples)));
}

// What to look at when host `h` did not answer within `timeout` seconds.
std::string LaunchPreflight::no_answer(const std::string& h, double timeout, const preflight::PeerHello& self) const {
  const runtime::HostSpec* hs = spec_.find_host(h);
  const auto ports = runtime::dds_ports(spec_);
  return "no answer from host '" + h + "' (" + hs->address + ") on DDS within " +
         std::to_string(static_cast<int>(timeout)) + " s: is `sa launch " + spec_.file + " --host " + h +
         "` running there, on domain " + std::to_string(spec_.domain) + "? the firewalls must pass UDP " +
         std::to_string(ports.unicast_first) + "-" + std::to_string(ports.unicast_last) + " both ways" +
         (spec_.security.empty()
              ? std::string()
              : "; with DDS Security both hosts need credentials from the same `sa security init` "
                "(this host's identity CA " + self.ca + ") and the same security setting");
}

int LaunchPreflight::finish_check(const preflight::Report& r, const preflight::PeerLink* link) const {
  std::printf("pre-flight for '%s'%s:\n%s%s\n", spec_.name.c_str(),
              host_.empty() ? "" : (" on host '" + host_ + "'").c_str(), r.format().c_str(), r.summary().c_str());
  std::fflush(stdout);
  linger(link);
  return r.failed() ? kExitPreflightRefused : 0;
}

bool LaunchPreflight::report_before_start(const preflight::Report& r) const {
  const bool two_host = !spec_.hosts.empty();
  for (const auto& i : r.items) {
    const std::string line = fmt::format("pre-flight {} {}: {}", preflight::to_string(i.verdict), i.name, i.detail);
    if (i.verdict == preflight::Verdict::fail) {
      spdlog::error("{}", line);
    } else if (i.verdict == preflight::Verdict::warn) {
      spdlog::warn("{}", line);
    } else if (two_host) {
      spdlog::info("{}", line);
    }
  }
  spdlog::info("pre-flight: {}", r.summary());
  return !r.failed();
}

int LaunchPreflight::refuse(const preflight::PeerLink* link) const {
  spdlog::critical("pre-flight failed: refusing to start (details above; `sa launch {} --check` repeats the checks)",
                   spec_.file);
  linger(link);
  return kExitPreflightRefused;
}

// Keep answering the other hosts' hellos for a moment, so that a host checking at the
// same time also completes its checks (and sees the same mismatch).
void LaunchPreflight::linger(const preflight::PeerLink* link) const {
  if (!link) return;
  const int64_t end = monotonic_now_ns() + 1500 * kNsPerMs;
  while (monotonic_now_ns() < end && !stop_.requested()) {
    timespec ts{0, 20'000'000L};
    nanosleep(&ts, nullptr);
  }
}

}  // namespace sa::launcher
