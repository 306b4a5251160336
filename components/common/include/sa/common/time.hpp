#pragma once
// Time sources. Stamps on topics use the deployment clock: CLOCK_REALTIME on wall
// time (comparable across synchronised hosts) or the lockstep executor's simulated
// time. Periodic scheduling uses CLOCK_MONOTONIC.
#include <atomic>
#include <cstdint>

namespace sa {

inline constexpr int64_t kNsPerSec = 1'000'000'000;
inline constexpr int64_t kNsPerMs = 1'000'000;

int64_t wall_now_ns() noexcept;       // CLOCK_REALTIME
int64_t monotonic_now_ns() noexcept;  // CLOCK_MONOTONIC

inline double ns_to_s(int64_t ns) { return static_cast<double>(ns) * 1e-9; }
inline int64_t s_to_ns(double s) { return static_cast<int64_t>(s * 1e9 + (s >= 0 ? 0.5 : -0.5)); }

// The deployment clock as seen by components.
class Clock {
 public:
  virtual ~Clock() = default;
  virtual int64_t now_ns() const noexcept = 0;
  virtual bool simulated() const noexcept = 0;
};

class WallClock final : public Clock {
 public:
  int64_t now_ns() const noexcept override { return wall_now_ns(); }
  bool simulated() const noexcept override { return false; }
};

// Simulated time, advanced only by its owner (the lockstep executor).
class SimClock final : public Clock {
 public:
  int64_t now_ns() const noexcept override { return now_.load(std::memory_order_acquire); }
  bool simulated() const noexcept override { return true; }
  void set(int64_t t_ns) noexcept { now_.store(t_ns, std::memory_order_release); }

 private:
  std::atomic<int64_t> now_{0};
};

}  // namespace sa
