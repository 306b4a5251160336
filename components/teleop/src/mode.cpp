#include "sa/teleop/mode.hpp"

#include "sa/common/error.hpp"

namespace sa::teleop {

std::string_view to_string(Mode m) {
  switch (m) {
    case Mode::unilateral: return "unilateral";
    case Mode::bilateral: return "bilateral";
    case Mode::shared: return "shared";
  }
  return "?";
}

Mode mode_from_string(std::string_view s) {
  if (s == "unilateral") return Mode::unilateral;
  if (s == "bilateral") return Mode::bilateral;
  if (s == "shared") return Mode::shared;
  throw ConfigError("mode '" + std::string(s) + "' must be one of: unilateral, bilateral, shared");
}

}  // namespace sa::teleop
