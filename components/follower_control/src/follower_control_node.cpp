#include "sa/follower_control/follower_control_node.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "sa/common/time.hpp"
#include "sa/dds/conversions.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/follower_control/follower_controller.hpp"
#include "sa/robot_interface/robot_interface.hpp"
#include "sa/runtime/node_io.hpp"
#include "sa/task/task.hpp"
#include "sa/teleop/params.hpp"

namespace sa::follower_control {
namespace {

using robot_interface::ArmState;

class FollowerControlNode final : public runtime::Component {
 public:
  void configure(runtime::ComponentContext& ctx, Params& p) override {
    FollowerConfig c;
    c.mode = teleop::mode_from_string(p.get_string("mode", "bilateral", {"unilateral", "bilateral", "shared"}));
    c.k_q = p.get_vector<7>("k_q", c.k_q, 0.0);
    c.d_q = p.get_vector<7>("d_q", c.d_q, 0.0);
    c.lambda2 = p.get_vector<6>("lambda2", c.lambda2, 0.0, 1.0);
    c.feedback_scale = p.get("feedback_scale", c.feedback_scale, 0.0, 2.0);
    c.feedback_cutoff_hz = p.get("feedback_cutoff_hz", c.feedback_cutoff_hz, 0.0, 500.0);
    c.stale_timeout_s = 1e-3 * p.get("stale_timeout_ms", 1e3 * c.stale_timeout_s, 1.0, 10000.0);
    c.catch_up_speed = p.get("catch_up_speed", c.catch_up_speed, 1e-3, 2.0);
    c.force_limit_n = p.get("force_limit_n", c.force_limit_n, 1.0, 1000.0);
    c.safety_cutoff_hz = p.get("safety_cutoff_hz", c.safety_cutoff_hz, 0.0, 500.0);
    c.contact_push_limit_n = p.get("contact_push_limit_n", std::min(c.contact_push_limit_n, 0.5 * c.force_limit_n), 0.0,
                                   c.force_limit_n);
    c.contact_force_n = p.get("contact_force_n", c.contact_force_n, 0.1, 100.0);
    c.tdpa = teleop::read_tdpa(p, c.mode != teleop::Mode::unilateral);
    // input_bounds: {skill_max_force_n, skill_max_torque_nm, setpoint_speed_fraction, catch_up_accel,
    //                limit_margin_rad, velocity_stop_fraction, ee_speed_stop_m_s, stop_recovery_s}
    Params ib = p.sub("input_bounds");
    const double f_max = ib.get("skill_max_force_n", c.guard.skill_wrench_max[0], 0.0, 500.0);
    const double m_max = ib.get("skill_max_torque_nm", c.guard.skill_wrench_max[3], 0.0, 100.0);
    c.guard.skill_wrench_max << f_max, f_max, f_max, m_max, m_max, m_max;
    c.guard.setpoint_speed_fraction = ib.get("setpoint_speed_fraction", c.guard.setpoint_speed_fraction, 0.01, 1.0);
    c.guard.catch_up_accel = ib.get("catch_up_accel", c.guard.catch_up_accel, 0.1, 100.0);
    c.guard.limit_margin = ib.get("limit_margin_rad", c.guard.limit_margin, 0.0, 0.4);
    c.guard.velocity_stop_fraction = ib.get("velocity_stop_fraction", c.guard.velocity_stop_fraction, 0.05, 1.0);
    c.guard.ee_speed_stop = ib.get("ee_speed_stop_m_s", c.guard.ee_speed_stop, 0.01, 1.7);
    c.guard.stop_recovery_s = ib.get("stop_recovery_s", c.guard.stop_recovery_s, 0.0, 60.0);
    ib.finish();
    link_.configure(teleop::read_link_fault(p));
    link_.config().validate();
    const task::Task task = task::load_task(p.get_string("task", "C"));
    c.assembly_axis = -task.O_T_H.linear().col(2);  // into the hole
    const robot_model::Tool tool = task.peg_tool();
    model_ = std::make_unique<robot_model::RobotModel>(robot_model::panda_description());
    model_->set_tool(tool.F_T_EE);
    model_->set_payload(tool.payload);
    try {
      controller_ = std::make_unique<FollowerController>(*model_, c);
    } catch (const ConfigError& e) {
      throw ConfigError(p.source() + " (" + p.file() + "): " + e.what());
    }
    robot_ = robot_interface::make_robot_interface(ctx, p, robot_interface::Side::follower);
    leader_in_ = ctx.reader(dds::topics::leader_joint_state());
    eta_in_ = ctx.reader(dds::topics::autonomy_level());
    skill_in_ = ctx.reader(dds::topics::skill_wrench());
    joint_out_ = ctx.writer(dds::topics::follower_joint_state());
    pose_out_ = ctx.writer(dds::topics::follower_ee_pose());
    wrench_out_ = ctx.writer(dds::topics::follower_ee_wrench());
    feedback_out_ = ctx.writer(dds::topics::follower_feedback_torque());
    tdpa_out_ = ctx.writer(dds::topics::follower_tdpa());
    events_ = runtime::EventWriter(ctx);
    ctx.log().info("mode {}, task {}, TDPA {}, link fault {}", teleop::to_string(c.mode), task.name,
                   c.tdpa.enabled ? "on" : "off", link_.config().active() ? "on" : "off");
  }

  runtime::TickStage tick_stage() const override { return runtime::TickStage::control; }

  void step(const runtime::TickInfo& t) noexcept override {
    if (robot_->read_state(state_)) have_state_ = true;
    if (!have_state_) return;  // nothing to control yet
    FollowerInput in;
    in.dt = t.dt_s;
    in.q = state_.q;
    in.dq = state_.dq;
    in.f_ext = state_.F_ext_K;
    in.arm_braked = state_.brakes_engaged;
    sa_msg_JointState leader{};
    if (leader_in_.take_latest(leader) > 0) link_.push(leader, t.now_ns);
    if (link_.pop_due(t.now_ns, leader)) {
      in.leader_new = true;
      in.leader_sample_dt = last_leader_stamp_ns_ != 0 ? 1e-9 * static_cast<double>(leader.header.stamp_ns - last_leader_stamp_ns_) : 0.0;
      last_leader_stamp_ns_ = leader.header.stamp_ns;
      in.q_leader = Eigen::Map<const Vector7>(leader.q);
      in.dq_leader = Eigen::Map<const Vector7>(leader.dq);
      in.leader_E_in = Eigen::Map<const Vector7>(leader.tdpa_E_in);
    }
    sa_msg_AutonomyLevel eta{};
    if (eta_in_.take_latest(eta) > 0) {
      eta_ = eta.eta;
      eta_ns_ = t.now_ns;
    }
    sa_msg_Wrench ff{};
    if (skill_in_.take_latest(ff) > 0) {
      f_ff_ = dds::from_wrench(ff);
      f_ff_ns_ = t.now_ns;
    }
    // Like the leader's setpoint, the skill's inputs go stale: a publisher that stops (or an
    // attacker's last sample) must not stay applied. Both are published every tick.
    const int64_t stale_ns = static_cast<int64_t>(1e9 * controller_->config().stale_timeout_s);
    if (t.now_ns - eta_ns_ > stale_ns) eta_ = 0.0;
    if (t.now_ns - f_ff_ns_ > stale_ns) f_ff_.setZero();
    in.eta = eta_;
    in.f_ff = f_ff_;
    const FollowerState before = controller_->state();
    controller_->step(in, out_);
    robot_->command_torques(out_.tau, t.now_ns);
    if (out_.state == FollowerState::tracking) {
      track_err_max_ = std::max(track_err_max_, (out_.q_d - state_.q).cwiseAbs().maxCoeff());
    }
    publish(t.now_ns);
    report_transition(before, t.now_ns);
  }

  void report(runtime::StatusReport& r) const noexcept override {
    r.counter("rejected_inputs", static_cast<int64_t>(controller_->rejected_inputs()));
    r.counter("stale_events", static_cast<int64_t>(controller_->stale_events()));
    r.counter("saturations", static_cast<int64_t>(controller_->saturations()));
    r.counter("rejected_states", static_cast<int64_t>(robot_->rejected_states()));
    r.counter("link_dropped", static_cast<int64_t>(link_.dropped()));
    // Largest |q_d - q| over the joints while tracking, since the start.
    r.counter("track_err_max_mrad", static_cast<int64_t>(std::lround(1e3 * track_err_max_)));
    const GuardCounts& g = controller_->guard_counts();
    r.counter("setpoint_limited", static_cast<int64_t>(g.setpoint_limited));
    r.counter("setpoint_clamped", static_cast<int64_t>(g.setpoint_clamped));
    r.counter("skill_wrench_capped", static_cast<int64_t>(g.wrench_clipped));
    r.counter("skill_wrench_rejected", static_cast<int64_t>(g.wrench_rejected));
    r.counter("eta_clamped", static_cast<int64_t>(g.eta_clamped));
    r.counter("velocity_stops", static_cast<int64_t>(g.velocity_stops));
    r.counter("ee_speed_stops", static_cast<int64_t>(g.ee_speed_stops));
    // Ticks in contact whose setpoint lead the contact push bound cut back (a jam's stored energy).
    r.counter("contact_lead_bounded", static_cast<int64_t>(controller_->lead_bounds()));
    // The status line: the state, the worst tracking error, and what the input bounds had to do.
    char d[128];
    const uint64_t stops = g.velocity_stops + g.ee_speed_stops;
    const uint64_t bounded = g.total() - stops + controller_->rejected_inputs();
    int n = std::snprintf(d, sizeof(d), "%s err<=%.1fmrad", to_string(controller_->state()), 1e3 * track_err_max_);
    if ((bounded > 0 || stops > 0) && n > 0 && static_cast<size_t>(n) < sizeof(d)) {
      std::snprintf(d + n, sizeof(d) - static_cast<size_t>(n), "; bounded %llu, stops %llu (last %s)",
                    static_cast<unsigned long long>(bounded), static_cast<unsigned long long>(stops), last_bound_);
    }
    r.detail(d);
  }

 private:
  void publish(int64_t now) noexcept {
    sa_msg_JointState js = dds::to_joint_state(state_.q, state_.dq, state_.tau_ext);
    joint_out_.publish(js, now);

    sa_msg_EePose pose = dds::to_ee_pose(out_.O_T_EE, out_.ee_velocity_O);
    Eigen::Map<Eigen::Matrix<double, 2, 2, Eigen::RowMajor>>(pose.tip_rot_stiffness) = out_.tip_rot_stiffness;
    pose_out_.publish(pose, now);

    sa_msg_Wrench w = dds::to_wrench(state_.F_ext_K);
    wrench_out_.publish(w, now);

    sa_msg_FeedbackTorque fb{};
    Eigen::Map<Vector7>(fb.tau) = out_.tau_feedback;
    Eigen::Map<Vector7>(fb.tdpa_E_in) = controller_->passivity().state().E_in;
    feedback_out_.publish(fb, now);

    const auto& s = controller_->passivity().state();
    sa_msg_PassivityState ps =
        dds::to_passivity_state(s.W, s.correction, s.dissipated, controller_->config().tdpa.enabled);
    tdpa_out_.publish(ps, now);
  }

  void report_transition(FollowerState before, int64_t now) noexcept {
    const FollowerState after = controller_->state();
    if (out_.safety_stop_now) {
      char detail[128];
      std::snprintf(detail, sizeof(detail), "reason=contact_force force_n=%.1f limit_n=%.1f",
                    state_.F_ext_K.head<3>().norm(), controller_->config().force_limit_n);
      events_.publish("safety_stop", detail, state_.F_ext_K.head<3>().norm(), now);
    } else if (after == FollowerState::holding && before != FollowerState::holding &&
               before != FollowerState::reflex_stop) {
      events_.publish("stale_input", "topic=sa/leader/joint_state action=hold", 0.0, now);
    } else if (after == FollowerState::catching_up && before == FollowerState::holding) {
      events_.publish("input_resumed", "topic=sa/leader/joint_state action=catch_up", 0.0, now);
    } else if (after == FollowerState::braked && before != FollowerState::braked && before != FollowerState::waiting) {
      // Brakes closed under control: the arm stopped receiving our commands.
      events_.publish("arm_braked", "topic=sa/follower/robot_state action=follow_measured_position", 0.0, now);
    }
    if (out_.input_rejected) {
      last_bound_ = "leader_rejected";
      // Warn once a second at most, then count (status counter rejected_inputs).
      rate_limited_event(kRejected, "input_rejected", "topic=sa/leader/joint_state reason=nan_or_out_of_limits", 0.0,
                         now);
    }
    report_bounds(now);
  }

  // One event per kind and second at most: a hostile stream must not flood sa/event.
  enum BoundKind { kRejected, kSetpoint, kClamp, kWrench, kWrenchNan, kEta, kStop, kKinds };

  void report_bounds(int64_t now) noexcept {
    const GuardReport& g = out_.guard;
    char d[200];
    if (g.velocity_stop || g.ee_speed_stop) {
      last_bound_ = g.velocity_stop ? "joint_velocity" : "ee_speed";
      if (g.velocity_stop) {
        std::snprintf(d, sizeof(d), "reason=joint_velocity joint=%d dq=%.3f limit=%.3f action=hold", g.joint + 1,
                      g.value, g.limit);
      } else {
        std::snprintf(d, sizeof(d), "reason=ee_speed speed_m_s=%.3f limit=%.3f action=hold", g.value, g.limit);
      }
      rate_limited_event(kStop, "reflex_stop", d, g.value, now);
    }
    if (g.setpoint_limited) {
      last_bound_ = "setpoint_rate";
      std::snprintf(d, sizeof(d), "topic=sa/leader/joint_state reason=step_beyond_speed joint=%d speed=%.2f limit=%.2f "
                    "action=catch_up", g.joint + 1, g.value, g.limit);
      rate_limited_event(kSetpoint, "input_bounded", d, g.value, now);
    }
    if (g.setpoint_clamped) {
      last_bound_ = "setpoint_limit";
      std::snprintf(d, sizeof(d), "topic=sa/leader/joint_state reason=beyond_joint_limit joint=%d q=%.4f limit=%.4f "
                    "action=clamp", g.joint + 1, g.value, g.limit);
      rate_limited_event(kClamp, "input_bounded", d, g.value, now);
    }
    if (g.wrench_clipped) {
      last_bound_ = "skill_wrench";
      std::snprintf(d, sizeof(d), "topic=sa/skill/wrench reason=above_declared_range value=%.4g limit=%.4g action=cap",
                    g.value, g.limit);
      rate_limited_event(kWrench, "input_bounded", d, g.value, now);
    }
    if (g.wrench_rejected) {
      last_bound_ = "skill_wrench_nan";
      rate_limited_event(kWrenchNan, "input_bounded", "topic=sa/skill/wrench reason=not_finite action=zero", 0.0, now);
    }
    if (g.eta_clamped) {
      last_bound_ = "eta";
      rate_limited_event(kEta, "input_bounded", "topic=sa/shared/autonomy reason=outside_0_1 action=clamp", 0.0, now);
    }
  }

  void rate_limited_event(BoundKind k, const char* kind, const char* detail, double value, int64_t now) noexcept {
    if (event_sent_[k] && now - last_event_ns_[k] < kNsPerSec) return;
    event_sent_[k] = true;
    last_event_ns_[k] = now;
    events_.publish(kind, detail, value, now);
  }

  std::unique_ptr<robot_model::RobotModel> model_;
  std::unique_ptr<FollowerController> controller_;
  std::unique_ptr<robot_interface::RobotInterface> robot_;
  teleop::DelayLine<sa_msg_JointState> link_;
  dds::Reader<sa_msg_JointState> leader_in_;
  dds::Reader<sa_msg_AutonomyLevel> eta_in_;
  dds::Reader<sa_msg_Wrench> skill_in_;
  dds::Writer<sa_msg_JointState> joint_out_;
  dds::Writer<sa_msg_EePose> pose_out_;
  dds::Writer<sa_msg_Wrench> wrench_out_;
  dds::Writer<sa_msg_FeedbackTorque> feedback_out_;
  dds::Writer<sa_msg_PassivityState> tdpa_out_;
  runtime::EventWriter events_;
  ArmState state_;
  bool have_state_ = false;
  double eta_ = 0.0;
  Vector6 f_ff_ = Vector6::Zero();
  FollowerOutput out_;
  double track_err_max_ = 0.0;
  int64_t eta_ns_ = 0, f_ff_ns_ = 0;
  int64_t last_leader_stamp_ns_ = 0;
  int64_t last_event_ns_[kKinds] = {};
  bool event_sent_[kKinds] = {};
  const char* last_bound_ = "";
};

}  // namespace

void register_components(runtime::ComponentRegistry& r) {
  r.add({"follower_control", "follower arm controller: joint impedance tracking, skill wrench, feedback, safety",
         [] { return std::make_unique<FollowerControlNode>(); }});
}

}  // namespace sa::follower_control
