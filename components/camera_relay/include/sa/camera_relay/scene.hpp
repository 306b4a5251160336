#pragma once
// The simulated follower workspace as the sim cameras see it: table, hole fixture with
// its bore, the peg held at the flange, and the arm's links as simple solids.
//
// Frames (components/robot_model/README.md): O robot base; H hole frame (origin at the
// centre of the bore mouth, z_H out of the hole); i link frames, F flange; EE the peg tip
// (z_EE out of the tip). The table top is the plane z_H = 0 (the hole mouth); the fixture
// is a square block flush with it around the bore; the bore goes down hole_depth.
// The peg occupies z_EE in [-peg_length, 0]; its top face sits at the hand's TCP,
// F_T_EE = TransZ(tcp_offset + peg_length).
#include <array>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "sa/camera_relay/meshes.hpp"
#include "sa/camera_relay/renderer.hpp"
#include "sa/robot_model/robot_model.hpp"

namespace sa::camera_relay {

enum class BoreShape { circle, rectangle, hexagon };

// Scene geometry (usually from the task description, sa/task).
struct SceneGeometry {
  BoreShape shape = BoreShape::circle;
  std::array<double, 2> peg_size{0.04, 0.0};  // m: circle (diameter, -), rectangle (x, y), hexagon (side, -)
  double peg_length = 0.05;                   // m
  double clearance = 0.07e-3;                 // m, hole size minus peg size
  double hole_depth = 0.03;                   // m
  Eigen::Isometry3d O_T_H = Eigen::Isometry3d::Identity();
  double fixture_margin = 0.03;  // m, fixture beyond the bore on every side
  double tcp_offset = 0.1034;    // m, flange to the peg's top face along z_F

  // Throws sa::ConfigError for non-positive sizes or a non-finite pose.
  void validate(const std::string& where) const;
  Eigen::Isometry3d F_T_EE() const;
  Polygon2 peg_outline() const;   // in the EE frame's x-y plane
  Polygon2 bore_outline() const;  // in the hole frame's x-y plane
};

// The arm's pose for one frame: O_T_i for links 1..7 at index 0..6 and the flange at 7
// (as sa::robot_model::ModelData::O_T).
using ArmPose = std::array<Eigen::Isometry3d, 8>;
ArmPose arm_pose(const robot_model::RobotModel& model, const robot_model::Vector7& q, robot_model::ModelData& d);

// Where a camera looks from, relative to the hole frame: at `distance` from the target
// point (target_H in H), `elevation` above the table plane and `azimuth` about z_H
// measured from x_H.
struct CameraPlacement {
  double distance = 0.35;        // m
  double elevation = 0.5235988;  // rad (30 deg)
  double azimuth = 0.0;          // rad
  Eigen::Vector3d target_H{0.0, 0.0, 0.02};
};
Eigen::Isometry3d place_camera(const Eigen::Isometry3d& O_T_H, const CameraPlacement& p);

// Mesh colours, exposed for the tests' pixel classification.
struct SceneColors {
  Rgb background{196, 206, 218};
  Rgb table{176, 160, 132};
  Rgb fixture{96, 116, 150};
  Rgb bore_wall{70, 74, 84};
  Rgb bore_bottom{46, 48, 54};
  Rgb peg{235, 120, 30};
  Rgb link{228, 228, 228};
  Rgb joint{64, 64, 70};
  Rgb hand{52, 52, 58};
  Rgb finger{150, 150, 156};
};

class SceneModel {
 public:
  // `arm` gives the link geometry (rods between consecutive joint origins). Throws
  // sa::ConfigError for invalid geometry.
  SceneModel(const SceneGeometry& geometry, const robot_model::RobotModel& arm, SceneColors colors = {});

  const SceneGeometry& geometry() const { return geometry_; }
  const SceneColors& colors() const { return colors_; }

  // Renders the scene seen from O_T_C with the arm at `pose`; `draw_arm` false leaves the
  // arm and hand out (the peg is still drawn at the flange pose). noexcept, no allocation.
  void render(Renderer& r, const Eigen::Isometry3d& O_T_C, const ArmPose& pose, bool draw_arm = true) const noexcept;
  // Largest mesh, for sizing the renderer's vertex scratch buffer.
  size_t max_vertices() const;

 private:
  struct Part {
    Mesh mesh;
    int frame;  // -1: fixed in O, -2: fixed in H, 0..6 link frame, 7 flange, 8 EE
  };
  SceneGeometry geometry_;
  SceneColors colors_;
  std::vector<Part> parts_;
  Eigen::Vector3d to_light_O_{0.35, 0.25, 1.0};
};

}  // namespace sa::camera_relay
