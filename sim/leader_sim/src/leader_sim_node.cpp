#include <cmath>
#include <cstdio>

#include "sa/dds/conversions.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/follower_sim/start_pose.hpp"
#include "sa/leader_sim/leader_arm_scene.hpp"
#include "sa/leader_sim/leader_sim_node.hpp"
#include "sa/robot_model/robot_model.hpp"
#include "sa/runtime/node_io.hpp"
#include "sa/sim/arm_limits.hpp"
#include "sa/sim/brakes.hpp"
#include "sa/sim/sensing.hpp"

namespace sa::leader_sim {

std::unique_ptr<runtime::Component> make_scripted_hand();

namespace {

class LeaderSimNode final : public runtime::Component {
 public:
  void configure(runtime::ComponentContext& ctx, Params& p) override {
    const task::Task task = task::load_task(p.get_string("task", "C"));
    const follower_sim::StartPose start = follower_sim::StartPose::from_params(p);
    const int substeps = static_cast<int>(p.get_int("substeps", 1, 1, 100));
    sim::JointFriction friction;
    if (p.get_bool("joint_friction", false)) {
      friction = sim::panda_friction();
      friction.enabled = true;
    }
    // Same arm and (virtual) tool frame as the follower, without the peg's mass: the
    // leader carries only a handle (the vendor hand's mass stands for it).
    robot_model::RobotDescription d = robot_model::panda_description();
    const robot_model::Tool tool = task.peg_tool();
    d.F_T_EE = tool.F_T_EE;
    d.payload = robot_model::LinkInertia{};
    scene_ = std::make_unique<LeaderArmScene>(d, substeps, 1.0 / ctx.rate_hz(), friction);
    q0_ = follower_sim::start_configuration(task, start);
    scene_->set_q(q0_);
    const double brake_ms = p.get("brake_timeout_ms", 50.0, 1.0, 10000.0);
    brakes_ = std::make_unique<sim::Brakes>(static_cast<int64_t>(std::ceil(brake_ms * 1e-3 * ctx.rate_hz())));
    sim::ArmLimitsConfig lc;
    lc.recovery_s = p.get("reflex_recovery_ms", 1e3 * lc.recovery_s, 0.0, 60000.0) * 1e-3;
    limits_ = std::make_unique<sim::ArmLimits>(d, 1.0 / ctx.rate_hz(), lc);
    Params sp = p.sub("sensing");
    sensing_ = std::make_unique<sim::SensingModel>(
        p.get_bool("noiseless", false) ? sim::SensingConfig::noiseless() : sim::SensingConfig::from_params(sp),
        1.0 / ctx.rate_hz());
    sp.finish();
    command_in_ = ctx.reader(dds::topics::leader_torque_command());
    hand_in_ = ctx.reader(dds::topics::leader_hand_wrench());
    state_out_ = ctx.writer(dds::topics::leader_robot_state());
    events_ = runtime::EventWriter(ctx);
  }

  runtime::TickStage tick_stage() const override { return runtime::TickStage::sensing; }

  void step(const runtime::TickInfo& t) noexcept override {
    sa_msg_JointTorque cmd{};
    bool commanded = false;
    if (command_in_.take_latest(cmd) > 0) {
      const Vector7 tau = Eigen::Map<const Vector7>(cmd.tau);
      if (tau.allFinite()) {
        tau_ = tau;
        commanded = true;
      }
    }
    sa_msg_Wrench w{};
    if (hand_in_.take_latest(w) > 0) {
      const Vector6 h = dds::from_wrench(w);
      if (h.allFinite()) hand_ = h;
    }
    Vector7 q, dq;
    const bool reflex_hold = limits_->holding();  // see sa/sim/arm_limits.hpp
    const bool was_braked = braked_;
    braked_ = brakes_->update(commanded) || reflex_hold;
    const bool braked = braked_;
    if (brakes_->take_just_engaged()) scene_->state(q_brake_, dq);
    if (!braked) {
      scene_->state(q, dq);
      if (was_braked) limits_->release(q);
      scene_->tick(limits_->drive(tau_), hand_);
      scene_->state(q, dq);
      Vector7 q_hold;
      const sim::Reflex r = limits_->check(q, dq, q_hold);
      if (r != sim::Reflex::none) {
        q_brake_ = q_hold;
        scene_->set_q(q_brake_);
        braked_ = true;
        char d[160];
        std::snprintf(d, sizeof(d), "reason=%s joint=%d value=%.4f action=brakes_closed", sim::to_string(r).data(),
                      limits_->last_joint() + 1, limits_->last_value());
        events_.publish("arm_reflex", d, limits_->last_value(), t.now_ns);
      }
    } else {
      scene_->set_q(brakes_->ever_commanded() ? q_brake_ : q0_);  // see sa/sim/brakes.hpp
    }
    scene_->state(q, dq);
    const robot_model::ModelData& k = scene_->kinematics();
    // What the arm's torque sensing sees of the hand: tau_ext = J_O^T w_O.
    const Vector7 tau_ext = !braked_ ? Vector7(k.J_O.transpose() * hand_) : Vector7::Zero();
    sim::SensingInput in{q, dq, tau_, tau_ext, k.J_EE};
    sensing_->update(in, sensed_);
    sa_msg_RobotState s{};
    Eigen::Map<Vector7>(s.q) = sensed_.q;
    Eigen::Map<Vector7>(s.dq) = sensed_.dq;
    Eigen::Map<Vector7>(s.tau_J) = sensed_.tau_J;
    Eigen::Map<Vector7>(s.tau_ext) = sensed_.tau_ext;
    Eigen::Map<Vector6>(s.F_ext_K) = sensed_.F_ext_K;
    s.brakes_engaged = braked_;
    state_out_.publish(s, t.now_ns);
  }

  void report(runtime::StatusReport& r) const noexcept override {
    r.counter("hand_force_mN", static_cast<int64_t>(1e3 * hand_.head<3>().norm()));
    r.counter("brake_engagements", brakes_->engagements());
    r.counter("torque_saturated", static_cast<int64_t>(limits_->saturations()));
    r.counter("reflexes", static_cast<int64_t>(limits_->reflexes()));
    char d[128];
    sim::describe_arm(*brakes_, *limits_, braked_, d, sizeof(d));
    r.detail(d);
  }

 private:
  std::unique_ptr<LeaderArmScene> scene_;
  std::unique_ptr<sim::SensingModel> sensing_;
  sim::SensingOutput sensed_;
  Vector7 q0_ = Vector7::Zero(), tau_ = Vector7::Zero();
  Vector6 hand_ = Vector6::Zero();
  Vector7 q_brake_ = Vector7::Zero();
  std::unique_ptr<sim::Brakes> brakes_;
  std::unique_ptr<sim::ArmLimits> limits_;
  bool braked_ = true;
  runtime::EventWriter events_;
  dds::Reader<sa_msg_JointTorque> command_in_;
  dds::Reader<sa_msg_Wrench> hand_in_;
  dds::Writer<sa_msg_RobotState> state_out_;
};

}  // namespace

void register_components(runtime::ComponentRegistry& r) {
  r.add({"leader_sim", "leader arm (rigid-body joint-space dynamics) driven by joint torques and the operator's hand wrench",
         [] { return std::make_unique<LeaderSimNode>(); }});
  r.add({"scripted_hand", "scripted operator hand: Cartesian spring-damper along waypoints in the hole frame",
         [] { return make_scripted_hand(); }});
}

}  // namespace sa::leader_sim
