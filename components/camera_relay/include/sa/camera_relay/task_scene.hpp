#pragma once
// Scene geometry from a task file: the camera_relay node and the camera benchmark.
#include "sa/camera_relay/scene.hpp"
#include "sa/task/task.hpp"

namespace sa::camera_relay {

inline SceneGeometry scene_geometry(const task::Task& t) {
  SceneGeometry g;
  g.shape = t.shape == task::Shape::kRectangle ? BoreShape::rectangle
            : t.shape == task::Shape::kHexagon ? BoreShape::hexagon
                                              : BoreShape::circle;
  g.peg_size = t.peg_size;
  g.peg_length = t.peg_length;
  g.clearance = t.clearance;
  g.hole_depth = t.hole_depth;
  g.O_T_H = t.O_T_H;
  g.fixture_margin = t.fixture_margin;
  // The peg's top face sits at the hand's TCP: F_T_EE = TransZ(tcp_offset + peg_length).
  g.tcp_offset = t.peg_tool().F_T_EE.translation().z() - t.peg_length;
  return g;
}

}  // namespace sa::camera_relay
