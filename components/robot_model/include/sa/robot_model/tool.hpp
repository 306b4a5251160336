#pragma once
// Tools rigidly held at the flange: the tool transform F_T_EE (pose of the tool frame EE
// in the flange frame F) and the payload inertia, expressed in F, that RobotModel merges
// into link 7. Defined once here so that the simulator, the controllers and the `sa`
// tool use the same numbers.
#include <numbers>
#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sa/robot_model/robot_description.hpp"

namespace sa::robot_model {

struct Tool {
  Eigen::Isometry3d F_T_EE = Eigen::Isometry3d::Identity();  // F_T_EE
  LinkInertia payload{};                                      // everything held at the flange, in F
};

// Vendor hand: flange to the TCP (centre between the fingertips) along z_F, m.
inline constexpr double kPandaHandTcpOffset = 0.1034;
// Default peg of tasks A-C: a Ø40 mm x 50 mm cylinder of a POM-like plastic.
inline constexpr double kDefaultPegLength = 0.05;     // m
inline constexpr double kDefaultPegRadius = 0.02;     // m
inline constexpr double kDefaultPegDensity = 1400.0;  // kg/m^3
inline constexpr double kDefaultPegMass =             // kg (= 0.0880)
    std::numbers::pi * kDefaultPegRadius * kDefaultPegRadius * kDefaultPegLength * kDefaultPegDensity;

struct PegToolSpec {
  double length = kDefaultPegLength;  // m, from the hand TCP to the peg tip along z_F
  double mass = kDefaultPegMass;      // kg
  // Peg centre of mass in F, m; empty means on the z_F axis at mid-length,
  // (0, 0, tcp_offset + length / 2).
  std::optional<Eigen::Vector3d> com_F{};
  double radius = kDefaultPegRadius;        // m, only for the inertia estimate
  double tcp_offset = kPandaHandTcpOffset;  // m, flange to the peg's top face along z_F
  bool with_hand = true;                    // include the vendor hand in the payload
};

// The peg tool. EE is the peg tip: F_T_EE = TransZ(tcp_offset + length), axes parallel to F
// (z_EE = z_F points out of the peg tip). payload = vendor hand (panda_hand_inertia_in_flange,
// if with_hand) + the peg, whose inertia about its COM is that of a solid cylinder of the
// given mass, length and radius with its axis along z_F.
// Throws sa::ConfigError if length <= 0, radius <= 0, mass < 0 or tcp_offset < 0, or if any
// value is not finite.
Tool default_peg_tool(const PegToolSpec& spec = {});

// The bare flange: EE = F, no payload.
Tool flange_tool();

}  // namespace sa::robot_model
