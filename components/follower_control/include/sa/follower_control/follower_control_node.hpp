#pragma once
// follower_control component: binds FollowerController to DDS (1 kHz).
//
// Reads:  sa/follower/robot_state (via the robot interface), sa/leader/joint_state,
//         sa/shared/autonomy (eta), sa/skill/wrench (f_ff, EE frame)
// Writes: sa/follower/torque_command (robot interface), sa/follower/joint_state,
//         sa/follower/ee_pose, sa/follower/ee_wrench, sa/follower/feedback_torque,
//         sa/follower/tdpa, sa/event (stale_input, resumed, input_rejected, safety_stop)
// Parameters: see components/follower_control/README.md.
#include "sa/runtime/registry.hpp"

namespace sa::follower_control {

void register_components(runtime::ComponentRegistry& r);

}  // namespace sa::follower_control
