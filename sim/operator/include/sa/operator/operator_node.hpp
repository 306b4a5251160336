#pragma once
// operator component: a simulated human at the leader.
//   Reads:  sa/sim/ground_truth (ONLY through the perception model: the camera view),
//           sa/leader/robot_state (the grip: proprioception), sa/task
//   Writes: sa/leader/hand_wrench (base frame, at the leader EE), sa/operator/state
// Parameters: level (novice|intermediate|expert), participant (id), seed, mode (whether
// force feedback exists), task, start_delay_s.
#include "sa/runtime/registry.hpp"

namespace sa::operator_model {

void register_components(runtime::ComponentRegistry& r);

}  // namespace sa::operator_model
