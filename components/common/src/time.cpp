#include "sa/common/time.hpp"

#include <ctime>

namespace sa {
namespace {
int64_t read(clockid_t id) noexcept {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<int64_t>(ts.tv_sec) * kNsPerSec + ts.tv_nsec;
}
}  // namespace

int64_t wall_now_ns() noexcept { return read(CLOCK_REALTIME); }
int64_t monotonic_now_ns() noexcept { return read(CLOCK_MONOTONIC); }

}  // namespace sa
