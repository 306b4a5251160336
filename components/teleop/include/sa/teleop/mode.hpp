#pragma once
#include <string>
#include <string_view>

namespace sa::teleop {

// Teleoperation method (SPEC §1): same binaries and graph, chosen by parameter.
enum class Mode { unilateral, bilateral, shared };

std::string_view to_string(Mode m);
// Throws ConfigError naming the valid modes.
Mode mode_from_string(std::string_view s);

}  // namespace sa::teleop
