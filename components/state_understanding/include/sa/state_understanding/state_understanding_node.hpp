#pragma once
// state_understanding component: binds ContactEstimator to DDS (1 kHz).
//
// Reads:  sa/follower/ee_pose (EE pose and velocity in O, from the follower's model),
//         sa/follower/ee_wrench (f_ext, EE frame), sa/task (hole pose and geometry),
//         sa/event (trial_start resets the trial latch), sa/command (verb reset)
// Writes: sa/shared/contact_state (every tick once pose and wrench have arrived),
//         sa/event (phase, first_contact)
// Parameters: components/state_understanding/README.md.
#include "sa/runtime/registry.hpp"

namespace sa::state_understanding {

void register_components(runtime::ComponentRegistry& r);

}  // namespace sa::state_understanding
