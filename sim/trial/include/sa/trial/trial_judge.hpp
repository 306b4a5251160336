#pragma once
// The outcome of one trial (SPEC §4, §5), DDS-free. Success when the insertion depth
// reaches the success depth within the time limit; failure on timeout or a safety
// violation (follower safety stop, contact force above the limit for longer than an
// impact, joint velocity above its limit). Stage times: t_move from the start to the
// first contact near the hole (reported by state understanding), t_insert from there
// to success.
#include <string>

namespace sa::trial {

struct TrialLimits {
  double time_limit_s = 60.0;
  double success_depth = 0.025;      // m (from the task)
  double contact_force_limit_n = 100.0;
  double force_hold_s = 0.05;        // above the limit this long counts (impacts do not)
};

enum class Outcome { running, success, timeout, safety_stop, contact_force, joint_velocity };
const char* to_string(Outcome o);

struct TrialState {
  Outcome outcome = Outcome::running;
  double t = 0.0;                    // s since start
  double t_first_contact = -1.0;     // s, < 0 until seen
  double t_end = -1.0;
  double max_contact_force = 0.0;    // N, ground truth
  double max_depth = 0.0;            // m
  double final_depth = 0.0;          // m
};

class TrialJudge {
 public:
  explicit TrialJudge(TrialLimits l) : l_(l) {}
  // One tick of evaluation data. Returns true when the trial has just ended.
  bool update(double t, double depth, double contact_force, bool first_contact, bool safety_stop,
              bool joint_velocity_exceeded, double dt) noexcept;
  const TrialState& state() const { return s_; }
  const TrialLimits& limits() const { return l_; }
  double t_move() const { return s_.t_first_contact; }
  double t_insert() const;
  double t_entire() const;  // failed trials count as the time limit

 private:
  TrialLimits l_;
  TrialState s_;
  double over_force_s_ = 0.0;
};

}  // namespace sa::trial
