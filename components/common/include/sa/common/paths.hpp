#pragma once
#include <string>

namespace sa {

// A file of the source tree (deployment/, sim/tasks/, tools/...): $SA_SOURCE_DIR/<rel> if
// SA_SOURCE_DIR is set, else the source directory this binary was built from.
std::string project_path(const std::string& relative);

}  // namespace sa
