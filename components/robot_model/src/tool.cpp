#include "sa/robot_model/tool.hpp"

#include <cmath>

#include <fmt/format.h>

#include "sa/common/error.hpp"

namespace sa::robot_model {

Tool default_peg_tool(const PegToolSpec& spec) {
  auto require = [](bool ok, const char* what, double value) {
    if (!ok) throw ConfigError(fmt::format("peg tool: {} = {} is invalid ({})", what, value, "see PegToolSpec"));
  };
  require(std::isfinite(spec.length) && spec.length > 0.0, "length (m, must be > 0)", spec.length);
  require(std::isfinite(spec.radius) && spec.radius > 0.0, "radius (m, must be > 0)", spec.radius);
  require(std::isfinite(spec.mass) && spec.mass >= 0.0, "mass (kg, must be >= 0)", spec.mass);
  require(std::isfinite(spec.tcp_offset) && spec.tcp_offset >= 0.0, "tcp_offset (m, must be >= 0)", spec.tcp_offset);
  if (spec.com_F && !spec.com_F->allFinite()) throw ConfigError("peg tool: com_F must be finite");

  Tool tool;
  tool.F_T_EE.translation() = Eigen::Vector3d(0.0, 0.0, spec.tcp_offset + spec.length);

  const double m = spec.mass;
  const double r2 = spec.radius * spec.radius;
  const double L2 = spec.length * spec.length;
  LinkInertia peg;
  peg.mass = m;
  peg.com = spec.com_F.value_or(Eigen::Vector3d(0.0, 0.0, spec.tcp_offset + 0.5 * spec.length));
  // Solid cylinder about its COM, axis z.
  peg.inertia = Eigen::Vector3d(m * (3.0 * r2 + L2) / 12.0, m * (3.0 * r2 + L2) / 12.0, 0.5 * m * r2).asDiagonal();

  tool.payload = spec.with_hand ? combine(panda_hand_inertia_in_flange(), peg) : peg;
  return tool;
}

Tool flange_tool() { return Tool{}; }

}  // namespace sa::robot_model
