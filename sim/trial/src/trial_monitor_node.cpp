#include "sa/trial/trial_monitor_node.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>

#include "sa/common/key_values.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/robot_model/robot_description.hpp"
#include "sa/trial/trial_judge.hpp"

namespace sa::trial {
namespace {

const char* phase_name(sa_msg_ContactPhase p) {
  switch (p) {
    case sa_msg_PHASE_FREE: return "free";
    case sa_msg_PHASE_SURFACE: return "surface";
    case sa_msg_PHASE_RIM: return "rim";
    case sa_msg_PHASE_INSERTING: return "inserting";
    case sa_msg_PHASE_JAMMED: return "jammed";
    case sa_msg_PHASE_INSERTED: return "inserted";
  }
  return "?";
}

class TrialMonitorNode final : public runtime::Component {
 public:
  void configure(runtime::ComponentContext& ctx, Params& p) override {
    ctx_ = &ctx;
    limits_.time_limit_s = p.get("time_limit_s", 60.0, 0.1, 3600.0);
    limits_.contact_force_limit_n = p.get("contact_force_limit_n", limits_.contact_force_limit_n, 1.0, 10000.0);
    result_file_ = p.get_string("result_file", "");
    live_ = p.get_bool("live", false);
    const std::string trace = p.get_string("trace_file", "");
    trace_period_ns_ = static_cast<int64_t>(1e6 * p.get("trace_period_ms", 10.0, 1.0, 1000.0));
    if (!trace.empty()) {
      trace_.open(trace);
      if (!trace_) throw ConfigError(p.where("trace_file") + ": cannot write '" + trace + "'");
      trace_ << "t,depth_mm,x_mm,y_mm,tilt_deg,contact_n,phase,lateral_n,axial_n,eta,activity,seen_x_mm,seen_y_mm,"
                "felt_z_n,dq_max,dq_joint,penetration_mm,in_bore,grasp_rotation_deg,grasp_slip_mm\n";
    }
    for (const char* k : {"task", "method", "operator", "participant", "seed"}) labels_[k] = p.get_string(k, "");
    shared_ = labels_["method"] == "shared";
    dq_max_ = robot_model::panda_description().limits.dq_max;
    truth_in_ = ctx.reader(dds::topics::ground_truth());
    contact_in_ = ctx.reader(dds::topics::contact_state());
    events_in_ = ctx.reader(dds::topics::event());
    follower_in_ = ctx.reader(dds::topics::follower_joint_state());
    task_in_ = ctx.reader(dds::topics::task());
    eta_in_ = ctx.reader(dds::topics::autonomy_level());
    if (trace_.is_open()) operator_in_ = ctx.reader(dds::topics::operator_state());
    events_out_ = ctx.writer(dds::topics::event());
    command_out_ = ctx.writer(dds::topics::command());
  }

  void activate() override {
    judge_ = std::make_unique<TrialJudge>(limits_);
    t0_ = -1;
    wall0_ = monotonic_now_ns();
    done_ = false;
  }

  void step(const runtime::TickInfo& tick) noexcept override {
    sa_msg_TaskDescription task{};
    if (task_in_.take_latest(task) > 0) {
      limits_.success_depth = task.success_depth;
      have_task_ = true;
    }
    sa_msg_GroundTruth g{};
    if (truth_in_.take_latest(g) > 0) {
      truth_ = g;
      have_truth_ = true;
    }
    sa_msg_ContactState c{};
    if (contact_in_.take_latest(c) > 0) contact_ = c;
    sa_msg_AutonomyLevel a{};
    if (eta_in_.take_latest(a) > 0) eta_ = a;
    bool safety = false;
    events_in_.take_each([&](const sa_msg_Event& e, const dds_sample_info_t&) {
      if (std::string_view(e.kind) == "safety_stop") safety = true;
    });
    sa_msg_JointState f{};
    bool overspeed = false;
    if (follower_in_.take_latest(f) > 0) {
      for (int j = 0; j < 7; ++j) overspeed = overspeed || std::abs(f.dq[j]) > dq_max_[j];
    }
    if (!have_truth_ || !have_task_ || done_) return;
    if (t0_ < 0) {
      t0_ = tick.now_ns;
      judge_ = std::make_unique<TrialJudge>(limits_);
      event("trial_start", "");
    }
    const double t = 1e-9 * static_cast<double>(tick.now_ns - t0_);
    const bool had_contact = judge_->t_move() >= 0;
    TrialSample x;
    x.t = t;
    x.depth = truth_.insertion_depth;
    x.contact_force = truth_.contact_force_norm;
    x.penetration = truth_.max_penetration;
    x.in_bore = truth_.in_bore;
    x.first_contact = contact_.first_contact;
    x.jammed = contact_.phase == sa_msg_PHASE_JAMMED || contact_.wedged;
    // The skill's share as the follower applies it: only shared autonomy applies eta (the
    // allocator runs, and publishes, in every method).
    x.eta = shared_ ? eta_.eta : 0.0;
    x.safety_stop = safety;
    x.joint_velocity_exceeded = overspeed;
    const bool ended = judge_->update(x, tick.dt_s);
    if (!had_contact && judge_->t_move() >= 0) event("first_contact", "");
    if (live_ && tick.now_ns >= next_live_ns_) {
      next_live_ns_ = tick.now_ns + 500'000'000;
      std::fprintf(stdout, "[trial] t=%5.1fs phase=%-9s depth=%6.2fmm lateral=%5.1fN eta=%.2f skill=%s\n", t,
                   phase_name(contact_.phase), 1e3 * truth_.insertion_depth, contact_.lateral_force, eta_.eta,
                   eta_.skill[0] ? eta_.skill : "-");
      std::fflush(stdout);
    }
    if (trace_.is_open()) {
      sa_msg_OperatorState os{};
      if (operator_in_.take_latest(os) > 0) op_ = os;
      double dqm = 0;
      int dqj = 0;
      for (int j = 0; j < 7; ++j) {
        if (std::abs(f.dq[j]) > dqm) {
          dqm = std::abs(f.dq[j]);
          dqj = j + 1;
        }
      }
      if (tick.now_ns >= next_trace_ns_) {
        next_trace_ns_ = tick.now_ns + trace_period_ns_;
        char line[512];
        std::snprintf(line, sizeof(line), "%.3f,%.4f,%.4f,%.4f,%.4f,%.3f,%s,%.3f,%.3f,%.3f,%s,%.3f,%.3f,%.3f,%.3f,%d,%.4f,%d,%.4f,%.4f\n", t,
                      1e3 * truth_.insertion_depth, 1e3 * truth_.peg_position_H[0], 1e3 * truth_.peg_position_H[1],
                      truth_.tilt * 57.29578, truth_.contact_force_norm, phase_name(contact_.phase),
                      contact_.lateral_force, contact_.axial_force, eta_.eta, op_.activity,
                      1e3 * op_.perceived_offset[0], 1e3 * op_.perceived_offset[1], op_.felt_force[2], dqm, dqj,
                      1e3 * truth_.max_penetration, truth_.in_bore ? 1 : 0, truth_.grasp_rotation * 57.29578,
                      1e3 * truth_.grasp_slip);
        trace_ << line;
      }
    }
    if (ended) finish(tick.now_ns);
  }

 private:
  void event(const char* kind, const std::string& extra) noexcept {
    sa_msg_Event e{};
    copy_string(e.kind, kind);
    KeyValues kv;
    for (const auto& [k, v] : labels_) {
      if (!v.empty()) kv[k] = v;
    }
    std::string detail = format_key_values(kv);
    if (!extra.empty()) detail += " " + extra;
    copy_string(e.detail, detail);
    e.value = judge_ ? judge_->state().t : 0.0;
    events_out_.publish(e, ctx_->clock().now_ns());
  }

  void finish(int64_t now) {
    done_ = true;
    const TrialState& s = judge_->state();
    const double wall = 1e-9 * static_cast<double>(monotonic_now_ns() - wall0_);
    const std::string out = result_json(*judge_, wall, labels_);
    if (!result_file_.empty()) {
      std::ofstream f(result_file_);
      f << out << "\n";
    }
    const std::string cause =
        s.safety_cause == SafetyCause::none ? "" : " safety_cause=" + std::string(to_string(s.safety_cause));
    event("trial_end",
          "outcome=" + std::string(to_string(s.outcome)) + " t_entire_s=" + std::to_string(judge_->t_entire()) + cause);
    ctx_->log().info("trial {}: {} after {:.2f} s (depth {:.2f} mm)", labels_["task"], to_string(s.outcome), s.t,
                     1e3 * s.final_depth);
    if (live_) std::fprintf(stdout, "[trial] result %s\n", out.c_str());
    // In real time the other processes stop through the launcher; in lockstep the executor stops here.
    sa_msg_Command cmd{};
    copy_string(cmd.target, "launcher");
    copy_string(cmd.verb, "shutdown");
    copy_string(cmd.args, runtime::shutdown_args("trial_end"));
    command_out_.publish(cmd, now);
    ctx_->request_stop("trial ended");
  }

  runtime::ComponentContext* ctx_ = nullptr;
  TrialLimits limits_;
  std::unique_ptr<TrialJudge> judge_;
  std::string result_file_;
  bool live_ = false, have_truth_ = false, have_task_ = false, done_ = false, shared_ = false;
  std::map<std::string, std::string> labels_;
  robot_model::Vector7 dq_max_;
  int64_t t0_ = -1, wall0_ = 0, next_live_ns_ = 0;
  sa_msg_GroundTruth truth_{};
  sa_msg_ContactState contact_{};
  sa_msg_AutonomyLevel eta_{};
  dds::Reader<sa_msg_GroundTruth> truth_in_;
  dds::Reader<sa_msg_ContactState> contact_in_;
  dds::Reader<sa_msg_Event> events_in_;
  dds::Reader<sa_msg_JointState> follower_in_;
  dds::Reader<sa_msg_TaskDescription> task_in_;
  dds::Reader<sa_msg_AutonomyLevel> eta_in_;
  dds::Reader<sa_msg_OperatorState> operator_in_;
  std::ofstream trace_;
  int64_t next_trace_ns_ = 0, trace_period_ns_ = 10'000'000;
  sa_msg_OperatorState op_{};
  dds::Writer<sa_msg_Event> events_out_;
  dds::Writer<sa_msg_Command> command_out_;
};

}  // namespace

void register_components(runtime::ComponentRegistry& r) {
  r.add({"trial_monitor", "judges a trial (success, timeout, safety) from evaluation data and ends the run",
         [] { return std::make_unique<TrialMonitorNode>(); }});
}

}  // namespace sa::trial
