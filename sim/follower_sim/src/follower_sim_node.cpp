#include "sa/follower_sim/follower_sim_node.hpp"

#include <cmath>
#include <cstdio>

#include "sa/common/time.hpp"
#include "sa/dds/task_message.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/follower_sim/start_pose.hpp"
#include "sa/runtime/node_io.hpp"
#include "sa/sim/arm_limits.hpp"
#include "sa/sim/brakes.hpp"
#include "sa/sim/follower_scene.hpp"
#include "sa/sim/sensing.hpp"

namespace sa::follower_sim {
namespace {

using robot_model::Vector6;
using robot_model::Vector7;

class FollowerSimNode final : public runtime::Component {
 public:
  void configure(runtime::ComponentContext& ctx, Params& p) override {
    const task::Task task = task::load_task(p.get_string("task", "C"));
    const StartPose start = StartPose::from_params(p);
    sim::FollowerSceneConfig sc;
    Params st = p.sub("stepper");
    const std::string type = st.get_string("type", "step", {"step", "quick"});
    sc.stepper.type = type == "step" ? sim::Stepper::kStep : sim::Stepper::kQuickStep;
    sc.stepper.substeps = static_cast<int>(st.get_int("substeps", sc.stepper.substeps, 1, 100));
    sc.stepper.contact_substeps =
        static_cast<int>(st.get_int("contact_substeps", sc.stepper.contact_substeps, 1, 1000));
    sc.stepper.max_substeps = static_cast<int>(st.get_int("max_substeps", sc.stepper.max_substeps, 1, 1000));
    sc.stepper.quick_iterations = static_cast<int>(st.get_int("quick_iterations", sc.stepper.quick_iterations, 1, 1000));
    st.finish();
    sc.stepper.control_period = 1.0 / ctx.rate_hz();
    if (p.get_bool("joint_friction", false)) {
      sc.joint_friction = sim::panda_friction();
      sc.joint_friction.enabled = true;
    }
    const double friction = p.get("friction", -1.0, -1.0, 2.0);
    if (friction >= 0) sc.contact.friction = friction;
    sc.contact.solver = sim::parse_contact_solver(p.get_string("contact_solver", "reduced", {"reduced", "ode"}));
    // The task's contact model (materials.yaml) unless overridden, e.g. a stiffer contact.
    sc.contact.stiffness = p.get("contact_stiffness", -1.0, -1.0, 1e12);
    sc.contact.damping = p.get("contact_damping", -1.0, -1.0, 1e9);
    Params gp = p.sub("grasp");
    sc.gripper.compliant = gp.get_bool("compliant", sc.contact.solver == sim::ContactSolver::kReduced);
    sc.gripper.grip_force = gp.get("grip_force_n", sc.gripper.grip_force, 1.0, 200.0);
    sc.gripper.pad_friction = gp.get("pad_friction", sc.gripper.pad_friction, 0.05, 3.0);
    gp.finish();
    Params sp = p.sub("sensing");
    sim::SensingConfig sensing = p.get_bool("noiseless", false) ? sim::SensingConfig::noiseless()
                                                                : sim::SensingConfig::from_params(sp);
    sp.finish();
    scene_ = std::make_unique<sim::FollowerScene>(task, sc);
    sensing_ = std::make_unique<sim::SensingModel>(sensing, sc.stepper.control_period);
    q0_ = start_configuration(task, start);
    scene_->set_q(q0_);
    const double brake_ms = p.get("brake_timeout_ms", 50.0, 1.0, 10000.0);
    brakes_ = std::make_unique<sim::Brakes>(static_cast<int64_t>(std::ceil(brake_ms * 1e-3 * ctx.rate_hz())));
    sim::ArmLimitsConfig lc;
    lc.recovery_s = p.get("reflex_recovery_ms", 1e3 * lc.recovery_s, 0.0, 60000.0) * 1e-3;
    limits_ = std::make_unique<sim::ArmLimits>(scene_->arm().description(), sc.stepper.control_period, lc);
    recovery_s_ = lc.recovery_s;

    command_in_ = ctx.reader(dds::topics::follower_torque_command());
    state_out_ = ctx.writer(dds::topics::follower_robot_state());
    truth_out_ = ctx.writer(dds::topics::ground_truth());
    task_out_ = ctx.writer(dds::topics::task());
    events_ = runtime::EventWriter(ctx);
    sa_msg_TaskDescription t{};
    dds::to_message(task, t);
    task_out_.publish(t, ctx.clock().now_ns());
    ctx.log().info("task {} ({}), {} substeps of {} per tick, {} contacts, start {:.0f},{:.0f},{:.0f} mm above the hole",
                   task.name, task.description, sc.stepper.substeps, type == "step" ? "dWorldStep" : "dWorldQuickStep",
                   sim::to_string(sc.contact.solver), 1e3 * start.offset_H.x(), 1e3 * start.offset_H.y(),
                   1e3 * start.offset_H.z());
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
        if ((tau.cwiseAbs() - limits_->limits().tau_max).maxCoeff() > 0) {
          bounded_event(1, "input_bounded", "topic=sa/follower/torque_command reason=above_tau_max action=saturate",
                        tau.cwiseAbs().maxCoeff(), t.now_ns);
        }
      } else {
        ++rejected_;
        bounded_event(0, "input_rejected", "topic=sa/follower/torque_command reason=not_finite action=ignore", 0.0,
                      t.now_ns);
      }
    }
    // A reflex holds the brakes for its recovery time whatever arrives (see sa/sim/arm_limits.hpp).
    const bool reflex_hold = limits_->holding();
    const bool was_braked = braked_;
    braked_ = brakes_->update(commanded) || reflex_hold;
    if (brakes_->take_just_engaged()) q_brake_ = scene_->robot().q;
    if (!braked_) {
      if (was_braked) limits_->release(scene_->robot().q);
      scene_->tick(limits_->drive(tau_));
      Vector7 q_hold;
      const sim::Reflex r = limits_->check(scene_->robot().q, scene_->robot().dq, q_hold);
      if (r != sim::Reflex::none) {
        // The arm stops where it is, on its limit at most: brakes closed from this tick.
        q_brake_ = q_hold;
        scene_->set_q(q_brake_);
        braked_ = true;
        report_reflex(r, t.now_ns);
      }
    } else {
      // Brakes: the start configuration until a controller commands, then wherever the
      // arm was when its controller fell silent or a reflex stopped it.
      scene_->set_q(brakes_->ever_commanded() ? q_brake_ : q0_);
    }
    ++ticks_;
    publish(t.now_ns);
  }

  void report(runtime::StatusReport& r) const noexcept override {
    r.counter("rejected_commands", static_cast<int64_t>(rejected_));
    r.counter("depth_um", static_cast<int64_t>(1e6 * scene_->ground_truth().insertion_depth));
    r.counter("contacts", scene_->ground_truth().contact_count);
    r.counter("brake_engagements", brakes_->engagements());
    r.counter("torque_saturated", static_cast<int64_t>(limits_->saturations()));
    r.counter("torque_rate_limited", static_cast<int64_t>(limits_->rate_limited()));
    r.counter("reflexes", static_cast<int64_t>(limits_->reflexes()));
    r.counter("max_speed_permille", static_cast<int64_t>(std::lround(1e3 * limits_->max_speed_ratio())));
    char d[128];
    sim::describe_arm(*brakes_, *limits_, braked_, d, sizeof(d));
    r.detail(d);
  }

 private:
  void publish(int64_t now) noexcept {
    const sim::RobotTruth& rt = scene_->robot();
    sim::SensingInput in{rt.q, rt.dq, rt.tau_J, rt.tau_ext, rt.J_EE};
    sensing_->update(in, sensed_);
    sa_msg_RobotState s{};
    Eigen::Map<Vector7>(s.q) = sensed_.q;
    Eigen::Map<Vector7>(s.dq) = sensed_.dq;
    Eigen::Map<Vector7>(s.tau_J) = sensed_.tau_J;
    Eigen::Map<Vector7>(s.tau_ext) = sensed_.tau_ext;
    Eigen::Map<Vector6>(s.F_ext_K) = sensed_.F_ext_K;
    s.brakes_engaged = braked_;
    state_out_.publish(s, now);

    const sim::GroundTruth& g = scene_->ground_truth();
    sa_msg_GroundTruth gt{};
    Eigen::Map<Eigen::Vector3d>(gt.peg_position_H) = g.H_T_P.translation();
    const Eigen::Quaterniond q(g.H_T_P.linear());
    gt.peg_quaternion_H[0] = q.x();
    gt.peg_quaternion_H[1] = q.y();
    gt.peg_quaternion_H[2] = q.z();
    gt.peg_quaternion_H[3] = q.w();
    gt.insertion_depth = g.insertion_depth;
    gt.lateral_offset = g.lateral_offset;
    gt.tilt = g.tilt;
    Eigen::Map<Eigen::Vector3d>(gt.contact_force) = g.contact_force_O;
    gt.contact_force_norm = g.contact_force_norm;
    gt.contact_count = static_cast<uint32_t>(g.contact_count);
    gt.max_penetration = g.max_penetration;
    gt.inserted = g.inserted;
    gt.in_bore = g.in_bore;
    gt.grasp_rotation = g.grasp_rotation;
    gt.grasp_slip = g.grasp_slip;
    truth_out_.publish(gt, now);
  }

  std::unique_ptr<sim::FollowerScene> scene_;
  std::unique_ptr<sim::SensingModel> sensing_;
  sim::SensingOutput sensed_;
  Vector7 q0_ = Vector7::Zero();
  Vector7 tau_ = Vector7::Zero();
  Vector7 q_brake_ = Vector7::Zero();
  // At most one event per kind and second: a hostile stream must not flood sa/event.
  void bounded_event(int k, const char* kind, const char* detail, double value, int64_t now) noexcept {
    if (event_sent_[k] && now - last_event_ns_[k] < kNsPerSec) return;
    event_sent_[k] = true;
    last_event_ns_[k] = now;
    events_.publish(kind, detail, value, now);
  }

  void report_reflex(sim::Reflex r, int64_t now) noexcept {
    char d[160];
    std::snprintf(d, sizeof(d), "reason=%s joint=%d value=%.4f limit=%.4f action=brakes_closed recovery_ms=%.0f",
                  sim::to_string(r).data(), limits_->last_joint() + 1, limits_->last_value(),
                  r == sim::Reflex::joint_velocity ? limits_->limits().dq_max[limits_->last_joint()]
                  : limits_->last_value() > 0   ? limits_->limits().q_max[limits_->last_joint()]
                                                : limits_->limits().q_min[limits_->last_joint()],
                  1e3 * recovery_s_);
    events_.publish("arm_reflex", d, limits_->last_value(), now);
  }

  std::unique_ptr<sim::Brakes> brakes_;
  std::unique_ptr<sim::ArmLimits> limits_;
  double recovery_s_ = 1.0;
  int64_t last_event_ns_[2] = {};
  bool event_sent_[2] = {};
  runtime::EventWriter events_;
  bool braked_ = true;
  uint64_t ticks_ = 0, rejected_ = 0;
  dds::Reader<sa_msg_JointTorque> command_in_;
  dds::Writer<sa_msg_RobotState> state_out_;
  dds::Writer<sa_msg_GroundTruth> truth_out_;
  dds::Writer<sa_msg_TaskDescription> task_out_;
};

}  // namespace

void register_components(runtime::ComponentRegistry& r) {
  r.add({"follower_sim", "ODE follower arm with the task's peg and hole fixture",
         [] { return std::make_unique<FollowerSimNode>(); }});
}

}  // namespace sa::follower_sim
