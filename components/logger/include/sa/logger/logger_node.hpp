#pragma once
// The `logger` component: records the deployment's topics into an MCAP file (see
// components/logger/README.md for parameters, QoS, episodes and health).
//
// Reads:  every selected project topic (serialized, dds_takecdr), plus sa/event,
//         sa/command (verb "episode") and sa/status (deadline misses) for episodes
// Writes: the recording file; sa/event (episode_start, episode_health,
//         episode_discarded, episode_error)
// Rate:   200 Hz by default (it only takes and enqueues; the file is written on a
//         background thread). An empty `out` parameter leaves the component idle.
#include "sa/runtime/registry.hpp"

namespace sa::logger {

void register_components(runtime::ComponentRegistry& r);

}  // namespace sa::logger
