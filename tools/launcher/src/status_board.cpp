#include "status_board.hpp"

#include <algorithm>
#include <cstdio>

#include <spdlog/spdlog.h>

#include "sa/common/time.hpp"
#include "sa/security/security.hpp"

namespace sa::launcher {

std::string ca_fingerprint(const runtime::DeploymentSpec& spec) {
  if (spec.security.empty()) return {};
  try {
    return security::ca_fingerprint(spec.security);
  } catch (const std::exception&) {
    return "unreadable";
  }
}

void StatusBoard::watch_peers(StatusCollector& status, preflight::PeerLink* link) {
  if (spec_.hosts.size() < 2 || host_.empty()) return;
  const int64_t now = monotonic_now_ns();
  if (now < next_peer_check_) return;
  next_peer_check_ = now + 200 * kNsPerMs;
  if (link) {
    for (const auto& b : link->take_byes()) spdlog::warn("host '{}' stopped its launcher ({})", b.host, b.reason);
  }
  const auto snap = status.snapshot();
  for (const auto& h : spec_.hosts) {
    if (h.name == host_) continue;
    int64_t latest = 0;
    bool any_alive = false;
    for (const auto& [name, ch] : snap) {
      if (ch.host != h.name) continue;
      latest = std::max(latest, ch.received_mono_ns);
      any_alive = any_alive || ch.alive;
    }
    if (latest == 0) continue;
    const bool lost = ns_to_s(now - latest) > 3.0 || !any_alive;
    bool& was = peer_lost_[h.name];
    if (lost && !was) {
      spdlog::error("host '{}' LOST: no status from its components for {:.1f} s (network, or its launcher stopped)",
                    h.name, ns_to_s(now - latest));
    } else if (!lost && was) {
      spdlog::info("host '{}' is back", h.name);
    }
    was = lost;
  }
}

void StatusBoard::print(StatusCollector& status, const std::vector<Child>& children) {
  if (o_.status_interval_s <= 0 && !o_.on_status) return;
  std::map<std::string, int> restarts;
  for (const auto& c : children) restarts[c.spec->name] = c.restarts;
  auto snap = status.snapshot();
  // This host's processes that are not running: their components' last status would
  // still read ACTIVE until it goes stale.
  for (const auto& c : children) {
    if (c.running) continue;
    for (const auto& comp : c.spec->components) {
      auto it = snap.find(comp.name);
      if (it == snap.end() || it->second.pid != c.pid) continue;
      it->second.state = c.restart_at_ns != 0 ? "RESTART" : "DOWN";
      it->second.received_mono_ns = monotonic_now_ns();
    }
  }
  const std::string table = security_line() + format_status_table(snap, 3.0, restarts) + alerts(snap, children);
  if (o_.on_status) o_.on_status(table);
  if (o_.status_interval_s > 0) std::fprintf(stdout, "%s", table.c_str());
  std::fflush(stdout);
}

// What the operator must notice: processes down, hosts lost, components reporting a loss.
std::string StatusBoard::alerts(const std::map<std::string, ComponentHealth>& snap,
                                const std::vector<Child>& children) const {
  std::string out;
  const int64_t now = monotonic_now_ns();
  for (const auto& c : children) {
    if (c.running) continue;
    if (c.restart_at_ns != 0) {
      out += fmt::format("! process {}: restarting in {:.1f} s ({}/{})\n", c.spec->name,
                         std::max(0.0, ns_to_s(c.restart_at_ns - now)), c.restarts + 1, c.spec->max_restarts);
    } else if (c.gave_up) {
      out += fmt::format("! process {}: FAILED (not restarted)\n", c.spec->name);
    }
  }
  for (const auto& [host, lost] : peer_lost_) {
    if (lost) out += fmt::format("! host {}: LOST\n", host);
  }
  for (const auto& [name, h] : snap) {
    if (h.detail.find("LOST") != std::string::npos && h.alive) out += fmt::format("! {}: {}\n", name, h.detail);
  }
  return out;
}

// First line of the status table: whether only the project's own participants can command.
std::string StatusBoard::security_line() const {
  if (spec_.security.empty()) {
    return "DDS security: OFF (any participant on domain " + std::to_string(spec_.domain) +
           " can publish; sa security init + --security DIR turn it on)\n";
  }
  const std::string prot = security::recorded_protection(spec_.security);
  return "DDS security: ON (authentication + access control, topics " +
         (prot == "sign" ? std::string("signed") : prot == "encrypt" ? std::string("encrypted") : std::string("?")) +
         "; identity CA " + ca_fingerprint(spec_) + ", " + spec_.security + ")\n";
}

}  // namespace sa::launcher
