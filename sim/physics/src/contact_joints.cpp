#include "sa/sim/contact_joints.hpp"

#include <algorithm>
#include <cmath>

#include "sa/common/error.hpp"

namespace sa::sim {
ErpCfm contact_erp_cfm(double stiffness, double damping, double h) {
  const double d = h * stiffness + damping;
  return ErpCfm{h * stiffness / d, 1.0 / d};
}

dSurfaceParameters contact_surface(const ContactModel& model, double h) {
  const ErpCfm ec = contact_erp_cfm(model.stiffness, model.damping, h);
  dSurfaceParameters s{};
  s.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM | dContactSlip1 | dContactSlip2;
  s.mu = model.friction;
  s.slip1 = s.slip2 = model.friction_slip;
  s.soft_erp = ec.erp;
  s.soft_cfm = ec.cfm;
  return s;
}

PegHoleContacts::PegHoleContacts(dWorldID world, dBodyID peg_body, dGeomID peg_geom, dGeomID hole_geom,
                                 PegHoleCollider& collider, const ContactModel& model)
    : world_(world), body_(peg_body), peg_(peg_geom), hole_(hole_geom), collider_(collider), model_(model) {
  if (!(model_.stiffness > 0.0) || !(model_.damping >= 0.0)) {
    throw ConfigError("contact model: stiffness must be > 0 and damping >= 0");
  }
  if (!(model_.friction >= 0.0)) throw ConfigError("contact model: friction must be >= 0");
  ensure_ode_initialized();
  group_.reset(dJointGroupCreate(0));
}

void PegHoleContacts::begin_tick() noexcept {
  tick_time_ = 0.0;
  sum_force_.setZero();
  sum_moment_.setZero();
  max_depth_ = 0.0;
  max_radial_depth_ = 0.0;
  max_force_ = 0.0;
  features_ = 0;
  raw_features_ = 0;
}

int PegHoleContacts::prepare(double h) noexcept {
  const int max = std::min(kMaxContacts, model_.collider.max_contacts);
  count_ = dCollide(peg_, hole_, max, geoms_.data(), sizeof(dContactGeom));
  // dCollide(peg, hole) ran the collider; its last points carry the features, same order.
  const ContactPoint* pts = collider_.last_contacts();
  if (count_ > 0) raw_features_ |= collider_.last_raw_features();
  const dSurfaceParameters surface = contact_surface(model_, h);
  for (int i = 0; i < count_; ++i) {
    const dContactGeom& g = geoms_[static_cast<size_t>(i)];
    ContactRecord& r = records_[static_cast<size_t>(i)];
    r.point = i < collider_.last_count() ? pts[i] : ContactPoint{};
    r.position_O = to_eigen(g.pos);
    r.normal_O = to_eigen(g.normal);
    max_depth_ = std::max(max_depth_, r.point.penetration);
    if (is_radial(r.point.feature)) max_radial_depth_ = std::max(max_radial_depth_, r.point.penetration);
    features_ |= 1u << static_cast<unsigned>(r.point.feature);

    dContact c{};
    c.geom = g;
    c.surface = surface;
    c.surface.mode |= dContactFDir1;
    // First friction direction: on the bore wall the hole axis (the insertion direction:
    // the axial friction is then exactly mu N, free of the pyramid's corners); on the axial
    // faces the sliding direction. Projected on the tangent plane.
    const Eigen::Vector3d n = r.normal_O;
    const Eigen::Vector3d z(dGeomGetRotation(hole_)[2], dGeomGetRotation(hole_)[6], dGeomGetRotation(hole_)[10]);
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
    if (is_radial(r.point.feature)) {
      t = z - n * n.dot(z);
    } else {
      dVector3 vel;
      dBodyGetPointVel(body_, g.pos[0], g.pos[1], g.pos[2], vel);
      t = to_eigen(vel);
      t -= n * n.dot(t);
    }
    if (t.norm() < 1e-6) t = n.unitOrthogonal();
    t.normalize();
    c.fdir1[0] = t.x();
    c.fdir1[1] = t.y();
    c.fdir1[2] = t.z();
    dJointID j = dJointCreateContact(world_, group_.get(), &c);
    dJointAttach(j, body_, nullptr);
    dJointSetFeedback(j, &feedback_[static_cast<size_t>(i)]);
  }
  tick_contacts_ = count_;
  return count_;
}

void PegHoleContacts::finish(double h) noexcept {
  Eigen::Vector3d total = Eigen::Vector3d::Zero();
  for (int i = 0; i < count_; ++i) {
    ContactRecord& r = records_[static_cast<size_t>(i)];
    // Attached as (peg, static world): f1 is the force on the peg.
    r.force_O = to_eigen(feedback_[static_cast<size_t>(i)].f1);
    r.normal_force = r.force_O.dot(r.normal_O);
    total += r.force_O;
    sum_moment_ += h * r.position_O.cross(r.force_O);
  }
  sum_force_ += h * total;
  max_force_ = std::max(max_force_, total.norm());
  tick_time_ += h;
  mean_force_ = sum_force_ / tick_time_;
  mean_moment_ = sum_moment_ / tick_time_;
  dJointGroupEmpty(group_.get());
}

}  // namespace sa::sim
