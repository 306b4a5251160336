#include "sa/dds/conversions.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/leader_sim/scripted_hand.hpp"
#include "sa/robot_model/robot_model.hpp"
#include "sa/runtime/component.hpp"
#include "sa/task/task.hpp"

namespace sa::leader_sim {
namespace {

class ScriptedHandNode final : public runtime::Component {
 public:
  void configure(runtime::ComponentContext& ctx, Params& p) override {
    const task::Task task = task::load_task(p.get_string("task", "C"));
    hand_ = std::make_unique<ScriptedHand>(ScriptedHandConfig::from_params(p), task.O_T_H);
    delay_s_ = p.get("start_delay_s", 0.0, 0.0, 60.0);
    robot_model::RobotDescription d = robot_model::panda_description();
    d.F_T_EE = task.peg_tool().F_T_EE;
    model_ = std::make_unique<robot_model::RobotModel>(d);
    state_in_ = ctx.reader(dds::topics::leader_robot_state());
    wrench_out_ = ctx.writer(dds::topics::leader_hand_wrench());
  }
  void activate() override { t0_ns_ = -1; }

  runtime::TickStage tick_stage() const override { return runtime::TickStage::operator_input; }

  void step(const runtime::TickInfo& t) noexcept override {
    sa_msg_RobotState s{};
    if (state_in_.take_latest(s) > 0) {
      q_ = Eigen::Map<const robot_model::Vector7>(s.q);
      dq_ = Eigen::Map<const robot_model::Vector7>(s.dq);
      have_ = true;
    }
    if (!have_) return;
    if (t0_ns_ < 0) t0_ns_ = t.now_ns;
    const double time = 1e-9 * static_cast<double>(t.now_ns - t0_ns_) - delay_s_;
    model_->jacobians(q_, data_);
    const robot_model::Vector6 v = data_.J_O * dq_;
    const robot_model::Vector6 w = time < 0 ? robot_model::Vector6::Zero()
                                            : hand_->wrench(time, data_.O_T[robot_model::kDof + 1], v);
    sa_msg_Wrench out = dds::to_wrench(w);
    wrench_out_.publish(out, t.now_ns);
  }

 private:
  std::unique_ptr<ScriptedHand> hand_;
  std::unique_ptr<robot_model::RobotModel> model_;
  robot_model::ModelData data_;
  robot_model::Vector7 q_ = robot_model::Vector7::Zero(), dq_ = robot_model::Vector7::Zero();
  bool have_ = false;
  int64_t t0_ns_ = -1;
  double delay_s_ = 0.0;
  dds::Reader<sa_msg_RobotState> state_in_;
  dds::Writer<sa_msg_Wrench> wrench_out_;
};

}  // namespace

std::unique_ptr<runtime::Component> make_scripted_hand() { return std::make_unique<ScriptedHandNode>(); }

}  // namespace sa::leader_sim
