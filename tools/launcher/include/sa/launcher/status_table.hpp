#pragma once
// `sa launch`'s table of component health from sa/status.
#include <map>
#include <string>

#include "sa/dds/component_status.hpp"

namespace sa::launcher {

using dds::ComponentHealth;
using dds::StatusCollector;

// A fixed-width text table: component, process, host, state, rate, jitter p99, step p99,
// overruns, deadline misses, restarts (with a restarts map; "-" for processes not in it,
// e.g. another host's), and the component's status detail. Components whose status is
// older than stale_s are marked STALE, those whose writer is gone GONE.
std::string format_status_table(const std::map<std::string, ComponentHealth>& health, double stale_s = 3.0,
                                const std::map<std::string, int>& restarts = {});

}  // namespace sa::launcher
