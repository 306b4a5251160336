#include <algorithm>
#include <array>
#include <atomic>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <mutex>

#include <spdlog/spdlog.h>

#include "sa/sim/ode.hpp"
#include "sa/sim/peg_hole_geoms.hpp"

namespace sa::sim {
namespace {

struct GeomData {
  PegHoleCollider* collider;
};

int g_hole_class = -1;
std::atomic<std::uint64_t> g_messages{0};

// ODE calls this from C code: never throws, never allocates beyond spdlog's first warning.
void on_ode_message(int errnum, const char* msg, va_list ap) {
  if (g_messages.fetch_add(1) == 0) {
    char text[256];
    std::vsnprintf(text, sizeof(text), msg, ap);
    try {
      spdlog::warn("ODE message {}: {} (further ODE messages are only counted)", errnum, text);
    } catch (...) {
    }
  }
}
int g_peg_class = -1;

PegHoleCollider* collider_of(dGeomID g) {
  GeomData d{};
  std::memcpy(&d, dGeomGetClassData(g), sizeof(d));
  return d.collider;
}

// o1 is the peg when peg_first, else the hole.
template <bool kPegFirst>
int collide_pair(dGeomID o1, dGeomID o2, int flags, dContactGeom* contact, int skip) noexcept {
  dGeomID peg = kPegFirst ? o1 : o2;
  dGeomID hole = kPegFirst ? o2 : o1;
  PegHoleCollider* c = collider_of(peg);
  if (c == nullptr || c != collider_of(hole)) return 0;  // geoms of different scenes never touch
  const int max_out = std::min(flags & 0xffff, 32);
  if (max_out <= 0) return 0;
  const Eigen::Isometry3d O_T_H = geom_pose(hole);
  const Eigen::Isometry3d H_T_P = O_T_H.inverse() * geom_pose(peg);
  std::array<ContactPoint, 32> pts;
  const int n = c->collide(H_T_P, pts.data(), max_out);
  const double sign = kPegFirst ? 1.0 : -1.0;
  for (int i = 0; i < n; ++i) {
    auto* cg = reinterpret_cast<dContactGeom*>(reinterpret_cast<char*>(contact) + static_cast<ptrdiff_t>(i) * skip);
    const Eigen::Vector3d p = O_T_H * pts[static_cast<size_t>(i)].position;
    const Eigen::Vector3d nrm = sign * (O_T_H.linear() * pts[static_cast<size_t>(i)].normal);
    for (int k = 0; k < 3; ++k) {
      cg->pos[k] = p[k];
      cg->normal[k] = nrm[k];
    }
    cg->pos[3] = cg->normal[3] = 0.0;
    cg->depth = pts[static_cast<size_t>(i)].depth;
    cg->g1 = o1;
    cg->g2 = o2;
    cg->side1 = cg->side2 = -1;
  }
  return n;
}

dColliderFn* hole_collider_for(int num) { return num == g_peg_class ? &collide_pair<false> : nullptr; }
dColliderFn* peg_collider_for(int num) { return num == g_hole_class ? &collide_pair<true> : nullptr; }

void box_aabb(const Eigen::Isometry3d& T, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, dReal aabb[6]) {
  Eigen::Vector3d mn = Eigen::Vector3d::Constant(1e300), mx = Eigen::Vector3d::Constant(-1e300);
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d corner((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(), (k & 4) ? hi.z() : lo.z());
    const Eigen::Vector3d w = T * corner;
    mn = mn.cwiseMin(w);
    mx = mx.cwiseMax(w);
  }
  for (int a = 0; a < 3; ++a) {
    aabb[2 * a] = mn[a];
    aabb[2 * a + 1] = mx[a];
  }
}

void hole_aabb(dGeomID g, dReal aabb[6]) {
  const PegHoleCollider* c = collider_of(g);
  const HoleGeometry& h = c->hole();
  box_aabb(geom_pose(g), {-h.outer_half_x, -h.outer_half_y, -(h.depth + h.base_thickness)},
           {h.outer_half_x, h.outer_half_y, 0.0}, aabb);
}

void peg_aabb(dGeomID g, dReal aabb[6]) {
  const PegHoleCollider* c = collider_of(g);
  const double r = c->peg().section.circumradius();
  box_aabb(geom_pose(g), {-r, -r, -c->peg().length}, {r, r, 0.0}, aabb);
}

void register_classes() {
  dGeomClass hole{};
  hole.bytes = sizeof(GeomData);
  hole.collider = &hole_collider_for;
  hole.aabb = &hole_aabb;
  g_hole_class = dCreateGeomClass(&hole);
  dGeomClass peg{};
  peg.bytes = sizeof(GeomData);
  peg.collider = &peg_collider_for;
  peg.aabb = &peg_aabb;
  g_peg_class = dCreateGeomClass(&peg);
}

GeomHandle make_geom(int cls, PegHoleCollider& collider) {
  ensure_ode_initialized();
  GeomHandle g(dCreateGeom(cls));
  const GeomData d{&collider};
  std::memcpy(dGeomGetClassData(g.get()), &d, sizeof(d));
  return g;
}

}  // namespace

void ensure_ode_initialized() {
  static std::once_flag once;
  std::call_once(once, [] {
    dInitODE2(0);
    dSetMessageHandler(&on_ode_message);
    register_classes();
  });
  // ODE's per-thread collision data (needed by every thread that collides or steps).
  thread_local bool thread_ready = false;
  if (!thread_ready) {
    dAllocateODEDataForThread(dAllocateMaskAll);
    thread_ready = true;
  }
}

std::uint64_t ode_message_count() { return g_messages.load(); }

void set_body_pose(dBodyID b, const Eigen::Isometry3d& T) {
  dMatrix3 R;
  rotation_to_ode(T.linear(), R);
  dBodySetRotation(b, R);
  dBodySetPosition(b, T.translation().x(), T.translation().y(), T.translation().z());
}

int hole_geom_class() {
  ensure_ode_initialized();
  return g_hole_class;
}
int peg_geom_class() {
  ensure_ode_initialized();
  return g_peg_class;
}

GeomHandle create_hole_geom(PegHoleCollider& collider, const Eigen::Isometry3d& O_T_H) {
  GeomHandle g = make_geom(hole_geom_class(), collider);
  dMatrix3 R;
  rotation_to_ode(O_T_H.linear(), R);
  dGeomSetRotation(g.get(), R);
  dGeomSetPosition(g.get(), O_T_H.translation().x(), O_T_H.translation().y(), O_T_H.translation().z());
  return g;
}

GeomHandle create_peg_geom(PegHoleCollider& collider) { return make_geom(peg_geom_class(), collider); }

}  // namespace sa::sim
