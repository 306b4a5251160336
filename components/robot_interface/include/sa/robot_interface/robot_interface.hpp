#pragma once
// The seam between a controller and its arm (as libfranka's robot_control). One 1 kHz
// cycle: read_state() -> compute -> command_torques(). The simulation implementation
// talks to the simulator components over DDS (sa/<side>/robot_state, torque_command);
// the simulator steps before the controllers in each lockstep tick, so the timing is that
// of a real 1 kHz robot cycle. A real-robot driver can implement this in-process.
#include <cstdint>
#include <memory>
#include <string_view>

#include "sa/common/params.hpp"
#include "sa/robot_model/robot_description.hpp"

namespace sa::runtime {
class ComponentContext;
}

namespace sa::robot_interface {

using robot_model::Vector6;
using robot_model::Vector7;

enum class Side { leader, follower };
std::string_view to_string(Side s);

// What a torque-sensing arm reports each cycle.
struct ArmState {
  int64_t stamp_ns = 0;
  uint64_t seq = 0;
  Vector7 q = Vector7::Zero();        // rad
  Vector7 dq = Vector7::Zero();       // rad/s
  Vector7 tau_J = Vector7::Zero();    // measured joint torque, Nm
  Vector7 tau_ext = Vector7::Zero();  // estimated external joint torque, Nm
  Vector6 F_ext_K = Vector6::Zero();  // estimated external EE wrench, EE frame (f N, m Nm)
  bool brakes_engaged = false;        // torque commands are not being applied
};

class RobotInterface {
 public:
  virtual ~RobotInterface() = default;
  // Copies the newest state into `out`; true if it is newer than the previous read.
  // `out` keeps the previous state otherwise.
  virtual bool read_state(ArmState& out) noexcept = 0;
  virtual void command_torques(const Vector7& tau, int64_t stamp_ns) noexcept = 0;
  virtual uint64_t rejected_states() const noexcept = 0;
};

// Builds the arm named by params["robot"] ("sim", the default). Throws ConfigError.
std::unique_ptr<RobotInterface> make_robot_interface(runtime::ComponentContext& ctx, Params& params, Side side);

}  // namespace sa::robot_interface
