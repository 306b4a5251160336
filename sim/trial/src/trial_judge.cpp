#include "sa/trial/trial_judge.hpp"

#include <algorithm>

namespace sa::trial {

const char* to_string(Outcome o) {
  switch (o) {
    case Outcome::running: return "running";
    case Outcome::success: return "success";
    case Outcome::timeout: return "timeout";
    case Outcome::safety_stop: return "safety_stop";
    case Outcome::contact_force: return "contact_force";
    case Outcome::joint_velocity: return "joint_velocity";
  }
  return "?";
}

bool TrialJudge::update(double t, double depth, double contact_force, bool first_contact, bool safety_stop,
                        bool joint_velocity_exceeded, double dt) noexcept {
  if (s_.outcome != Outcome::running) return false;
  s_.t = t;
  s_.final_depth = depth;
  s_.max_depth = std::max(s_.max_depth, depth);
  s_.max_contact_force = std::max(s_.max_contact_force, contact_force);
  if (first_contact && s_.t_first_contact < 0) s_.t_first_contact = t;
  over_force_s_ = contact_force > l_.contact_force_limit_n ? over_force_s_ + dt : 0.0;

  Outcome o = Outcome::running;
  if (depth >= l_.success_depth) {
    o = Outcome::success;
  } else if (safety_stop) {
    o = Outcome::safety_stop;
  } else if (over_force_s_ >= l_.force_hold_s) {
    o = Outcome::contact_force;
  } else if (joint_velocity_exceeded) {
    o = Outcome::joint_velocity;
  } else if (t >= l_.time_limit_s) {
    o = Outcome::timeout;
  }
  if (o == Outcome::running) return false;
  s_.outcome = o;
  s_.t_end = t;
  // A success without a reported first contact near the hole (a clean drop-in) counts
  // its whole time as insertion from the moment it was inserted.
  if (o == Outcome::success && s_.t_first_contact < 0) s_.t_first_contact = t;
  return true;
}

double TrialJudge::t_insert() const {
  if (s_.outcome != Outcome::success) return -1.0;
  return s_.t_end - s_.t_first_contact;
}

double TrialJudge::t_entire() const {
  if (s_.outcome == Outcome::running) return -1.0;
  return s_.outcome == Outcome::success ? s_.t_end : l_.time_limit_s;
}

}  // namespace sa::trial
