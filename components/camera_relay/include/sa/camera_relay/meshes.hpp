#pragma once
// Mesh builders for the simulated scene: prisms of 2-D profiles, boxes, rods between two
// points, and flat rings between two star-shaped outlines (a plate with a hole in it).
// Units m; 2-D profiles are counter-clockwise polygons in the x-y plane of the mesh frame.
#include <vector>

#include <Eigen/Core>

#include "sa/camera_relay/renderer.hpp"

namespace sa::camera_relay {

using Polygon2 = std::vector<Eigen::Vector2d>;

// Regular polygons and rectangles centred at the origin, counter-clockwise.
Polygon2 circle_polygon(double radius, int sides);
Polygon2 rectangle_polygon(double half_x, double half_y);
// Regular hexagon with one vertex on +x (circumradius = side), as the simulator's profile.
Polygon2 hexagon_polygon(double side);

// Extrusion of `profile` from z0 to z1 (side faces, and both caps if `caps`).
Mesh prism(const Polygon2& profile, double z0, double z1, bool caps, Rgb color);
// Axis-aligned box centred at the origin with half extents `half`.
Mesh box(const Eigen::Vector3d& half, Rgb color);
// A rod (regular `sides`-gon prism of circumradius `radius`) from a to b; empty if a == b.
Mesh rod(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, int sides, Rgb color);

// The flat region at z between an inner and an outer outline, both star-shaped about the
// origin (every ray from the origin crosses each once) with inner strictly inside outer.
// Triangulated in angular sectors whose boundaries include every vertex direction of both
// outlines, so the region is covered exactly (no cracks at the outlines).
Mesh ring(const Polygon2& inner, const Polygon2& outer, double z, Rgb color);

// Distance from the origin to `outline` along the unit direction `dir` (outline
// star-shaped about the origin).
double ray_distance(const Polygon2& outline, const Eigen::Vector2d& dir);

}  // namespace sa::camera_relay
