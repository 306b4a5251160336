#include "sa/leader_control/leader_control_node.hpp"

#include <fmt/format.h>

#include "sa/dds/conversions.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/leader_control/leader_controller.hpp"
#include "sa/robot_interface/robot_interface.hpp"
#include "sa/runtime/node_io.hpp"
#include "sa/task/task.hpp"
#include "sa/teleop/params.hpp"

namespace sa::leader_control {
namespace {

class LeaderControlNode final : public runtime::Component {
 public:
  void configure(runtime::ComponentContext& ctx, Params& p) override {
    LeaderConfig c;
    c.mode = teleop::mode_from_string(p.get_string("mode", "bilateral", {"unilateral", "bilateral", "shared"}));
    // The leader holds a virtual copy of the follower's tool so that both arms' EE frames
    // agree; the fixture's axis and, for a non-round peg, its yaw come from the task.
    const task::Task task = task::load_task(p.get_string("task", "C"));
    c.assembly_axis = p.get_vector<3>("assembly_axis", Eigen::Vector3d(-task.O_T_H.linear().col(2)));
    c.yaw_reference = task.O_T_H.linear().col(0);
    c.yaw_symmetry = p.get_bool("yaw_fixture", true) ? task.peg_profile().rotational_symmetry() : 0;
    c.k_yaw = p.get("k_yaw", c.k_yaw, 0.0, 1e3);
    c.d_yaw = p.get("d_yaw", c.d_yaw, 0.0, 1e2);
    // k_c (6 entries) was this gain before: its translational entries multiplied a position
    // error that is always zero. Refused with the fix rather than half-read.
    if (p.has("k_c")) {
      throw ConfigError(p.where("k_c") + ": " + p.source() +
                        ": k_c is replaced by k_rot: [rx, ry, rz] Nm/rad (the fixture has no position stiffness)");
    }
    c.k_rot = p.get_vector<3>("k_rot", c.k_rot, 0.0, 1e5);
    c.d_c = p.get_vector<6>("d_c", c.d_c, 0.0, 1e4);
    c.lambda1 = p.get_vector<6>("lambda1", c.lambda1, 0.0, 1.0);
    c.feedback_timeout_s = 1e-3 * p.get("feedback_timeout_ms", 1e3 * c.feedback_timeout_s, 1.0, 10000.0);
    c.tdpa = teleop::read_tdpa(p, c.mode != teleop::Mode::unilateral);
    c.wall_zone = p.get("joint_wall_zone_rad", c.wall_zone, 0.0, 0.9);
    c.wall_fraction = p.get("joint_wall_fraction", c.wall_fraction, 0.0, 1.0);
    link_.configure(teleop::read_link_fault(p));
    link_.config().validate();
    const robot_model::Tool tool = task.peg_tool();
    model_ = std::make_unique<robot_model::RobotModel>(robot_model::panda_description());
    model_->set_tool(tool.F_T_EE);
    model_->set_payload(p.get_bool("virtual_payload", false) ? tool.payload : robot_model::LinkInertia{});
    try {
      controller_ = std::make_unique<LeaderController>(*model_, c);
    } catch (const ConfigError& e) {
      throw ConfigError(p.source() + " (" + p.file() + "): " + e.what());
    }
    robot_ = robot_interface::make_robot_interface(ctx, p, robot_interface::Side::leader);
    feedback_in_ = ctx.reader(dds::topics::follower_feedback_torque());
    joint_out_ = ctx.writer(dds::topics::leader_joint_state());
    pose_out_ = ctx.writer(dds::topics::leader_ee_pose());
    tdpa_out_ = ctx.writer(dds::topics::leader_tdpa());
    events_ = runtime::EventWriter(ctx);
    ctx.log().info("mode {}, TDPA {}, fixture {}", teleop::to_string(c.mode), c.tdpa.enabled ? "on" : "off",
                   c.mode != teleop::Mode::shared ? "off"
                   : c.yaw_symmetry > 0       ? fmt::format("on (tilt, yaw to the nearest of {})", c.yaw_symmetry)
                                              : "on (tilt)");
  }

  runtime::TickStage tick_stage() const override { return runtime::TickStage::control; }

  void step(const runtime::TickInfo& t) noexcept override {
    if (robot_->read_state(state_)) have_state_ = true;
    if (!have_state_) return;
    LeaderInput in;
    in.dt = t.dt_s;
    in.q = state_.q;
    in.dq = state_.dq;
    sa_msg_FeedbackTorque fb{};
    if (feedback_in_.take_latest(fb) > 0) link_.push(fb, t.now_ns);
    if (link_.pop_due(t.now_ns, fb)) {
      in.feedback_new = true;
      in.tau_feedback = Eigen::Map<const Vector7>(fb.tau);
      in.follower_E_in = Eigen::Map<const Vector7>(fb.tdpa_E_in);
    }
    const bool was_fresh = out_.feedback_fresh;
    controller_->step(in, out_);
    robot_->command_torques(out_.tau, t.now_ns);

    const auto& s = controller_->passivity().state();
    sa_msg_JointState js = dds::to_joint_state(state_.q, state_.dq, state_.tau_ext);
    Eigen::Map<Vector7>(js.tdpa_E_in) = s.E_in;
    joint_out_.publish(js, t.now_ns);

    sa_msg_EePose pose = dds::to_ee_pose(out_.O_T_EE, out_.ee_velocity_O);
    pose_out_.publish(pose, t.now_ns);

    sa_msg_PassivityState ps =
        dds::to_passivity_state(s.W, s.correction, s.dissipated, controller_->config().tdpa.enabled);
    tdpa_out_.publish(ps, t.now_ns);

    if (was_fresh && !out_.feedback_fresh) {
      events_.publish("feedback_lost", "topic=sa/follower/feedback_torque action=zero", 0.0, t.now_ns);
    }
    if (!was_fresh && out_.feedback_fresh && seen_feedback_) {
      events_.publish("feedback_resumed", "topic=sa/follower/feedback_torque", 0.0, t.now_ns);
    }
    seen_feedback_ = seen_feedback_ || out_.feedback_fresh;
  }

  void report(runtime::StatusReport& r) const noexcept override {
    r.counter("feedback_losses", static_cast<int64_t>(controller_->feedback_losses()));
    r.counter("rejected_feedback", static_cast<int64_t>(controller_->rejected_feedback()));
    r.counter("link_dropped", static_cast<int64_t>(link_.dropped()));
    r.counter("joint_wall_entries", static_cast<int64_t>(controller_->wall_entries()));
    if (controller_->config().mode == teleop::Mode::unilateral) {
      r.detail("unilateral (no feedback)");
    } else {
      r.detail(out_.feedback_fresh ? "feedback ok" : (seen_feedback_ ? "FOLLOWER LOST: feedback zero" : "waiting for follower"));
    }
  }

 private:
  std::unique_ptr<robot_model::RobotModel> model_;
  std::unique_ptr<LeaderController> controller_;
  std::unique_ptr<robot_interface::RobotInterface> robot_;
  teleop::DelayLine<sa_msg_FeedbackTorque> link_;
  dds::Reader<sa_msg_FeedbackTorque> feedback_in_;
  dds::Writer<sa_msg_JointState> joint_out_;
  dds::Writer<sa_msg_EePose> pose_out_;
  dds::Writer<sa_msg_PassivityState> tdpa_out_;
  runtime::EventWriter events_;
  robot_interface::ArmState state_;
  bool have_state_ = false;
  bool seen_feedback_ = false;
  LeaderOutput out_;
};

}  // namespace

void register_components(runtime::ComponentRegistry& r) {
  r.add({"leader_control", "leader arm controller: gravity/Coriolis compensation, feedback, virtual fixture",
         [] { return std::make_unique<LeaderControlNode>(); }});
}

}  // namespace sa::leader_control
