#include "sa/leader_sim/scripted_hand.hpp"

#include <numbers>

#include "sa/common/error.hpp"
#include "sa/robot_model/robot_model.hpp"

namespace sa::leader_sim {

ScriptedHandConfig ScriptedHandConfig::from_params(Params& p) {
  ScriptedHandConfig c;
  c.stiffness = p.get_vector<3>("stiffness", c.stiffness, 0.0, 1e4);
  c.damping = p.get_vector<3>("damping", c.damping, 0.0, 1e3);
  c.rot_stiffness = p.get_vector<3>("rot_stiffness", c.rot_stiffness, 0.0, 1e3);
  c.rot_damping = p.get_vector<3>("rot_damping", c.rot_damping, 0.0, 1e2);
  c.tilt = p.get_vector<2>("tilt_deg", Eigen::Vector2d::Zero(), -30.0, 30.0) * std::numbers::pi / 180.0;
  c.yaw = p.get("yaw_deg", 0.0, -180.0, 180.0) * std::numbers::pi / 180.0;
  c.max_force = p.get("max_force_n", c.max_force, 0.0, 200.0);
  const YAML::Node w = p.raw("waypoints");
  if (w) {
    if (!w.IsSequence() || w.size() == 0) throw ConfigError(p.where("waypoints") + ": waypoints must be a non-empty list");
    c.waypoints.clear();
    for (size_t i = 0; i < w.size(); ++i) {
      Params wp(w[i], p.source() + ".waypoints[" + std::to_string(i) + "]", p.file());
      HandWaypoint h;
      h.t = wp.get("t", 0.0, 0.0, 3600.0);
      h.offset_H = 1e-3 * wp.get_vector<3>("offset_mm", Eigen::Vector3d(0, 0, 50), -500.0, 500.0);
      h.push_n = wp.get("push_n", 0.0, -100.0, 100.0);
      wp.finish();
      if (!c.waypoints.empty() && h.t <= c.waypoints.back().t) {
        throw ConfigError(wp.where("t") + ": waypoint times must increase");
      }
      c.waypoints.push_back(h);
    }
  }
  return c;
}

ScriptedHand::ScriptedHand(ScriptedHandConfig c, const Eigen::Isometry3d& O_T_H) : c_(std::move(c)), O_T_H_(O_T_H) {
  const Eigen::Matrix3d down = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d tilt = (Eigen::AngleAxisd(c_.tilt.x(), Eigen::Vector3d::UnitX()) *
                                Eigen::AngleAxisd(c_.tilt.y(), Eigen::Vector3d::UnitY()))
                                   .toRotationMatrix();
  const Eigen::Matrix3d yaw = Eigen::AngleAxisd(c_.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  R_target_ = O_T_H_.linear() * yaw * tilt * down;
}

Eigen::Vector3d ScriptedHand::target_O(double t) const noexcept {
  const auto& w = c_.waypoints;
  Eigen::Vector3d off = w.back().offset_H;
  if (t <= w.front().t) {
    off = w.front().offset_H;
  } else {
    for (size_t i = 1; i < w.size(); ++i) {
      if (t < w[i].t) {
        const double s = (t - w[i - 1].t) / (w[i].t - w[i - 1].t);
        off = (1 - s) * w[i - 1].offset_H + s * w[i].offset_H;
        break;
      }
    }
  }
  return O_T_H_ * off;
}

double ScriptedHand::push(double t) const noexcept {
  const auto& w = c_.waypoints;
  for (size_t i = w.size(); i-- > 0;) {
    if (t >= w[i].t) return w[i].push_n;
  }
  return w.front().push_n;
}

robot_model::Vector6 ScriptedHand::wrench(double t, const Eigen::Isometry3d& O_T_EE,
                                          const robot_model::Vector6& v_O) const noexcept {
  robot_model::Vector6 w;
  Eigen::Vector3d f = c_.stiffness.cwiseProduct(target_O(t) - O_T_EE.translation()) -
                      c_.damping.cwiseProduct(v_O.head<3>());
  // Push along the insertion direction (-z_H).
  f += -push(t) * O_T_H_.linear().col(2);
  const double n = f.norm();
  if (n > c_.max_force && n > 0) f *= c_.max_force / n;
  const Eigen::Vector3d e = robot_model::rotation_error(R_target_, O_T_EE.linear());
  const Eigen::Vector3d m = c_.rot_stiffness.cwiseProduct(e) - c_.rot_damping.cwiseProduct(v_O.tail<3>());
  w << f, m;
  return w;
}

}  // namespace sa::leader_sim
