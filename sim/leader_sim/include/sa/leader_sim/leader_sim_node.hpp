#pragma once
// leader_sim component: the simulated leader arm (ODE, no contacts).
//   Reads:  sa/leader/torque_command, sa/leader/hand_wrench (base frame, at the EE)
//   Writes: sa/leader/robot_state (tau_ext / F_ext_K: the hand's wrench as the arm senses it)
// scripted_hand component: a scripted operator hand.
//   Reads:  sa/leader/robot_state     Writes: sa/leader/hand_wrench
#include "sa/runtime/registry.hpp"

namespace sa::leader_sim {

void register_components(runtime::ComponentRegistry& r);

}  // namespace sa::leader_sim
