#pragma once
// A small CPU rasterizer: opaque triangle meshes, z-buffer, flat Lambert shading.
//
// Camera model (OpenCV convention): camera frame C with z forward (optical axis), x right,
// y down; a point p_C projects to pixel coordinates
//   u = fx * x / z + cx,   v = fy * y / z + cy,
// with pixel (i, j) centred at (u, v) = (i, j). A pixel is covered by a triangle when its
// centre is inside (left and top edges inclusive, right and bottom exclusive, so triangles
// sharing an edge neither overlap nor leave gaps). Depth test on 1/z (exact for
// perspective when interpolated linearly in screen space); geometry closer than
// kNearPlane is clipped.
//
// Shading: each triangle gets one colour, base * (ambient + (1 - ambient) * max(0, n . l)),
// with n the face normal turned toward the camera (two-sided, so mesh winding does not
// matter) and l the unit direction toward the light. Description vs workspace: meshes are
// constants; the renderer owns the image, the depth buffer and a vertex scratch buffer
// sized at construction, so draw() does not allocate for meshes up to max_vertices.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sa/camera_relay/image.hpp"

namespace sa::camera_relay {

struct Intrinsics {
  int width = 640;   // px
  int height = 480;  // px
  double fx = 600.0, fy = 600.0;  // focal lengths, px
  double cx = 319.5, cy = 239.5;  // principal point, px (centre of a 640x480 image)

  // Centred principal point for a size and a focal length.
  static Intrinsics centred(int width, int height, double f);
  // Row-major 3x3 K.
  Eigen::Matrix3d K() const;
  // Throws sa::ConfigError (with `where`) for a non-positive size or focal length.
  void validate(const std::string& where) const;
};

// Projects p_C (camera frame, z > 0) to pixel coordinates.
Eigen::Vector2d project(const Intrinsics& k, const Eigen::Vector3d& p_C);

// Camera pose O_T_C looking from `eye` at `target` (both in O), with image "up" as close
// to `up` as possible (z_C = forward, x_C = z_C x up, y_C = z_C x x_C pointing down).
// Precondition: target != eye and the view direction is not parallel to `up`.
Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                          const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

struct Mesh {
  std::vector<Eigen::Vector3f> vertices;          // in the mesh frame M, m
  std::vector<std::array<uint32_t, 3>> triangles;  // vertex indices
  Rgb color{200, 200, 200};

  // Appends another mesh's geometry, transformed by M_T_other (colour of this mesh kept).
  void append(const Mesh& other, const Eigen::Isometry3d& M_T_other = Eigen::Isometry3d::Identity());
};

class Renderer {
 public:
  static constexpr double kNearPlane = 0.01;  // m

  // Throws sa::ConfigError for invalid intrinsics.
  explicit Renderer(const Intrinsics& k, size_t max_vertices = 4096);

  const Intrinsics& intrinsics() const { return k_; }

  // Fills the image with `background` and resets the depth buffer.
  void clear(Rgb background) noexcept;
  // Light direction (toward the light) in the camera frame, and the ambient share in [0, 1].
  void set_light(const Eigen::Vector3d& to_light_C, double ambient) noexcept;
  // Draws `mesh` placed at C_T_M (mesh frame in the camera frame) with the mesh's colour.
  // Meshes with more than max_vertices vertices are skipped and counted.
  void draw(const Mesh& mesh, const Eigen::Isometry3d& C_T_M) noexcept;
  void draw(const Mesh& mesh, const Eigen::Isometry3d& C_T_M, Rgb color) noexcept;

  const RgbImage& image() const { return image_; }
  // 1 / z_C (1/m) of the nearest surface at pixel (u, v); 0 where nothing was drawn.
  float inverse_depth(int u, int v) const { return depth_[static_cast<size_t>(v) * k_.width + u]; }
  uint64_t skipped_meshes() const { return skipped_; }
  uint64_t triangles_drawn() const { return triangles_; }

 private:
  struct ScreenVertex {
    double u, v, w;  // pixel coordinates and 1/z
  };
  void draw_triangle(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c, Rgb base) noexcept;
  void raster(const ScreenVertex& a, const ScreenVertex& b, const ScreenVertex& c, Rgb color) noexcept;
  ScreenVertex to_screen(const Eigen::Vector3f& p) const noexcept;

  Intrinsics k_;
  RgbImage image_;
  std::vector<float> depth_;  // 1/z per pixel
  std::vector<Eigen::Vector3f> scratch_;
  Eigen::Vector3f light_C_{0.0f, 0.0f, -1.0f};
  float ambient_ = 0.35f;
  uint64_t skipped_ = 0;
  uint64_t triangles_ = 0;
};

}  // namespace sa::camera_relay
