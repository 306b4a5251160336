#include "sa/camera_relay/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <fmt/format.h>

#include "sa/common/error.hpp"

namespace sa::camera_relay {

Intrinsics Intrinsics::centred(int width, int height, double f) {
  Intrinsics k;
  k.width = width;
  k.height = height;
  k.fx = k.fy = f;
  k.cx = 0.5 * (width - 1);
  k.cy = 0.5 * (height - 1);
  return k;
}

Eigen::Matrix3d Intrinsics::K() const {
  Eigen::Matrix3d m;
  m << fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0;
  return m;
}

void Intrinsics::validate(const std::string& where) const {
  if (width < 16 || height < 16 || width > 4096 || height > 4096) {
    throw ConfigError(fmt::format("{}: image size {}x{} must be within 16..4096 px", where, width, height));
  }
  if (width % 2 != 0) throw ConfigError(fmt::format("{}: width {} must be even", where, width));
  if (!(fx > 0.0 && fy > 0.0 && std::isfinite(fx) && std::isfinite(fy))) {
    throw ConfigError(fmt::format("{}: focal lengths fx = {}, fy = {} must be > 0 px", where, fx, fy));
  }
  if (!std::isfinite(cx) || !std::isfinite(cy)) throw ConfigError(where + ": principal point must be finite");
}

Eigen::Vector2d project(const Intrinsics& k, const Eigen::Vector3d& p_C) {
  return {k.fx * p_C.x() / p_C.z() + k.cx, k.fy * p_C.y() / p_C.z() + k.cy};
}

Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(up).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

void Mesh::append(const Mesh& other, const Eigen::Isometry3d& M_T_other) {
  const auto base = static_cast<uint32_t>(vertices.size());
  const Eigen::Isometry3f T = M_T_other.cast<float>();
  for (const auto& v : other.vertices) vertices.push_back(T * v);
  for (const auto& t : other.triangles) triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
}

Renderer::Renderer(const Intrinsics& k, size_t max_vertices) : k_(k) {
  k_.validate("renderer");
  image_.resize(k_.width, k_.height);
  depth_.assign(static_cast<size_t>(k_.width) * static_cast<size_t>(k_.height), 0.0f);
  scratch_.resize(max_vertices);
}

void Renderer::clear(Rgb background) noexcept {
  uint8_t* p = image_.pixels.data();
  const size_t n = static_cast<size_t>(k_.width) * static_cast<size_t>(k_.height);
  if (background.r == background.g && background.g == background.b) {
    std::memset(p, background.r, 3 * n);
  } else {
    for (size_t i = 0; i < n; ++i) {
      p[3 * i] = background.r;
      p[3 * i + 1] = background.g;
      p[3 * i + 2] = background.b;
    }
  }
  std::fill(depth_.begin(), depth_.end(), 0.0f);
}

void Renderer::set_light(const Eigen::Vector3d& to_light_C, double ambient) noexcept {
  const double n = to_light_C.norm();
  if (n > 0.0) light_C_ = (to_light_C / n).cast<float>();
  ambient_ = static_cast<float>(std::clamp(ambient, 0.0, 1.0));
}

void Renderer::draw(const Mesh& mesh, const Eigen::Isometry3d& C_T_M) noexcept { draw(mesh, C_T_M, mesh.color); }

void Renderer::draw(const Mesh& mesh, const Eigen::Isometry3d& C_T_M, Rgb color) noexcept {
  if (mesh.vertices.size() > scratch_.size()) {
    ++skipped_;
    return;
  }
  const Eigen::Matrix3f R = C_T_M.linear().cast<float>();
  const Eigen::Vector3f t = C_T_M.translation().cast<float>();
  for (size_t i = 0; i < mesh.vertices.size(); ++i) scratch_[i] = R * mesh.vertices[i] + t;
  for (const auto& tri : mesh.triangles) draw_triangle(scratch_[tri[0]], scratch_[tri[1]], scratch_[tri[2]], color);
}

Renderer::ScreenVertex Renderer::to_screen(const Eigen::Vector3f& p) const noexcept {
  const double w = 1.0 / static_cast<double>(p.z());
  return {k_.fx * p.x() * w + k_.cx, k_.fy * p.y() * w + k_.cy, w};
}

void Renderer::draw_triangle(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                             Rgb base) noexcept {
  const float near = static_cast<float>(kNearPlane);
  const bool ia = a.z() >= near, ib = b.z() >= near, ic = c.z() >= near;
  if (!ia && !ib && !ic) return;
  Eigen::Vector3f n = (b - a).cross(c - a);
  const float len = n.norm();
  if (!(len > 0.0f)) return;
  n /= len;
  if (n.dot(a) > 0.0f) n = -n;  // face the camera (the camera sits at the origin)
  const float lambert = std::max(0.0f, n.dot(light_C_));
  const float shade = ambient_ + (1.0f - ambient_) * lambert;
  const auto scale = [shade](uint8_t x) { return static_cast<uint8_t>(std::min(255.0f, x * shade + 0.5f)); };
  const Rgb color{scale(base.r), scale(base.g), scale(base.b)};
  ++triangles_;
  if (ia && ib && ic) {
    raster(to_screen(a), to_screen(b), to_screen(c), color);
    return;
  }
  // Clip against z = near (Sutherland-Hodgman, one plane): at most 4 vertices.
  Eigen::Vector3f poly[4];
  int m = 0;
  const Eigen::Vector3f* in[3] = {&a, &b, &c};
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3f& p = *in[i];
    const Eigen::Vector3f& q = *in[(i + 1) % 3];
    const bool pin = p.z() >= near, qin = q.z() >= near;
    if (pin) poly[m++] = p;
    if (pin != qin) {
      const float s = (near - p.z()) / (q.z() - p.z());
      poly[m++] = p + s * (q - p);
    }
  }
  const ScreenVertex s0 = to_screen(poly[0]);
  for (int i = 1; i + 1 < m; ++i) raster(s0, to_screen(poly[i]), to_screen(poly[i + 1]), color);
}

void Renderer::raster(const ScreenVertex& a, const ScreenVertex& b, const ScreenVertex& c, Rgb color) noexcept {
  // Sort by (v, u) so that a shared edge is always walked from the same end, which makes its
  // x at each row bit-identical in both triangles (no cracks, no double coverage).
  const ScreenVertex* p[3] = {&a, &b, &c};
  const auto less = [](const ScreenVertex* x, const ScreenVertex* y) { return x->v < y->v || (x->v == y->v && x->u < y->u); };
  if (less(p[1], p[0])) std::swap(p[0], p[1]);
  if (less(p[2], p[1])) std::swap(p[1], p[2]);
  if (less(p[1], p[0])) std::swap(p[0], p[1]);
  const ScreenVertex& p0 = *p[0];
  const ScreenVertex& p1 = *p[1];
  const ScreenVertex& p2 = *p[2];
  const double du1 = p1.u - p0.u, dv1 = p1.v - p0.v, dw1 = p1.w - p0.w;
  const double du2 = p2.u - p0.u, dv2 = p2.v - p0.v, dw2 = p2.w - p0.w;
  const double det = du1 * dv2 - du2 * dv1;
  if (det == 0.0 || !std::isfinite(det)) return;
  // 1/z is affine in screen space: w(u, v) = p0.w + dwdu (u - u0) + dwdv (v - v0).
  const double dwdu = (dw1 * dv2 - dw2 * dv1) / det;
  const double dwdv = (du1 * dw2 - du2 * dw1) / det;
  const int W = k_.width, H = k_.height;
  const int y0 = std::max(0, static_cast<int>(std::ceil(std::max(p0.v, -1.0))));
  const int y1 = std::min(H, static_cast<int>(std::ceil(std::min(p2.v, static_cast<double>(H)))));
  const auto edge_x = [](const ScreenVertex& s, const ScreenVertex& e, double y) {
    return s.u + (y - s.v) * ((e.u - s.u) / (e.v - s.v));
  };
  for (int y = y0; y < y1; ++y) {
    const double yd = y;
    const double x_long = edge_x(p0, p2, yd);
    const double x_short = yd < p1.v ? edge_x(p0, p1, yd) : edge_x(p1, p2, yd);
    const double xl = std::min(x_long, x_short), xr = std::max(x_long, x_short);
    const int i0 = std::max(0, static_cast<int>(std::ceil(std::max(xl, -1.0))));
    const int i1 = std::min(W, static_cast<int>(std::ceil(std::min(xr, static_cast<double>(W)))));
    if (i0 >= i1) continue;
    const double w_row = p0.w + dwdu * (i0 - p0.u) + dwdv * (yd - p0.v);
    float* depth = depth_.data() + static_cast<size_t>(y) * W;
    uint8_t* rgb = image_.row(y);
    for (int i = i0; i < i1; ++i) {
      const auto w = static_cast<float>(w_row + dwdu * (i - i0));
      if (w > depth[i]) {
        depth[i] = w;
        rgb[3 * i] = color.r;
        rgb[3 * i + 1] = color.g;
        rgb[3 * i + 2] = color.b;
      }
    }
  }
}

}  // namespace sa::camera_relay
