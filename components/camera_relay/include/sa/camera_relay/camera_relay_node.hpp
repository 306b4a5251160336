#pragma once
// Camera components (see components/camera_relay/README.md for topics and parameters).
//
// camera_relay (follower host, 30 Hz): captures frames from each configured camera (sim
//   renderer, V4L2 device or image files), encodes them (JPEG or raw) and publishes
//     sa/camera/<name>/image       foxglove::CompressedImage   stream QoS
//     sa/camera/<name>/frame_info  sa::msg::CameraFrameInfo    stream QoS
//     sa/camera/<name>/info        sa::msg::CameraInfo         state QoS (once, and on change)
//   Reads sa/follower/joint_state and sa/task for the sim scene. On the real-time executor
//   each camera captures, encodes and publishes on its own worker thread (SCHED_OTHER), so
//   the executor thread only hands over the scene state and never waits for a render or for
//   DDS; on the lockstep executor everything runs inline in step() (deterministic).
//
// camera_monitor (receiving host): subscribes to the cameras' image and frame-info topics
//   and reports received, late and missed frames, frame rate and capture-to-receive
//   latency in its status.
#include "sa/runtime/registry.hpp"

namespace sa::camera_relay {

void register_components(runtime::ComponentRegistry& r);

}  // namespace sa::camera_relay
