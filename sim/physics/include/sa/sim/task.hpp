#pragma once
// Peg-in-hole tasks as data (sim/tasks/*.yaml). See sim/physics/README.md for the format.
//
// Sizes: at the user-facing edge in mm (file), in m here. Clearance = hole size minus peg
// size (diametral): circle on the diameter, rectangle on both widths, hexagon on the
// across-flats width (the hole's side is side + clearance / sqrt(3)). Radial gap = half.
#include <array>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "sa/robot_model/robot_description.hpp"
#include "sa/robot_model/tool.hpp"
#include "sa/sim/peg_hole_contact.hpp"
#include "sa/sim/profile.hpp"

namespace sa::sim {

struct Task {
  std::string name;
  std::string description;
  std::string source;  // file it came from
  Shape shape = Shape::kCircle;
  std::array<double, 2> peg_size{0.04, 0.0};  // m: circle (diameter, -), rectangle (x, y), hexagon (side, -)
  double peg_length = 0.05;                   // m
  double clearance = 0.07e-3;                 // m, diametral
  double hole_depth = 0.03;                   // m
  double success_depth = 0.025;               // m
  std::string peg_material, hole_material;
  double peg_density = 1400.0;  // kg/m^3
  double friction = 0.3;        // Coulomb coefficient of the material pair
  Eigen::Isometry3d O_T_H = Eigen::Isometry3d::Identity();  // hole frame in the robot base frame
  double fixture_margin = 0.03;  // m, top surface beyond the bore on every side
  double fixture_base = 0.01;    // m, material below the bottom

  double radial_clearance() const { return 0.5 * clearance; }
  Profile peg_profile() const;
  Profile bore_profile() const;
  PegGeometry peg_geometry() const;
  HoleGeometry hole_geometry() const;
  // The peg as a rigid body in the peg frame P (tip centre, z out of the tip).
  robot_model::LinkInertia peg_inertia() const;
  // The follower's tool for this task: EE at the peg tip, the peg's top face at the vendor
  // hand's TCP, payload = hand (if with_hand) + the peg (exact prism inertia).
  robot_model::Tool peg_tool(bool with_hand = true) const;
};

// Directory searched for task files: $SA_SIM_TASKS_DIR, else $SA_SOURCE_DIR/sim/tasks, else
// the source tree's sim/tasks compiled in.
std::string tasks_dir();
// Task names (file stems) in tasks_dir(), sorted; materials.yaml is not a task.
std::vector<std::string> list_tasks();
// `name_or_path`: a task name ("C", looked up as tasks_dir()/C.yaml) or a path to a .yaml file.
// The materials section comes from materials.yaml next to the task file (if present) and
// from the task file's own `materials:` map. Throws sa::ConfigError with file:line.
Task load_task(const std::string& name_or_path);

}  // namespace sa::sim
