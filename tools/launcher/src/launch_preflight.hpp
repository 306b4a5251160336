#pragma once
// The pre-flight part of `sa launch`: the local checks, the checks against the other
// hosts' launchers (answer, same deployment, same CA, clock offset, one launcher per
// host), and how a report ends a --check or refuses a start.
#include <string>

#include "sa/launcher/launcher.hpp"
#include "sa/preflight/peer_link.hpp"
#include "sa/preflight/preflight.hpp"
#include "sa/runtime/component.hpp"
#include "sa/runtime/deployment.hpp"

namespace sa::launcher {

class LaunchPreflight {
 public:
  // `host`: this launcher's host ("" for single-host files or when it is unknown).
  LaunchPreflight(const runtime::DeploymentSpec& spec, const std::string& host, const LaunchOptions& o,
                  runtime::StopToken& stop)
      : spec_(spec), host_(host), o_(o), stop_(stop) {}

  // Deployment, network, DDS configuration, real-time permission, CPU governor, security, QoS.
  void local_checks(preflight::Report& r) const;
  // With two or more hosts: waits for the other launchers on `link` (null: this host is
  // unknown, every peer is skipped) and checks each that answers.
  void peer_checks(preflight::Report& r, preflight::PeerLink* link) const;
  // --check: prints the report; returns the exit code.
  int finish_check(const preflight::Report& r, const preflight::PeerLink* link) const;
  // Logs the report; false if it refuses the start.
  bool report_before_start(const preflight::Report& r) const;
  // Logs the refusal; returns the exit code.
  int refuse(const preflight::PeerLink* link) const;

 private:
  void check_peer(preflight::Report& r, preflight::PeerLink& link, const std::string& h,
                  const std::map<std::string, preflight::PeerHello>& peers, double timeout, int64_t t0) const;
  std::string no_answer(const std::string& h, double timeout, const preflight::PeerHello& self) const;
  void linger(const preflight::PeerLink* link) const;

  const runtime::DeploymentSpec& spec_;
  const std::string& host_;
  const LaunchOptions& o_;
  runtime::StopToken& stop_;
};

}  // namespace sa::launcher
