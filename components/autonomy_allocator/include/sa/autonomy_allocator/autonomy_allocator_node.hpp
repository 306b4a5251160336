#pragma once
// autonomy_allocator component: binds AutonomyAllocator to DDS (1 kHz).
//
// Reads:  sa/shared/contact_state (lateral force, phase), sa/skill/status (the active
//         skill, attributed from its stamp on), sa/command (verb override),
//         sa/leader/ee_pose (only with leader_speed_limit > 0)
// Writes: sa/shared/autonomy (eta, skill name/version/params hash, reason; every tick),
//         sa/event (autonomy on/off, override, command_rejected)
// Parameters: components/autonomy_allocator/README.md.
#include "sa/runtime/registry.hpp"

namespace sa::autonomy_allocator {

void register_components(runtime::ComponentRegistry& r);

}  // namespace sa::autonomy_allocator
