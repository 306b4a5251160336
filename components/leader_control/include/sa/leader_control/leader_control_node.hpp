#pragma once
// leader_control component: binds LeaderController to DDS (1 kHz).
//
// Reads:  sa/leader/robot_state (robot interface), sa/follower/feedback_torque
// Writes: sa/leader/torque_command (robot interface), sa/leader/joint_state (the
//         follower's setpoint, with TDPA input energy), sa/leader/ee_pose,
//         sa/leader/tdpa, sa/event (feedback_lost, feedback_resumed)
#include "sa/runtime/registry.hpp"

namespace sa::leader_control {

void register_components(runtime::ComponentRegistry& r);

}  // namespace sa::leader_control
