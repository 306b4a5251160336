#include "sa/dds/topic_registry.hpp"
#include "sa/robot_interface/robot_interface.hpp"
#include "sa/runtime/component.hpp"

namespace sa::robot_interface {

std::string_view to_string(Side s) { return s == Side::leader ? "leader" : "follower"; }

namespace {

class SimulatedArm final : public RobotInterface {
 public:
  SimulatedArm(runtime::ComponentContext& ctx, Side side)
      : state_(ctx.reader(side == Side::leader ? dds::topics::leader_robot_state()
                                               : dds::topics::follower_robot_state())),
        command_(ctx.writer(side == Side::leader ? dds::topics::leader_torque_command()
                                                 : dds::topics::follower_torque_command())) {}

  bool read_state(ArmState& out) noexcept override {
    sa_msg_RobotState s{};
    if (state_.take_latest(s) == 0) return false;
    // A state with NaN/Inf never reaches a controller.
    if (!Eigen::Map<const Vector7>(s.q).allFinite() || !Eigen::Map<const Vector7>(s.dq).allFinite() ||
        !Eigen::Map<const Vector7>(s.tau_ext).allFinite() || !Eigen::Map<const Vector6>(s.F_ext_K).allFinite()) {
      ++rejected_;
      return false;
    }
    out.stamp_ns = s.header.stamp_ns;
    out.seq = s.header.seq;
    out.q = Eigen::Map<const Vector7>(s.q);
    out.dq = Eigen::Map<const Vector7>(s.dq);
    out.tau_J = Eigen::Map<const Vector7>(s.tau_J);
    out.tau_ext = Eigen::Map<const Vector7>(s.tau_ext);
    out.F_ext_K = Eigen::Map<const Vector6>(s.F_ext_K);
    out.brakes_engaged = s.brakes_engaged;
    return true;
  }

  void command_torques(const Vector7& tau, int64_t stamp_ns) noexcept override {
    sa_msg_JointTorque c{};
    Eigen::Map<Vector7>(c.tau) = tau;
    command_.publish(c, stamp_ns);
  }

  uint64_t rejected_states() const noexcept override { return rejected_; }

 private:
  dds::Reader<sa_msg_RobotState> state_;
  dds::Writer<sa_msg_JointTorque> command_;
  uint64_t rejected_ = 0;
};

}  // namespace

std::unique_ptr<RobotInterface> make_robot_interface(runtime::ComponentContext& ctx, Params& params, Side side) {
  const std::string kind = params.get_string("robot", "sim", {"sim"});
  (void)kind;  // "sim" is the only driver today; a real-robot driver adds a case here.
  return std::make_unique<SimulatedArm>(ctx, side);
}

}  // namespace sa::robot_interface
