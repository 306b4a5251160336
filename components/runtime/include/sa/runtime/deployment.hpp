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
//   realtime: {priority: 0, cpus: []}  # SCHED_FIFO priority (0: default scheduler), loop CPUs
//   realtime:                     # all keys optional:
//     priority: 80                # SCHED_FIFO priority of the real-time processes' loops
//     cpus: [1]                   # loop threads pinned to these CPUs (round robin)
//     lock_memory: true           # mlockall + heap and stack prefault per real-time process
//     required: true              # a process that is not granted the above refuses to run
//     deadline_miss_budget: 0.001 # overruns + input deadline misses per tick (status)
//   qos_overrides: {"sa/some/topic": record}
//   multicast: false              # DDS discovery by multicast (default off: unicast peers)
//   security: ../secrets/sim      # DDS Security directory (sa security init; relative to this
//                                 # file); every process joins with its own identity
//   hosts:                        # two-host deployments (SPEC §8); omit for one host
//     - {name: leader, address: 198.18.0.1}            # IPv4 address on the deployment network
//     - {name: follower, address: 198.18.0.2, interface: eth1}   # interface: select by name
//   processes:
//     - name: follower
//       host: follower            # with hosts:, required
//       restart: on-failure       # never | on-failure | always
//       max_restarts: 5           # restarts before the launcher gives up on the process
//       restart_backoff_s: 0.5    # first restart delay; doubles with every restart (max 64x)
//       heartbeat_timeout_s: 3    # no sa/status from its components for this long: kill and
//                                 # restart per policy (0: off)
//       depends_on: [leader]      # started after these ACTIVE (same host); `leader` alone: [leader]
//       realtime: false           # a non-real-time process (cameras, logger, operator,
//                                 # monitor): default scheduler, no locking (default true)
//       cpus: [0]                 # this process's loop CPUs (default: realtime: cpus:)
//       priority: 60              # this process's SCHED_FIFO priority (default: realtime:
//                                 # priority:, 0 for realtime: false), e.g. a 1 kHz
//                                 # non-real-time process just below the real-time loops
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

#include "sa/dds/participant.hpp"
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
  std::string where;  // file:line:column
};

struct ProcessSpec {
  std::string name;
  std::string host;
  std::vector<ComponentSpec> components;
  RestartPolicy restart = RestartPolicy::never;
  int max_restarts = 5;
  double restart_backoff_s = 0.5;    // s, doubles per restart
  double heartbeat_timeout_s = 3.0;  // s without a status heartbeat before a kill; 0: off
  std::vector<std::string> depends_on;
  bool realtime = true;   // false: default scheduler and no memory locking under the real-time executor
  std::vector<int> cpus;  // loop CPUs of this process; empty: the deployment's
  int priority = -1;      // SCHED_FIFO priority of this process's loops; -1: the deployment's (0 if not realtime)
  std::string where;
};

struct HostSpec {
  std::string name;
  std::string address;    // IPv4 address of this host on the deployment network (dotted quad)
  std::string interface;  // network interface name; selects the interface instead of `address`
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
  bool lock_memory = false;
  bool realtime_required = false;
  double deadline_miss_budget = 0.001;
  bool multicast = false;
  std::map<std::string, std::string> vars;
  std::map<std::string, dds::QosProfile, std::less<>> qos_overrides;
  std::vector<HostSpec> hosts;
  std::vector<ProcessSpec> processes;
  std::string content_hash;  // hex FNV-1a of the file text after variable substitution
  std::string security;      // DDS Security directory ("" = off); sa launch --security overrides

  const ProcessSpec* find_process(std::string_view name) const;
  const HostSpec* find_host(std::string_view name) const;
  // Processes that run on `host` (every process when the file has no hosts:).
  std::vector<const ProcessSpec*> processes_on(std::string_view host) const;
};

// Loads and validates a deployment file. `overrides` replace entries of `vars:`
// (unknown names are errors). Throws ConfigError with file:line:column (alias bombs too).
DeploymentSpec load_deployment(const std::string& path, const std::map<std::string, std::string>& overrides = {});
DeploymentSpec parse_deployment(const std::string& text, const std::string& file,
                                const std::map<std::string, std::string>& overrides = {});

// The generated Cyclone DDS configuration of one host of a two-host deployment
// (never edited by hand): the host's interface (by name if `interface:` is set, else
// by `address:`), multicast on or off (`multicast:`), every host's address as a unicast
// peer, participant index auto. The text is a complete <CycloneDDS> document that also
// works as a CYCLONEDDS_URI file. Throws ConfigError for an unknown host or a file
// without hosts:.
std::string host_dds_xml(const DeploymentSpec& d, std::string_view host);
// The domain configuration a process of `host` uses: host_dds_xml() for files with
// hosts:, else the single-host default (dds::default_domain_config).
dds::DomainConfig host_domain_config(const DeploymentSpec& d, std::string_view host);
// Highest participant index a host may use (every process, the launcher and a few tools).
int max_participant_index(const DeploymentSpec& d);
// UDP ports a participant with index i uses in domain d (Cyclone defaults): unicast
// discovery 7410 + 250 d + 2 i, unicast data 7411 + 250 d + 2 i; multicast discovery
// 7400 + 250 d and data 7401 + 250 d.
struct DdsPorts {
  int multicast_discovery, multicast_data;
  int unicast_first, unicast_last;  // both kinds, indices 0..max_participant_index
};
DdsPorts dds_ports(const DeploymentSpec& d);

// "key=value" strings (CLI --set) into a map; throws ConfigError on a malformed item.
std::map<std::string, std::string> parse_overrides(const std::vector<std::string>& items);

// The DDS domain a tool should use: --domain if given, else $SA_DOMAIN, else 42.
uint32_t default_domain();

}  // namespace sa::runtime
