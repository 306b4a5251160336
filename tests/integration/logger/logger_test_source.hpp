#pragma once
// Test support for the logger's integration tests.
//
// `logger_test_source`: publishes a known signal on the topics the exporter reads, every
// tick, with values that are closed-form functions of the tick k = stamp_ns / 1 ms (see
// expected_* below, which the checks use; tests/integration/logger/check_h5.py has the
// same formulas), plus camera images and scheduled events and commands:
//
//   params:
//     topics: [follower_joint_state, follower_ee_pose, ...]   registry ids (default: all below)
//     skip: {follower_ee_wrench: 10}       do not publish that stream on ticks k % N == N - 1
//     pause: {follower_joint_state: [1.8, 2.0]}  no samples with t in [a, b) s
//     cameras: [left]   image_bytes: 64   camera_fps: 30
//     events:   [{t: 1.1, kind: trial_start, detail: "task=C", source: trial_monitor}]
//     commands: [{t: 0.2, args: "start operator=alice", target: logger}]
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "sa/runtime/registry.hpp"

namespace sa::logger_test {

void register_source(runtime::ComponentRegistry& r);

inline int64_t tick_of(int64_t stamp_ns) { return stamp_ns / 1'000'000; }

inline std::array<double, 21> expected_follower(int64_t k) {
  std::array<double, 21> v{};
  for (int j = 0; j < 7; ++j) {
    v[j] = std::sin(0.001 * static_cast<double>(k) + j);
    v[7 + j] = std::cos(0.001 * static_cast<double>(k) + j);
    v[14 + j] = 0.01 * static_cast<double>(k) - j;
  }
  return v;
}
inline std::array<double, 14> expected_leader(int64_t k) {
  std::array<double, 14> v{};
  for (int j = 0; j < 7; ++j) {
    v[j] = std::sin(0.001 * static_cast<double>(k) + j) + 0.01;
    v[7 + j] = 2.0 * std::cos(0.002 * static_cast<double>(k) + j);
  }
  return v;
}
// position[3], quaternion xyzw[4], velocity[6]
inline std::array<double, 13> expected_pose(int64_t k) {
  const double a = 1e-4 * static_cast<double>(k);
  return {0.1 + 1e-6 * static_cast<double>(k), 0.2, 0.3 - 1e-6 * static_cast<double>(k), 0.0, 0.0, std::sin(a / 2),
          std::cos(a / 2), 0.0, 0.1, 0.2, 0.3, 0.4, 0.5};
}
inline std::array<double, 6> expected_wrench(int64_t k) {
  return {1e-3 * static_cast<double>(k), 2.0, 3.0, 0.1, 0.2, -1e-3 * static_cast<double>(k)};
}
inline std::array<double, 6> expected_fff(int64_t k) {
  return {0.0, 0.0, -0.001 * static_cast<double>(k), std::sin(0.01 * static_cast<double>(k)),
          std::cos(0.01 * static_cast<double>(k)), 0.0};
}
inline double expected_eta(int64_t k) { return static_cast<double>(k % 1000) / 1000.0; }
inline const char* expected_skill(int64_t k) { return k % 2000 < 1000 ? "wiggle" : "none"; }
inline int expected_phase(int64_t k) { return static_cast<int>((k / 500) % 6); }
// lateral, axial, depth
inline std::array<double, 3> expected_contact(int64_t k) {
  return {0.5 * expected_phase(k), 1.0 + 1e-3 * static_cast<double>(k), -1e-5 * static_cast<double>(k)};
}
inline uint8_t expected_pixel(int64_t k, size_t i) { return static_cast<uint8_t>((k + static_cast<int64_t>(i) * 7) & 0xff); }

}  // namespace sa::logger_test
