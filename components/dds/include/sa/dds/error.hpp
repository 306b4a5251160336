#pragma once
#include <string>
#include <string_view>

#include <dds/dds.h>

#include "sa/common/error.hpp"

namespace sa::dds {

// A failed Cyclone DDS call, naming the operation, the entity and dds_strretcode.
class DdsError : public sa::RuntimeError {
 public:
  DdsError(std::string_view what, dds_return_t rc);
  dds_return_t code() const { return rc_; }

 private:
  dds_return_t rc_;
};

// Throws DdsError when rc < 0; returns rc otherwise. For set-up paths only.
inline dds_return_t check(dds_return_t rc, std::string_view what) {
  if (rc < 0) throw DdsError(what, rc);
  return rc;
}

}  // namespace sa::dds
