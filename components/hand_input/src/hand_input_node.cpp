#include "sa/hand_input/hand_input_node.hpp"

#include <memory>
#include <optional>

#include <Eigen/Cholesky>

#include "sa/common/key_values.hpp"
#include "sa/dds/conversions.hpp"
#include "sa/dds/task_message.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/hand_input/devices.hpp"
#include "sa/hand_input/hand_mapper.hpp"
#include "sa/robot_model/robot_model.hpp"
#include "sa/robot_model/tool.hpp"

namespace sa::hand_input {
namespace {

using robot_model::Vector7;

class HandInputNode final : public runtime::Component {
 public:
  void configure(runtime::ComponentContext& ctx, Params& p) override {
    ctx_ = &ctx;
    device_name_ = p.get_string("device", "keyboard", {"keyboard", "spacemouse", "gamepad"});
    config_ = HandMapperConfig::from_params(p);
    input_timeout_ns_ = s_to_ns(p.get("input_timeout_s", 0.3, 0.01, 10.0));
    feedback_full_scale_ = p.get("feedback_full_scale_n", 20.0, 0.1, 500.0);
    Params sm = p.sub("spacemouse");
    Params gp = p.sub("gamepad");
    if (device_name_ == "spacemouse") device_ = std::make_unique<SpaceMouseDevice>(SpaceMouseConfig::from_params(sm));
    if (device_name_ == "gamepad") device_ = std::make_unique<GamepadDevice>(GamepadConfig::from_params(gp));
    sm.finish();
    gp.finish();
    model_ = std::make_unique<robot_model::RobotModel>(robot_model::panda_description());
    state_in_ = ctx.reader(dds::topics::leader_robot_state());
    task_in_ = ctx.reader(dds::topics::task());
    feedback_in_ = ctx.reader(dds::topics::follower_feedback_torque());
    if (device_name_ == "keyboard") keys_in_ = ctx.reader(dds::topics::device_input());
    wrench_out_ = ctx.writer(dds::topics::leader_hand_wrench());
    state_out_ = ctx.writer(dds::topics::hand_input_state());
    ctx.log().info("hand_input: {} device, {:.0f} mm/s at full deflection, deadband {:.2f}, hand stiffness {:.0f} N/m",
                   device_name_, 1e3 * config_.max_speed, config_.deadband, config_.stiffness.x());
  }

  void activate() override {
    if (mapper_) mapper_.emplace(mapper_->config(), O_T_H_);
    have_state_ = false;
    last_key_ns_ = -1;
  }

  runtime::TickStage tick_stage() const override { return runtime::TickStage::operator_input; }

  void step(const runtime::TickInfo& tick) noexcept override {
    sa_msg_TaskDescription task{};
    if (task_in_.take_latest(task) > 0) set_task(task);
    sa_msg_RobotState s{};
    if (state_in_.take_latest(s) > 0) {
      q_ = Eigen::Map<const Vector7>(s.q);
      dq_ = Eigen::Map<const Vector7>(s.dq);
      have_state_ = true;
    }
    sa_msg_FeedbackTorque fb{};
    if (feedback_in_.take_latest(fb) > 0) tau_fb_ = Eigen::Map<const Vector7>(fb.tau);

    bool fresh = false;
    if (device_name_ == "keyboard") {
      sa_msg_DeviceInput k{};
      if (keys_in_.take_latest(k) > 0) {
        for (size_t i = 0; i < 6; ++i) sample_.axes[i] = k.axes[i];
        sample_.clutch = k.clutch;
        sample_.fine = k.fine;
        sample_.input_id = k.input_id;
        last_key_ns_ = tick.now_ns;
      }
      fresh = last_key_ns_ >= 0 && tick.now_ns - last_key_ns_ <= input_timeout_ns_;
    } else {
      fresh = device_->latest(sample_);
    }
    if (!have_state_ || !mapper_) return;

    model_->jacobians(q_, data_);
    const Eigen::Isometry3d& O_T_EE = data_.O_T[robot_model::kDof + 1];
    const robot_model::Vector6 v = data_.J_O * dq_;
    mapper_->step(sample_, fresh, tick.dt_s, O_T_EE, v, out_);

    // The feedback as a force at the leader EE: the least-squares f with J^T (f; m) = tau.
    const Eigen::Matrix<double, 6, 6> JJt = data_.J_O * data_.J_O.transpose() +
                                            1e-6 * Eigen::Matrix<double, 6, 6>::Identity();
    const robot_model::Vector6 w_fb = JJt.ldlt().solve(data_.J_O * tau_fb_);
    const Eigen::Vector3d f_fb = w_fb.head<3>();
    if (device_) device_->set_feedback(f_fb.norm() / feedback_full_scale_);

    sa_msg_Wrench w = dds::to_wrench(out_.wrench_O);
    wrench_out_.publish(w, tick.now_ns);

    sa_msg_HandInputState st{};
    copy_string(st.device, device_name_);
    st.device_ok = fresh;
    st.clutch = sample_.clutch;
    for (size_t i = 0; i < 6; ++i) st.axes[i] = out_.shaped[i];
    const Eigen::Isometry3d& T = mapper_->target();
    Eigen::Map<Eigen::Vector3d>(st.target_position) = T.translation();
    const Eigen::Quaterniond q(T.linear());
    st.target_quaternion[0] = q.x();
    st.target_quaternion[1] = q.y();
    st.target_quaternion[2] = q.z();
    st.target_quaternion[3] = q.w();
    Eigen::Map<Eigen::Vector3d>(st.hand_force) = out_.wrench_O.head<3>();
    Eigen::Map<Eigen::Vector3d>(st.feedback_force) = f_fb;
    st.input_id = sample_.input_id;
    state_out_.publish(st, tick.now_ns);
    fresh_ = fresh;
  }

  void report(runtime::StatusReport& r) const noexcept override {
    r.counter("device_ok", fresh_ ? 1 : 0);
    r.counter("input_id", static_cast<int64_t>(sample_.input_id));
    try {
      r.detail(device_ ? device_->status() : std::string(fresh_ ? "keyboard: station connected" : "keyboard: no input"));
    } catch (...) {
    }
  }

 private:
  // Once per task (configuration-like: allocates).
  void set_task(const sa_msg_TaskDescription& t) noexcept {
    const Eigen::Isometry3d O_T_H = dds::hole_pose(t);
    Eigen::Isometry3d F_T_EE = Eigen::Isometry3d::Identity();
    F_T_EE.translation().z() = robot_model::kPandaHandTcpOffset + t.peg_length;
    // The same task again (e.g. a restarted follower republishes it): keep the hand's target.
    if (mapper_ && O_T_H.isApprox(O_T_H_) && F_T_EE.isApprox(model_->description().F_T_EE)) return;
    try {
      model_->set_tool(F_T_EE);
      mapper_.emplace(config_, O_T_H);
      O_T_H_ = O_T_H;
    } catch (const std::exception& e) {
      ctx_->log().error("hand_input: task {}: {}", t.name, e.what());
    }
  }

  runtime::ComponentContext* ctx_ = nullptr;
  std::string device_name_;
  HandMapperConfig config_;
  std::optional<HandMapper> mapper_;
  Eigen::Isometry3d O_T_H_ = Eigen::Isometry3d::Identity();
  std::unique_ptr<Device> device_;
  std::unique_ptr<robot_model::RobotModel> model_;
  robot_model::ModelData data_;
  Vector7 q_ = Vector7::Zero(), dq_ = Vector7::Zero(), tau_fb_ = Vector7::Zero();
  DeviceSample sample_;
  HandOutput out_;
  bool have_state_ = false, fresh_ = false;
  int64_t input_timeout_ns_ = 0, last_key_ns_ = -1;
  double feedback_full_scale_ = 20.0;
  dds::Reader<sa_msg_RobotState> state_in_;
  dds::Reader<sa_msg_TaskDescription> task_in_;
  dds::Reader<sa_msg_FeedbackTorque> feedback_in_;
  dds::Reader<sa_msg_DeviceInput> keys_in_;
  dds::Writer<sa_msg_Wrench> wrench_out_;
  dds::Writer<sa_msg_HandInputState> state_out_;
};

}  // namespace

void register_components(runtime::ComponentRegistry& r) {
  r.add({"hand_input", "a person's device (keyboard via the station, 3D mouse, gamepad) as the leader's hand",
         [] { return std::make_unique<HandInputNode>(); }});
}

}  // namespace sa::hand_input
