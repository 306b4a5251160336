#pragma once
// A torque-controlled arm's own reaction to a silent controller. The vendor's arm does not
// keep applying the last torque when its controller dies: after a few missed 1 kHz command
// cycles it stops with a communication reflex and closes its brakes. The simulators do the
// same, so a crashed or restarting controller process leaves the arm standing instead of
// falling under gravity. Pure tick counting; the simulator nodes hold the configuration.
#include <cstdint>

namespace sa::sim {

class Brakes {
 public:
  // timeout_ticks: consecutive ticks without a valid torque command before the brakes close.
  explicit Brakes(int64_t timeout_ticks) : timeout_ticks_(timeout_ticks < 1 ? 1 : timeout_ticks) {}

  // Once per tick. `commanded`: a valid torque command arrived this tick.
  // Returns true while the brakes hold the arm (before the first command, too).
  bool update(bool commanded) noexcept {
    if (commanded) {
      silent_ticks_ = 0;
      released_once_ = true;
      engaged_ = false;
      return false;
    }
    if (!released_once_) return true;
    if (!engaged_ && ++silent_ticks_ >= timeout_ticks_) {
      engaged_ = true;
      ++engagements_;
      just_engaged_ = true;
    }
    return engaged_;
  }
  // True exactly on the tick the brakes closed after a command timeout (capture the pose then).
  bool take_just_engaged() noexcept {
    const bool j = just_engaged_;
    just_engaged_ = false;
    return j;
  }
  bool ever_commanded() const noexcept { return released_once_; }
  bool engaged_by_timeout() const noexcept { return engaged_; }
  int64_t engagements() const noexcept { return engagements_; }

 private:
  int64_t timeout_ticks_;
  int64_t silent_ticks_ = 0;
  int64_t engagements_ = 0;
  bool released_once_ = false;
  bool engaged_ = false;
  bool just_engaged_ = false;
};

}  // namespace sa::sim
