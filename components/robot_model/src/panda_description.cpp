#include "sa/robot_model/robot_description.hpp"

#include <numbers>

namespace sa::robot_model {
namespace {

Eigen::Matrix3d inertia_matrix(double ixx, double ixy, double ixz, double iyy, double iyz, double izz) {
  Eigen::Matrix3d I;
  I << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
  return I;
}

}  // namespace

RobotDescription panda_description() {
  constexpr double kPi = std::numbers::pi;
  RobotDescription r;
  r.name = "panda";
  // Modified DH (Craig): a_{i-1}, d_i, alpha_{i-1}. Vendor documentation.
  r.dh = {{{0.0, 0.333, 0.0},
           {0.0, 0.0, -kPi / 2},
           {0.0, 0.316, kPi / 2},
           {0.0825, 0.0, kPi / 2},
           {-0.0825, 0.384, -kPi / 2},
           {0.0, 0.0, kPi / 2},
           {0.088, 0.0, kPi / 2}}};
  r.flange_d = 0.107;

  // Gaz et al. 2019, link frames = DH frames; link 7 without the hand.
  auto link = [](double m, double cx, double cy, double cz, double ixx, double ixy, double ixz, double iyy,
                 double iyz, double izz) {
    return LinkInertia{m, Eigen::Vector3d(cx, cy, cz), inertia_matrix(ixx, ixy, ixz, iyy, iyz, izz)};
  };
  r.links = {{
      link(4.970684, 3.875e-3, 2.081e-3, -0.04762, 0.70337, -1.39e-4, 6.772e-3, 0.70661, 0.019169, 9.117e-3),
      link(0.646926, -3.141e-3, -0.02872, 3.495e-3, 7.962e-3, -3.925e-3, 0.010254, 0.02811, 7.04e-4, 0.025995),
      link(3.228604, 0.027518, 0.039252, -0.066502, 0.037242, -4.761e-3, -0.011396, 0.036155, -0.012805, 0.01083),
      link(3.587895, -0.05317, 0.104419, 0.027454, 0.025853, 7.796e-3, -1.332e-3, 0.019552, 8.641e-3, 0.028323),
      link(1.225946, -0.011953, 0.041065, -0.038437, 0.035549, -2.117e-3, -4.037e-3, 0.029474, 2.29e-4, 8.627e-3),
      link(1.666555, 0.060149, -0.014117, -0.010517, 1.964e-3, 1.09e-4, -1.158e-3, 4.354e-3, 3.41e-4, 5.433e-3),
      link(0.735522, 0.010517, -4.252e-3, 0.061597, 0.012516, -4.28e-4, -1.196e-3, 0.010027, -7.41e-4, 4.815e-3),
  }};

  // Vendor documentation (robot and interface specifications).
  r.limits.q_max << 2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973;
  r.limits.q_min << -2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973;
  r.limits.dq_max << 2.1750, 2.1750, 2.1750, 2.1750, 2.6100, 2.6100, 2.6100;
  r.limits.tau_max << 87, 87, 87, 87, 12, 12, 12;
  r.limits.dtau_max.setConstant(1000.0);
  return r;
}

LinkInertia panda_hand_inertia_in_flange() {
  // Hand frame: flange rotated -pi/4 about z. Mass 0.73 kg, COM (-0.01, 0, 0.03) m,
  // inertia diag(0.001, 0.0025, 0.0017) kg m^2 in the hand frame.
  LinkInertia hand{0.73, Eigen::Vector3d(-0.01, 0.0, 0.03), Eigen::Vector3d(0.001, 0.0025, 0.0017).asDiagonal()};
  Eigen::Isometry3d F_T_H = Eigen::Isometry3d::Identity();
  F_T_H.linear() = Eigen::AngleAxisd(-std::numbers::pi / 4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return transform_inertia(hand, F_T_H);
}

LinkInertia combine(const LinkInertia& a, const LinkInertia& b) {
  LinkInertia c;
  c.mass = a.mass + b.mass;
  if (c.mass <= 0.0) return c;
  c.com = (a.mass * a.com + b.mass * b.com) / c.mass;
  auto shifted = [&](const LinkInertia& x) {
    const Eigen::Vector3d r = x.com - c.com;
    return Eigen::Matrix3d(x.inertia + x.mass * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose()));
  };
  c.inertia = shifted(a) + shifted(b);
  return c;
}

LinkInertia transform_inertia(const LinkInertia& in_B, const Eigen::Isometry3d& A_T_B) {
  const Eigen::Matrix3d R = A_T_B.linear();
  return LinkInertia{in_B.mass, A_T_B * in_B.com, R * in_B.inertia * R.transpose()};
}

Vector7 panda_ready_q() {
  constexpr double kPi = std::numbers::pi;
  Vector7 q;
  q << 0.0, -kPi / 4, 0.0, -3 * kPi / 4, 0.0, kPi / 2, kPi / 4;
  return q;
}

}  // namespace sa::robot_model
