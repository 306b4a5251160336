#pragma once
// The outcome of one trial (SPEC §4, §5), DDS-free. Success when the insertion depth
// reaches the success depth within the time limit. Failures, one reason each:
//   safety_stop    a safety violation ended it: the follower's safety stop, the contact
//                  force above the limit for longer than an impact, or a joint faster than
//                  its limit (safety_cause says which)
//   never_entered  the time limit, and the peg was never in the bore (past both chamfers)
//   jammed         the time limit, in the bore, and jammed or wedged (state understanding)
//                  for at least jam_min_s up to the end
//   too_slow       the time limit, the peg entered the bore, and it is not jammed Stage times: t_move from the start to the
// first contact near the hole (reported by state understanding), t_insert from there
// to success. Alongside, what a reviewer asks of a failed trial: did the peg ever enter
// the bore, how often did it jam, how long was the skill on (and on outside the bore).
#include <map>
#include <string>

namespace sa::trial {

struct TrialLimits {
  double time_limit_s = 60.0;
  double success_depth = 0.025;      // m (from the task)
  double contact_force_limit_n = 80.0;  // N, the follower's force_limit_n default (deployments pass one value to both)
  double force_hold_s = 0.05;        // above the limit this long counts (impacts do not)
  double eta_active = 0.05;          // the skill counts as on above this autonomy level
  double jam_min_s = 0.1;            // a jam episode: jammed at least this long
};

// One tick of evaluation data: ground truth from the simulator, the rest as the system
// published it (the safety stop event, state understanding's phase, the allocator's eta).
struct TrialSample {
  double t = 0.0;                    // s since start
  double depth = 0.0;                // m, ground truth
  double contact_force = 0.0;        // N, ground truth
  double penetration = 0.0;          // m, deepest contact this tick, ground truth
  bool in_bore = false;              // ground truth: the peg's section past both chamfers
  bool first_contact = false;        // state understanding: first contact near the hole
  bool jammed = false;               // state understanding: jammed or wedged
  double eta = 0.0;                  // autonomy level
  bool safety_stop = false;
  bool joint_velocity_exceeded = false;
};

enum class Outcome { running, success, never_entered, jammed, too_slow, safety_stop };
const char* to_string(Outcome o);
// What made a safety stop: the follower's stop, the held contact force, a joint's speed.
enum class SafetyCause { none, follower_stop, contact_force, joint_velocity };
const char* to_string(SafetyCause c);

struct TrialState {
  Outcome outcome = Outcome::running;
  SafetyCause safety_cause = SafetyCause::none;
  double t = 0.0;                    // s since start
  double t_first_contact = -1.0;     // s, < 0 until seen
  double t_end = -1.0;
  double max_contact_force = 0.0;    // N, ground truth
  double max_depth = 0.0;            // m
  double final_depth = 0.0;          // m
  double max_penetration = 0.0;      // m, ground truth
  bool entered_bore = false;         // in_bore at any tick
  int jam_count = 0;                 // jam episodes (TrialLimits::jam_min_s)
  double eta_active_s = 0.0;         // s with eta above TrialLimits::eta_active
  double eta_active_outside_bore_s = 0.0;  // ... of them with the peg not in the bore
};

class TrialJudge {
 public:
  explicit TrialJudge(TrialLimits l) : l_(l) {}
  // One tick of evaluation data. Returns true when the trial has just ended.
  bool update(const TrialSample& x, double dt) noexcept;
  const TrialState& state() const { return s_; }
  const TrialLimits& limits() const { return l_; }
  double t_move() const { return s_.t_first_contact; }
  double t_insert() const;
  double t_entire() const;  // failed trials count as the time limit

 private:
  TrialLimits l_;
  TrialState s_;
  double over_force_s_ = 0.0;
  double jammed_s_ = 0.0;            // current jammed stretch
};

// The trial's result as one JSON object (what `sa trial --json` prints and the study
// reads): success, failure_reason, t_move_s, t_insert_s (null before they happen),
// t_entire_s, max_contact_force_n, final_depth_mm, sim_time_s, wall_time_s, entered_bore,
// jam_count, eta_active_s, eta_active_outside_bore_s, max_penetration_mm, safety_cause,
// then every non-empty label (task, method, ...) as a string, escaped by the JSON library.
std::string result_json(const TrialJudge& judge, double wall_time_s, const std::map<std::string, std::string>& labels);

}  // namespace sa::trial
