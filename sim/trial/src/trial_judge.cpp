#include "sa/trial/trial_judge.hpp"

#include <algorithm>

#include <nlohmann/json.hpp>

namespace sa::trial {

const char* to_string(Outcome o) {
  switch (o) {
    case Outcome::running: return "running";
    case Outcome::success: return "success";
    case Outcome::never_entered: return "never_entered";
    case Outcome::jammed: return "jammed";
    case Outcome::too_slow: return "too_slow";
    case Outcome::safety_stop: return "safety_stop";
  }
  return "?";
}

const char* to_string(SafetyCause c) {
  switch (c) {
    case SafetyCause::none: return "none";
    case SafetyCause::follower_stop: return "follower_stop";
    case SafetyCause::contact_force: return "contact_force";
    case SafetyCause::joint_velocity: return "joint_velocity";
  }
  return "?";
}

bool TrialJudge::update(const TrialSample& x, double dt) noexcept {
  if (s_.outcome != Outcome::running) return false;
  s_.t = x.t;
  s_.final_depth = x.depth;
  s_.max_depth = std::max(s_.max_depth, x.depth);
  s_.max_contact_force = std::max(s_.max_contact_force, x.contact_force);
  s_.max_penetration = std::max(s_.max_penetration, x.penetration);
  s_.entered_bore = s_.entered_bore || x.in_bore;
  if (x.first_contact && s_.t_first_contact < 0) s_.t_first_contact = x.t;
  over_force_s_ = x.contact_force > l_.contact_force_limit_n ? over_force_s_ + dt : 0.0;
  if (x.jammed) {
    const bool counted = jammed_s_ >= l_.jam_min_s;
    jammed_s_ += dt;
    if (!counted && jammed_s_ >= l_.jam_min_s) ++s_.jam_count;
  } else {
    jammed_s_ = 0.0;
  }
  if (x.eta > l_.eta_active) {
    s_.eta_active_s += dt;
    if (!x.in_bore) s_.eta_active_outside_bore_s += dt;
  }

  Outcome o = Outcome::running;
  SafetyCause cause = SafetyCause::none;
  if (x.depth >= l_.success_depth) {
    o = Outcome::success;
  } else if (x.safety_stop) {
    cause = SafetyCause::follower_stop;
  } else if (over_force_s_ >= l_.force_hold_s) {
    cause = SafetyCause::contact_force;
  } else if (x.joint_velocity_exceeded) {
    cause = SafetyCause::joint_velocity;
  } else if (x.t >= l_.time_limit_s) {
    o = !s_.entered_bore ? Outcome::never_entered : jammed_s_ >= l_.jam_min_s ? Outcome::jammed : Outcome::too_slow;
  }
  if (cause != SafetyCause::none) o = Outcome::safety_stop;
  s_.safety_cause = cause;
  if (o == Outcome::running) return false;
  s_.outcome = o;
  s_.t_end = x.t;
  // A success without a reported first contact near the hole (a clean drop-in) counts
  // its whole time as insertion from the moment it was inserted.
  if (o == Outcome::success && s_.t_first_contact < 0) s_.t_first_contact = x.t;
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

std::string result_json(const TrialJudge& judge, double wall_time_s, const std::map<std::string, std::string>& labels) {
  const TrialState& s = judge.state();
  using Json = nlohmann::ordered_json;  // insertion order: the fields in the order a reader expects them
  auto time_or_null = [](double t) { return t < 0 ? Json() : Json(t); };
  Json j;
  j["success"] = s.outcome == Outcome::success;
  j["failure_reason"] = s.outcome == Outcome::success ? Json() : Json(to_string(s.outcome));
  j["t_move_s"] = time_or_null(judge.t_move());
  j["t_insert_s"] = time_or_null(judge.t_insert());
  j["t_entire_s"] = judge.t_entire();
  j["max_contact_force_n"] = s.max_contact_force;
  j["final_depth_mm"] = 1e3 * s.final_depth;
  j["sim_time_s"] = s.t;
  j["wall_time_s"] = wall_time_s;
  j["entered_bore"] = s.entered_bore;
  j["jam_count"] = s.jam_count;
  j["eta_active_s"] = s.eta_active_s;
  j["eta_active_outside_bore_s"] = s.eta_active_outside_bore_s;
  j["max_penetration_mm"] = 1e3 * s.max_penetration;
  j["safety_cause"] = s.safety_cause == SafetyCause::none ? Json() : Json(to_string(s.safety_cause));
  for (const auto& [k, v] : labels) {
    if (!v.empty()) j[k] = v;
  }
  // Invalid UTF-8 in a label (a task path's bytes) becomes U+FFFD instead of an exception.
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace sa::trial
