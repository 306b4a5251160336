#pragma once
// Deployment files (deployment/*.yaml): hosts, processes, the components in each,
// their parameters and QoS overrides, the executor. Format:
//
//   name: sim_bilateral
//   description: ...
//   executor: realtime            # or lockstep (then everything runs in one process)
//   domain: 42                    # DDS domain (default 42, or $SA_DOMAIN)
//   vars: {mode: bilateral}       # ${mode} anywhere below; sa launch --set mode=shared
//   lockstep: {tick_ms: 1}
//   realtime: {priority: 0, cpus: []}
//   qos_overrides: {"sa/some/topic": record}
//   hosts: [{name: leader, address: 198.18.0.1, interface: veth0}]
//   processes:
//     - name: follower
//       host: follower            # with hosts:, required
//       restart: on-failure       # never | on-failure | always
//       max_restarts: 5
//       depends_on: [leader]
//       components:
//         - type: follower_sim    # registered component type
//           name: follower_sim    # default: the type
//           rate_hz: 1000         # default: the component's own
//           params: {...}
//           qos_overrides: {...}
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "sa/dds/qos.hpp"
#include "sa/runtime/component.hpp"

namespace sa::runtime {

enum class RestartPolicy { never, on_failure, always };

struct ComponentSpec {
  std::string name;
  std::string type;
  double rate_hz = 0.0;  // 0: the component's default
  YAML::Node params;
  std::map<std::string, dds::QosProfile, std::less<>> qos_overrides;
  std::string where;  // file:line
};

struct ProcessSpec {
  std::string name;
  std::string host;
  std::vector<ComponentSpec> components;
  RestartPolicy restart = RestartPolicy::never;
  int max_restarts = 5;
  double restart_backoff_s = 0.5;
  std::vector<std::string> depends_on;
  std::string where;
};

struct HostSpec {
  std::string name;
  std::string address;    // IPv4 address of this host on the deployment network
  std::string interface;  // network interface name (alternative to address)
  std::string where;
};

struct DeploymentSpec {
  std::string file;
  std::string name;
  std::string description;
  ExecutorKind executor = ExecutorKind::realtime;
  uint32_t domain = 42;
  int64_t tick_ns = 1'000'000;
  int fifo_priority = 0;
  std::vector<int> cpus;
  bool multicast = false;
  std::map<std::string, std::string> vars;
  std::map<std::string, dds::QosProfile, std::less<>> qos_overrides;
  std::vector<HostSpec> hosts;
  std::vector<ProcessSpec> processes;
  std::string content_hash;  // hex FNV-1a of the file text after variable substitution

  const ProcessSpec* find_process(std::string_view name) const;
  const HostSpec* find_host(std::string_view name) const;
};

// Loads and validates a deployment file. `overrides` replace entries of `vars:`
// (unknown names are errors). Throws ConfigError with file:line.
DeploymentSpec load_deployment(const std::string& path, const std::map<std::string, std::string>& overrides = {});
DeploymentSpec parse_deployment(const std::string& text, const std::string& file,
                                const std::map<std::string, std::string>& overrides = {});

// "key=value" strings (CLI --set) into a map; throws ConfigError on a malformed item.
std::map<std::string, std::string> parse_overrides(const std::vector<std::string>& items);

// The DDS domain a tool should use: --domain if given, else $SA_DOMAIN, else 42.
uint32_t default_domain();

}  // namespace sa::runtime
