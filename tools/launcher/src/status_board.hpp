#pragma once
// What `sa launch` tells the operator while it runs: the periodic status table (with
// this host's processes that are down or restarting, lost hosts, components reporting a
// loss) and, in two-host deployments, when another host goes quiet and when it returns.
#include <map>
#include <string>

#include "sa/launcher/launcher.hpp"
#include "sa/launcher/status_table.hpp"
#include "sa/preflight/peer_link.hpp"
#include "sa/runtime/deployment.hpp"
#include "supervisor.hpp"

namespace sa::launcher {

// The identity CA's fingerprint of the deployment's security directory ("" without
// security, "unreadable" if it cannot be read).
std::string ca_fingerprint(const runtime::DeploymentSpec& spec);

class StatusBoard {
 public:
  // `host`: this launcher's host ("" for single-host files).
  StatusBoard(const runtime::DeploymentSpec& spec, const std::string& host, const LaunchOptions& o)
      : spec_(spec), host_(host), o_(o) {}

  // Logs other hosts' launchers stopping (from `link`, may be null) and hosts whose
  // components all go quiet or come back; checks at most every 200 ms.
  void watch_peers(StatusCollector& status, preflight::PeerLink* link);
  // Prints the table (status_interval_s > 0) and hands it to on_status.
  void print(StatusCollector& status, const std::vector<Child>& children);

 private:
  std::string alerts(const std::map<std::string, ComponentHealth>& snap, const std::vector<Child>& children) const;
  std::string security_line() const;

  const runtime::DeploymentSpec& spec_;
  const std::string& host_;
  const LaunchOptions& o_;
  std::map<std::string, bool> peer_lost_;
  int64_t next_peer_check_ = 0;
};

}  // namespace sa::launcher
