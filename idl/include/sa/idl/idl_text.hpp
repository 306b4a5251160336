#pragma once
#include <string_view>

namespace sa::idl {
// The text of idl/sa_msgs.idl, self-contained (no preprocessor lines), as embedded
// in recordings for schema encoding `omgidl`.
std::string_view idl_text();
}  // namespace sa::idl
