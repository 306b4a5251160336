#include "sa/operator/operator_node.hpp"

#include <cmath>
#include <numbers>

#include "sa/common/key_values.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/operator/operator_model.hpp"
#include "sa/robot_model/robot_model.hpp"
#include "sa/task/task.hpp"

namespace sa::operator_model {
namespace {

using robot_model::Vector7;

class OperatorNode final : public runtime::Component {
 public:
  void configure(runtime::ComponentContext& ctx, Params& p) override {
    const Level level = level_from_string(p.get_string("level", "expert", {"novice", "intermediate", "expert"}));
    const auto id = static_cast<uint32_t>(p.get_int("participant", 0, 0, 100000));
    const auto seed = static_cast<uint64_t>(p.get_int("seed", 1, 0));
    // Not the method (SPEC §5): the person learns it from what the leader makes them feel.
    // The participant is a property of (study seed, level, id); the trial seed varies the rest.
    const auto study_seed = static_cast<uint64_t>(p.get_int("study_seed", 1, 0));
    participant_ = sample_participant(level, id, study_seed);
    start_delay_s_ = p.get("start_delay_s", 0.2, 0.0, 60.0);
    const task::Task task = task::load_task(p.get_string("task", "C"));
    yaw_symmetry_ = task.peg_profile().rotational_symmetry();
    model_ = std::make_unique<OperatorModel>(participant_, seed * 7919 + 17, task.peg_profile().circumradius());
    perception_ = std::make_unique<Perception>(participant_, seed * 104729 + 3,
                                               yaw_symmetry_ > 0 ? task.peg_profile().circumradius() : 0.0);
    O_T_H_ = task.O_T_H;
    robot_model::RobotDescription d = robot_model::panda_description();
    d.F_T_EE = task.peg_tool().F_T_EE;
    arm_ = std::make_unique<robot_model::RobotModel>(d);
    truth_in_ = ctx.reader(dds::topics::ground_truth());
    leader_in_ = ctx.reader(dds::topics::leader_robot_state());
    wrench_out_ = ctx.writer(dds::topics::leader_hand_wrench());
    state_out_ = ctx.writer(dds::topics::operator_state());
    ctx.log().info("{} participant {}, reaction {:.0f} ms, lateral error {:.2f} mm, tilt error {:.2f} deg",
                   to_string(level), id, 1e3 * participant_.reaction_delay_s, 1e3 * participant_.lateral_bias_m,
                   participant_.orientation_error_rad * 57.2958);
  }

  void activate() override {
    started_ = false;
    t0_ = -1;
  }

  runtime::TickStage tick_stage() const override { return runtime::TickStage::operator_input; }

  void step(const runtime::TickInfo& tick) noexcept override {
    sa_msg_RobotState s{};
    if (leader_in_.take_latest(s) > 0) {
      q_ = Eigen::Map<const Vector7>(s.q);
      dq_ = Eigen::Map<const Vector7>(s.dq);
      have_leader_ = true;
    }
    sa_msg_GroundTruth g{};
    if (truth_in_.take_latest(g) > 0) {
      tip_H_ = Eigen::Map<const Eigen::Vector3d>(g.peg_position_H);
      const Eigen::Quaterniond qh(g.peg_quaternion_H[3], g.peg_quaternion_H[0], g.peg_quaternion_H[1],
                                  g.peg_quaternion_H[2]);
      // Tilt of the peg axis (z_P, pointing into the hole when aligned) from -z_H, about x_H, y_H.
      const Eigen::Matrix3d R_HP = qh.toRotationMatrix();
      const Eigen::Vector3d axis = R_HP.col(2);
      tilt_ = Eigen::Vector2d(std::atan2(axis.y(), -axis.z()), -std::atan2(axis.x(), -axis.z()));
      // Rotation about the hole axis to the nearest orientation the hole accepts.
      if (yaw_symmetry_ > 0) {
        const double period = 2.0 * std::numbers::pi / yaw_symmetry_;
        const double psi = std::atan2(R_HP(1, 0), R_HP(0, 0));
        yaw_ = psi - period * std::round(psi / period);
      }
      have_truth_ = true;
    }
    if (!have_leader_ || !have_truth_) return;
    if (t0_ < 0) t0_ = tick.now_ns;
    const double t = 1e-9 * static_cast<double>(tick.now_ns - t0_);

    arm_->jacobians(q_, data_);
    const Eigen::Isometry3d O_T_L = data_.O_T[robot_model::kDof + 1];
    const robot_model::Vector6 v_O = data_.J_O * dq_;
    OperatorInput in;
    in.t = t - start_delay_s_;
    in.H_T_L = O_T_H_.inverse() * O_T_L;
    const Eigen::Matrix3d R_HO = O_T_H_.linear().transpose();
    in.v_L << R_HO * v_O.head<3>(), R_HO * v_O.tail<3>();
    in.seen = perception_->update(t, tip_H_, tilt_, yaw_);
    if (in.t < 0) return;  // the person has not started yet
    if (!started_) {
      model_->reset(in.H_T_L);
      started_ = true;
    }
    model_->step(in, tick.dt_s, out_);
    const Eigen::Matrix3d R_OH = O_T_H_.linear();
    sa_msg_Wrench w{};
    Eigen::Map<Eigen::Vector3d>(w.force) = R_OH * out_.wrench_H.head<3>();
    Eigen::Map<Eigen::Vector3d>(w.torque) = R_OH * out_.wrench_H.tail<3>();
    wrench_out_.publish(w, tick.now_ns);
    sa_msg_OperatorState os{};
    copy_string(os.activity, to_string(out_.activity));
    Eigen::Map<Eigen::Vector3d>(os.perceived_offset) = R_OH * in.seen.offset_H;
    Eigen::Map<Eigen::Vector3d>(os.hand_target) = O_T_H_ * out_.hand_target_H;
    Eigen::Map<Eigen::Vector3d>(os.felt_force) = R_OH * out_.felt_force_H;
    state_out_.publish(os, tick.now_ns);
  }

  void report(runtime::StatusReport& r) const noexcept override {
    r.counter("level", static_cast<int64_t>(participant_.level));
    r.detail(to_string(out_.activity));
  }

 private:
  Participant participant_;
  std::unique_ptr<OperatorModel> model_;
  std::unique_ptr<Perception> perception_;
  std::unique_ptr<robot_model::RobotModel> arm_;
  robot_model::ModelData data_;
  Eigen::Isometry3d O_T_H_ = Eigen::Isometry3d::Identity();
  int yaw_symmetry_ = 0;
  double yaw_ = 0.0;
  bool have_leader_ = false, have_truth_ = false, started_ = false;
  double start_delay_s_ = 0.2;
  int64_t t0_ = -1;
  Vector7 q_ = Vector7::Zero(), dq_ = Vector7::Zero();
  Eigen::Vector3d tip_H_ = Eigen::Vector3d::Zero();
  Eigen::Vector2d tilt_ = Eigen::Vector2d::Zero();
  OperatorOutput out_;
  dds::Reader<sa_msg_GroundTruth> truth_in_;
  dds::Reader<sa_msg_RobotState> leader_in_;
  dds::Writer<sa_msg_Wrench> wrench_out_;
  dds::Writer<sa_msg_OperatorState> state_out_;
};

}  // namespace

void register_components(runtime::ComponentRegistry& r) {
  r.add({"operator", "simulated human operator (novice/intermediate/expert) driving the leader's hand wrench",
         [] { return std::make_unique<OperatorNode>(); }});
}

}  // namespace sa::operator_model
