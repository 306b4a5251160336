#include "sa/common/paths.hpp"

#include <cstdlib>

namespace sa {

std::string project_path(const std::string& relative) {
  const char* env = std::getenv("SA_SOURCE_DIR");
  const std::string root = env && *env ? env : SA_PROJECT_SOURCE_DIR;
  return root + "/" + relative;
}

}  // namespace sa
