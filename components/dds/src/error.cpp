#include "sa/dds/error.hpp"

namespace sa::dds {

DdsError::DdsError(std::string_view what, dds_return_t rc)
    : sa::RuntimeError(std::string(what) + ": " + dds_strretcode(rc) + " (" + std::to_string(rc) + ")"), rc_(rc) {}

}  // namespace sa::dds
