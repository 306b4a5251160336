#pragma once
// Two small components for runtime tests: `test_chirp` publishes a seeded signal on
// sa/leader/joint_state and integrates what comes back on sa/follower/joint_state;
// `test_echo` answers each sample with a filtered, seeded-noise echo. Their output
// depends on ordering and on every sample arriving, which makes them good probes
// for lockstep determinism and lifecycle tests.
#include <string>
#include <vector>

#include "sa/runtime/component.hpp"

namespace sa::test {

// Lifecycle calls seen by test components, in order (process-wide, for assertions).
std::vector<std::string>& lifecycle_log();

void register_test_components();

}  // namespace sa::test
