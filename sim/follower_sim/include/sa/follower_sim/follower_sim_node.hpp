#pragma once
// follower_sim component: the follower arm, its peg and the hole fixture in ODE (1 kHz
// control, finer physics). Steps first in every lockstep tick.
//
// Reads:  sa/follower/torque_command
// Writes: sa/follower/robot_state (sensed: q, dq, tau_J, tau_ext, F_ext_K with noise),
//         sa/sim/ground_truth (evaluation only), sa/task (state QoS, once)
// Until the first torque command arrives the arm is held in its start configuration
// ("brakes engaged"), as a real arm is before its controller starts.
#include "sa/runtime/registry.hpp"

namespace sa::follower_sim {

void register_components(runtime::ComponentRegistry& r);

}  // namespace sa::follower_sim
