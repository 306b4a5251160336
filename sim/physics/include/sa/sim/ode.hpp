#pragma once
// ODE (double precision) helpers: one-time library initialisation and RAII owners for ODE
// ids, in the spirit of MuJoCo's test fixtures. Destruction order matters in ODE:
// dWorldDestroy frees the world's bodies and joints, so an owner of a body or joint must be
// destroyed before the owner of its world (declare the world first in a class).
#include <cstdint>
#include <utility>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <ode/ode.h>

static_assert(sizeof(dReal) == sizeof(double), "SharedAssembly needs ODE built in double precision");

namespace sa::sim {

// dInitODE2(0) and dAllocateODEDataForThread once per process (thread-safe, idempotent);
// also registers the peg and hole geometry classes and routes ODE's non-fatal messages
// (e.g. "LCP internal error" of a degenerate contact set) to a counter: the first is logged
// as a warning, the rest only counted. Every constructor below calls it.
void ensure_ode_initialized();
// Non-fatal ODE messages since start (see ensure_ode_initialized).
std::uint64_t ode_message_count();

template <typename Id, void (*Destroy)(Id)>
class OdeHandle {
 public:
  OdeHandle() = default;
  explicit OdeHandle(Id id) : id_(id) {}
  ~OdeHandle() { reset(); }
  OdeHandle(const OdeHandle&) = delete;
  OdeHandle& operator=(const OdeHandle&) = delete;
  OdeHandle(OdeHandle&& o) noexcept : id_(std::exchange(o.id_, nullptr)) {}
  OdeHandle& operator=(OdeHandle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, nullptr);
    }
    return *this;
  }
  Id get() const { return id_; }
  explicit operator bool() const { return id_ != nullptr; }
  void reset(Id id = nullptr) {
    if (id_) Destroy(id_);
    id_ = id;
  }
  Id release() { return std::exchange(id_, nullptr); }

 private:
  Id id_ = nullptr;
};

using WorldHandle = OdeHandle<dWorldID, &dWorldDestroy>;
using SpaceHandle = OdeHandle<dSpaceID, &dSpaceDestroy>;
using BodyHandle = OdeHandle<dBodyID, &dBodyDestroy>;
using JointHandle = OdeHandle<dJointID, &dJointDestroy>;
using GeomHandle = OdeHandle<dGeomID, &dGeomDestroy>;
using JointGroupHandle = OdeHandle<dJointGroupID, &dJointGroupDestroy>;

// Conversions between ODE's arrays and Eigen (ODE rotations are 3x4 row-major).
inline Eigen::Vector3d to_eigen(const dReal* v) { return {v[0], v[1], v[2]}; }
inline Eigen::Matrix3d rotation_to_eigen(const dReal* R) {
  Eigen::Matrix3d m;
  m << R[0], R[1], R[2], R[4], R[5], R[6], R[8], R[9], R[10];
  return m;
}
inline void rotation_to_ode(const Eigen::Matrix3d& m, dMatrix3 R) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R[4 * r + c] = m(r, c);
    R[4 * r + 3] = 0.0;
  }
}
inline Eigen::Isometry3d body_pose(dBodyID b) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation_to_eigen(dBodyGetRotation(b));
  T.translation() = to_eigen(dBodyGetPosition(b));
  return T;
}
inline Eigen::Isometry3d geom_pose(dGeomID g) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation_to_eigen(dGeomGetRotation(g));
  T.translation() = to_eigen(dGeomGetPosition(g));
  return T;
}
void set_body_pose(dBodyID b, const Eigen::Isometry3d& T);

}  // namespace sa::sim
