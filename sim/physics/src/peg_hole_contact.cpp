#include "sa/sim/peg_hole_contact.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "sa/common/error.hpp"

namespace sa::sim {

namespace {

// Faces whose contacts support a resting peg over an area (every grid point of a run).
bool axial_face(ContactFeature f) { return !is_radial(f) && !is_chamfer(f); }

}  // namespace

std::string_view to_string(ContactFeature f) {
  switch (f) {
    case ContactFeature::kPegRimBoreWall: return "peg_rim_bore_wall";
    case ContactFeature::kPegRimTopSurface: return "peg_rim_top_surface";
    case ContactFeature::kPegRimHoleBottom: return "peg_rim_hole_bottom";
    case ContactFeature::kBoreRimPegSide: return "bore_rim_peg_side";
    case ContactFeature::kBoreRimPegFace: return "bore_rim_peg_face";
    case ContactFeature::kPegRimHoleChamfer: return "peg_rim_hole_chamfer";
    case ContactFeature::kBoreRimPegChamfer: return "bore_rim_peg_chamfer";
  }
  return "?";
}

PegHoleCollider::PegHoleCollider(PegGeometry peg, HoleGeometry hole, ColliderSettings settings)
    : peg_(std::move(peg)), hole_(std::move(hole)), settings_(settings) {
  auto bad = [](const std::string& what) { throw ConfigError("peg-hole collider: " + what); };
  if (settings_.max_contacts < 1 || settings_.max_contacts > 32) bad("max_contacts must be in 1..32");
  if (!(settings_.min_separation >= 0.0)) bad("min_separation must be >= 0");
  if (!(settings_.plateau_tolerance >= 0.0 && settings_.plateau_tolerance < 1.0)) bad("plateau_tolerance must be in [0, 1)");
  if (!(settings_.max_depth > 0.0)) bad("max_depth must be > 0");
  if (!(settings_.face_skin >= 0.0 && settings_.face_skin < 1e-3)) bad("face_skin must be in [0, 1 mm)");
  if (!(settings_.speculative_margin >= 0.0 && settings_.speculative_margin < 1e-3)) {
    bad("speculative_margin must be in [0, 1 mm)");
  }
  if (!(peg_.length > 0.0) || !(hole_.depth > 0.0)) bad("peg length and hole depth must be > 0");
  if (!(hole_.outer_half_x > hole_.bore.circumradius() && hole_.outer_half_y > hole_.bore.circumradius())) {
    bad("the fixture's top surface must be larger than the bore");
  }
  bore_r2_ = hole_.bore.circumradius() * hole_.bore.circumradius();
  peg_r2_ = peg_.section.circumradius() * peg_.section.circumradius();
  auto plane = [&](const Chamfer& c, double max_width, const char* what) {
    ChamferPlane cp;
    if (c.sharp()) return cp;
    if (!(c.width < max_width) || !(c.angle > 0.0 && c.angle < 0.5 * std::numbers::pi)) bad(what);
    cp.on = true;
    cp.w = c.width;
    cp.h = c.depth();
    cp.inv_len = 1.0 / std::hypot(cp.w, cp.h);
    return cp;
  };
  peg_chamfer_ = plane(peg_.tip_chamfer, peg_.section.inradius(), "the peg chamfer must be narrower than the peg");
  hole_chamfer_ = plane(hole_.mouth_chamfer, std::min(hole_.outer_half_x, hole_.outer_half_y) - hole_.bore.circumradius(),
                        "the hole chamfer must fit on the top surface");
  if (peg_chamfer_.h >= peg_.length || hole_chamfer_.h >= hole_.depth) bad("a chamfer is deeper than its part");
  const double skin = settings_.face_skin;
  // The fixture around the mouth: top surface (z <= 0, with the skin), chamfer, bore wall (s >= 0).
  hole_meridian_.add({0.0, 1.0}, skin, ContactFeature::kPegRimTopSurface, true);
  if (hole_chamfer_.on) {
    const ChamferPlane& c = hole_chamfer_;
    hole_meridian_.add(Eigen::Vector2d(-c.h, c.w) * c.inv_len, -c.h * c.w * c.inv_len, ContactFeature::kPegRimHoleChamfer, false);
  }
  hole_meridian_.add({-1.0, 0.0}, 0.0, ContactFeature::kPegRimBoreWall, false);
  // The peg around its tip: tip face (z <= 0, with the skin), chamfer, side wall (s <= 0).
  peg_meridian_.add({0.0, 1.0}, skin, ContactFeature::kBoreRimPegFace, true);
  if (peg_chamfer_.on) {
    const ChamferPlane& c = peg_chamfer_;
    peg_meridian_.add(Eigen::Vector2d(c.h, c.w) * c.inv_len, -c.h * c.w * c.inv_len, ContactFeature::kBoreRimPegChamfer, false);
  }
  peg_meridian_.add({1.0, 0.0}, 0.0, ContactFeature::kBoreRimPegSide, false);
  // "0 keeps a sharp edge": only a chamfer's edges are rounded.
  if (!(hole_.edge_radius >= 0.0) || !(peg_.edge_radius >= 0.0)) bad("edge radii must be >= 0");
  // Both roundings' tangent lengths must fit on the chamfer face (length w / cos a).
  auto fits = [](const Chamfer& c, double rho) {
    return rho * (std::tan(0.5 * c.angle) + std::tan(0.25 * std::numbers::pi - 0.5 * c.angle)) < c.width / std::cos(c.angle);
  };
  if (hole_chamfer_.on && !fits(hole_.mouth_chamfer, hole_.edge_radius)) bad("the hole's edge radius does not fit on its chamfer");
  if (peg_chamfer_.on && !fits(peg_.tip_chamfer, peg_.edge_radius)) bad("the peg's edge radius does not fit on its chamfer");
  hole_meridian_.finish(hole_chamfer_.on ? hole_.edge_radius : 0.0);
  peg_meridian_.finish(peg_chamfer_.on ? peg_.edge_radius : 0.0);
  // Below these heights the end face, the chamfer and their rounded corners are farther than
  // any contact reaches (wall / side only): the chamfer's depth plus a margin of the largest
  // distances involved.
  const double reach = 2e-3 + settings_.speculative_margin + skin;
  hole_wall_only_z_ = -(hole_chamfer_.h + 4.0 * hole_meridian_.rho + reach);
  peg_side_only_z_ = -(peg_chamfer_.h + 4.0 * peg_meridian_.rho + reach);
  // The peg's rims: the tip face's edge, and with a chamfer the side wall's lower edge. The
  // bore's: the top surface's edge, and with a chamfer the bore wall's upper edge. A rounded
  // edge's rim is its arc's centre (the corner of the solid shrunk by rho, without the skin)
  // with radius rho: exact for every contact normal within the arc's range (a sharp corner's
  // point would stand out of the rounded surface).
  auto centres = [](Meridian m) {
    for (int i = 0; i < m.count; ++i) {
      if (m.faces[static_cast<size_t>(i)].axial) m.faces[static_cast<size_t>(i)].offset = 0.0;
    }
    m.finish(m.rho);
    return m;
  };
  const Meridian peg_geo = centres(peg_meridian_), hole_geo = centres(hole_meridian_);
  const Eigen::Vector2d peg_tip = peg_geo.corners[0];
  add_ring(peg_.section.offset(peg_tip.x()), peg_tip.y(), peg_geo.rho, true);
  if (peg_chamfer_.on) {
    const Eigen::Vector2d peg_side = peg_geo.corners[1];
    add_ring(peg_.section.offset(peg_side.x()), peg_side.y(), peg_geo.rho, true);
  }
  const Eigen::Vector2d hole_top = hole_geo.corners[0];
  add_ring(hole_.bore.offset(hole_top.x()), hole_top.y(), hole_geo.rho, false);
  if (hole_chamfer_.on) {
    const Eigen::Vector2d hole_wall = hole_geo.corners[1];
    add_ring(hole_.bore.offset(hole_wall.x()), hole_wall.y(), hole_geo.rho, false);
  }
  size_t samples = 0;
  for (const Ring& r : rings_) samples += r.evals.size();
  candidates_.reserve(4 * samples + 16);
  order_.reserve(candidates_.capacity());
}

void PegHoleCollider::add_ring(const Profile& profile, double z, double rho, bool peg) {
  Ring r;
  r.profile = profile;
  r.z = z;
  r.rho = rho;
  r.peg = peg;
  r.evals.resize(profile.samples().size());
  const auto& s = profile.samples();
  const int n = static_cast<int>(s.size());
  const int fine = std::max(1, n / 8);
  r.grid.assign(s.size(), 0);
  for (int k = 0; k < n; ++k) {
    if (profile.is_polygon()) {
      r.grid[static_cast<size_t>(k)] = s[static_cast<size_t>(k)].vertex ? 3 : 0;
    } else {
      r.grid[static_cast<size_t>(k)] = static_cast<std::uint8_t>((k % fine == 0 ? 1 : 0) | (k % (2 * fine) == 0 ? 2 : 0));
    }
  }
  rings_.push_back(std::move(r));
}

void PegHoleCollider::Meridian::add(const Eigen::Vector2d& n, double offset, ContactFeature f, bool axial) {
  faces[static_cast<size_t>(count++)] = Face{n, offset, f, axial};
}

void PegHoleCollider::Meridian::finish(double radius) {
  rho = radius;
  // Corners of the set shrunk by rho: n_k . c = offset_k - rho for two consecutive faces.
  for (int k = 0; k + 1 < count; ++k) {
    const Face& a = faces[static_cast<size_t>(k)];
    const Face& b = faces[static_cast<size_t>(k + 1)];
    Eigen::Matrix2d A;
    A << a.n.transpose(), b.n.transpose();
    corners[static_cast<size_t>(k)] = A.inverse() * Eigen::Vector2d(a.offset - rho, b.offset - rho);
  }
}

// Depth of p in the solid = (the set shrunk by rho) grown by rho: inside the shrunk set the
// least face depth; outside it rho minus the distance to its nearest point (a face foot or a
// corner), along the direction from that point (the rounded edge's normal). Outside the
// solid the depth is minus the distance to it (rho = 0: to the sharp set).
PegHoleCollider::Meridian::Hit PegHoleCollider::Meridian::eval(const Eigen::Vector2d& p) const noexcept {
  Hit h;
  std::array<double, 3> d{};
  int k_min = 0;
  for (int i = 0; i < count; ++i) {
    d[static_cast<size_t>(i)] = faces[static_cast<size_t>(i)].offset - faces[static_cast<size_t>(i)].n.dot(p);
    if (d[static_cast<size_t>(i)] < d[static_cast<size_t>(k_min)]) k_min = i;
  }
  auto from_face = [&](int i) {
    const Face& f = faces[static_cast<size_t>(i)];
    h.hit = d[static_cast<size_t>(i)] > 0.0;
    h.depth = d[static_cast<size_t>(i)];
    h.normal = f.n;
    h.feature = f.feature;
  };
  bool inside_shrunk = true;
  for (int i = 0; i < count; ++i) inside_shrunk = inside_shrunk && d[static_cast<size_t>(i)] >= rho;
  if (inside_shrunk) {
    from_face(k_min);
  } else {
    double best = std::numeric_limits<double>::infinity();
    int best_face = -1, best_corner = -1;
    for (int i = 0; i < count; ++i) {
      const double e = d[static_cast<size_t>(i)] - rho;
      if (e >= 0.0) continue;
      const Eigen::Vector2d q = p + e * faces[static_cast<size_t>(i)].n;  // foot on the shrunk line
      bool on_set = true;
      for (int j = 0; j < count && on_set; ++j) {
        if (j != i) on_set = faces[static_cast<size_t>(j)].offset - faces[static_cast<size_t>(j)].n.dot(q) >= rho - 1e-12;
      }
      if (on_set && -e < best) {
        best = -e;
        best_face = i;
      }
    }
    for (int k = 0; k + 1 < count; ++k) {
      const double dist = (p - corners[static_cast<size_t>(k)]).norm();
      if (dist < best) {
        best = dist;
        best_face = -1;
        best_corner = k;
      }
    }
    if (best_face >= 0) {
      from_face(best_face);
    } else {
      const Eigen::Vector2d c = corners[static_cast<size_t>(best_corner)];
      h.depth = rho - best;
      h.hit = h.depth > 0.0;
      h.normal = best > 1e-15 ? Eigen::Vector2d((p - c) / best) : faces[static_cast<size_t>(best_corner)].n;
      // Named after the non-axial face of the corner (the chamfer, or the wall without one).
      const Face& a = faces[static_cast<size_t>(best_corner)];
      const Face& b = faces[static_cast<size_t>(best_corner + 1)];
      h.feature = a.axial ? b.feature : a.feature;
    }
  }
  // The skin: axial faces engage face_skin early.
  for (int i = 0; i < count; ++i) {
    if (faces[static_cast<size_t>(i)].axial && faces[static_cast<size_t>(i)].feature == h.feature) h.skin = faces[static_cast<size_t>(i)].offset;
  }
  h.geometric = std::max(0.0, h.depth - h.skin);
  return h;
}

// A peg edge point against the fixture: the top surface (z = 0, beyond the mouth chamfer),
// the chamfer, the bore wall (hole_meridian_) and the bottom. It leaves through the nearest
// face (geometric depths); the axial faces carry the skin.
PegHoleCollider::Eval PegHoleCollider::eval_peg_rim(const Eigen::Isometry3d& H_T_P, const Profile::Sample& s, double z,
                                                    double rho) const noexcept {
  Eval e;
  const double skin = settings_.face_skin;
  const double margin = settings_.speculative_margin;
  const Eigen::Vector3d p = H_T_P * Eigen::Vector3d(s.point.x(), s.point.y(), z);  // the rim (its arc's centre)
  if (p.z() >= skin + rho + margin || p.z() <= -(hole_.depth + hole_.base_thickness)) return e;
  if (std::abs(p.x()) > hole_.outer_half_x || std::abs(p.y()) > hole_.outer_half_y) return e;
  // Fast reject (most samples of a peg in the bore): over the bore, farther than the
  // speculative margin from its wall and its bottom.
  if (p.z() >= -hole_.depth + skin + rho + margin && inside_bore_fast(p.x(), p.y(), margin + rho)) return e;
  // Polygon bores: separation from the most violated face (a peg corner in a bore corner
  // presses on faces, and its neighbours on the peg's edges supply the other face).
  Eigen::Vector2d n2;
  const double sd = hole_.bore.face_distance(p.head<2>(), &n2);
  auto axial = [&](ContactFeature f, double geometric) {
    e.hit = true;
    e.feature = f;
    e.depth = geometric + skin;
    e.penetration = std::max(0.0, geometric);
    e.normal = Eigen::Vector3d::UnitZ();
    e.position = p - rho * e.normal;
  };
  if (sd < 0.0 && p.z() < -hole_.depth + skin + rho + margin) {
    // Over the bore at the bottom: only the bottom is material.
    axial(ContactFeature::kPegRimHoleBottom, -hole_.depth - p.z() + rho);
    if (e.depth <= -margin) e = Eval{};
    return e;
  }
  if (sd < -(margin + rho)) return e;
  if (p.z() < -hole_.depth) {
    // In the wall column below the bottom's level (a peg pushed through the bottom).
    axial(ContactFeature::kPegRimHoleBottom, -hole_.depth - p.z() + rho);
    return e;
  }
  // Deep in the bore only the wall is near (most samples of a peg in the bore).
  Meridian::Hit m;
  if (p.z() < hole_wall_only_z_) {
    m.depth = sd;
    m.normal = Eigen::Vector2d(-1.0, 0.0);
    m.feature = ContactFeature::kPegRimBoreWall;
  } else {
    m = hole_meridian_.eval(Eigen::Vector2d(sd, p.z()));
  }
  const double depth = m.depth + rho;
  if (!(depth > -margin)) return e;
  e.hit = true;
  e.feature = m.feature;
  e.depth = depth;
  e.penetration = std::max(0.0, depth - m.skin);
  e.normal = Eigen::Vector3d(m.normal.x() * n2.x(), m.normal.x() * n2.y(), m.normal.y());
  e.position = p - rho * e.normal;
  return e;
}

// A bore rim (height z in H, its arc's centre) against the peg: its tip face (with skin),
// tip chamfer and side wall (peg_meridian_).
PegHoleCollider::Eval PegHoleCollider::eval_bore_rim(const Eigen::Isometry3d& H_T_P, const Eigen::Isometry3d& P_T_H,
                                                     const Profile::Sample& s, double z, double rho) const noexcept {
  Eval e;
  const double margin = settings_.speculative_margin;
  const Eigen::Vector3d b(s.point.x(), s.point.y(), z);
  const Eigen::Vector3d bp = P_T_H * b;
  if (bp.z() >= settings_.face_skin + rho + margin || bp.z() <= -peg_.length) return e;
  if (!inside_peg_fast(bp.x(), bp.y(), margin + rho)) return e;
  Eigen::Vector2d m2;
  const double sd = peg_.section.signed_distance(bp.head<2>(), &m2);
  if (sd >= margin + rho) return e;
  // Far up the peg's side only the side is near (the bore's rims along a peg in the bore).
  Meridian::Hit m;
  if (bp.z() < peg_side_only_z_) {
    m.depth = -sd;
    m.normal = Eigen::Vector2d(1.0, 0.0);
    m.feature = ContactFeature::kBoreRimPegSide;
  } else {
    m = peg_meridian_.eval(Eigen::Vector2d(sd, bp.z()));
  }
  const double depth = m.depth + rho;
  if (!(depth > -margin)) return e;
  e.hit = true;
  e.feature = m.feature;
  e.depth = depth;
  e.penetration = std::max(0.0, depth - m.skin);
  // The peg moves against its own outward normal to separate.
  e.normal = -(H_T_P.linear() * Eigen::Vector3d(m.normal.x() * m2.x(), m.normal.x() * m2.y(), m.normal.y()));
  e.position = b - rho * e.normal;
  return e;
}

// Quick rejections matching the first tests of the eval functions.
bool PegHoleCollider::maybe_peg_rim(const Eigen::Isometry3d& H_T_P, const Profile::Sample& s, double zp,
                                    double rho) const noexcept {
  const Eigen::Matrix3d& R = H_T_P.linear();
  const Eigen::Vector3d& t = H_T_P.translation();
  const double x = R(0, 0) * s.point.x() + R(0, 1) * s.point.y() + R(0, 2) * zp + t.x();
  const double y = R(1, 0) * s.point.x() + R(1, 1) * s.point.y() + R(1, 2) * zp + t.y();
  const double z = R(2, 0) * s.point.x() + R(2, 1) * s.point.y() + R(2, 2) * zp + t.z();
  const double m = settings_.speculative_margin;
  if (z >= settings_.face_skin + rho + m) return false;
  return !(z >= -hole_.depth + settings_.face_skin + rho + m && inside_bore_fast(x, y, m + rho));
}

bool PegHoleCollider::maybe_bore_rim(const Eigen::Isometry3d& P_T_H, const Profile::Sample& s, double zh,
                                     double rho) const noexcept {
  const Eigen::Matrix3d& R = P_T_H.linear();
  const Eigen::Vector3d& t = P_T_H.translation();
  const double x = R(0, 0) * s.point.x() + R(0, 1) * s.point.y() + R(0, 2) * zh + t.x();
  const double y = R(1, 0) * s.point.x() + R(1, 1) * s.point.y() + R(1, 2) * zh + t.y();
  const double z = R(2, 0) * s.point.x() + R(2, 1) * s.point.y() + R(2, 2) * zh + t.z();
  if (z >= settings_.face_skin + rho + settings_.speculative_margin || z <= -peg_.length) return false;
  return inside_peg_fast(x, y, settings_.speculative_margin + rho);
}

// Cheap interior tests (no square root, no normal): circles by squared radius, polygons by
// their face lines.
bool PegHoleCollider::inside_bore_fast(double x, double y, double shrink) const noexcept {
  const Profile& b = hole_.bore;
  if (!b.is_polygon()) {
    const double r = b.circumradius() - shrink;
    return x * x + y * y < (shrink == 0.0 ? bore_r2_ : r * r);
  }
  const auto& n = b.face_normals();
  const auto& o = b.face_offsets();
  for (size_t i = 0; i < n.size(); ++i) {
    if (n[i].x() * x + n[i].y() * y >= o[i] - shrink) return false;
  }
  return true;
}

bool PegHoleCollider::inside_peg_fast(double x, double y, double grow) const noexcept {
  const Profile& b = peg_.section;
  if (!b.is_polygon()) {
    const double r = b.circumradius() + grow;
    return x * x + y * y < (grow == 0.0 ? peg_r2_ : r * r);
  }
  const auto& n = b.face_normals();
  const auto& o = b.face_offsets();
  for (size_t i = 0; i < n.size(); ++i) {
    if (n[i].x() * x + n[i].y() * y >= o[i] + grow) return false;
  }
  return true;
}

void PegHoleCollider::push_candidate(const Eval& e) noexcept {
  if (candidates_.size() < candidates_.capacity()) candidates_.push_back(e);
}

template <typename EvalAt>
void PegHoleCollider::reduce_ring(const std::vector<Eval>& ring, const Profile& profile, const std::vector<std::uint8_t>& grid,
                                  EvalAt&& eval_at) noexcept {
  const int n = static_cast<int>(ring.size());
  // Indices stay within (-n, 2n): wrap without a division.
  auto wrap = [n](int i) { return i >= n ? i - n : (i < 0 ? i + n : i); };
  auto same = [&](int i, int j) {
    const Eval& a = ring[static_cast<size_t>(i)];
    const Eval& b = ring[static_cast<size_t>(j)];
    return a.hit == b.hit && (!a.hit || a.feature == b.feature);
  };
  int start = -1;
  for (int i = 0; i < n; ++i) {
    if (!same(i, i == 0 ? n - 1 : i - 1)) {
      start = i;
      break;
    }
  }
  if (start < 0) {
    if (ring[0].hit) reduce_run(RingRun{ring, grid, n, 0, n, true}, profile, eval_at);
    return;
  }
  int i = 0;
  while (i < n) {
    const int k = wrap(start + i);
    if (!ring[static_cast<size_t>(k)].hit) {
      ++i;
      continue;
    }
    int len = 1;
    while (i + len < n && same(wrap(start + i + len), k)) ++len;
    reduce_run(RingRun{ring, grid, n, k, len, false}, profile, eval_at);
    i += len;
  }
}

// Support points are material points on a fixed grid (circle: every 45 deg, every 90 deg
// for a run around most of the ring; polygon: the corners), so that a flat contact's
// support does not jump between ticks when its depths change by nanometres (that made
// resting contact chatter).
template <typename EvalAt>
void PegHoleCollider::reduce_run(const RingRun& r, const Profile& profile, EvalAt& eval_at) noexcept {
  int jmax = 0;
  for (int j = 1; j < r.len; ++j) {
    if (r.at(j).depth > r.at(jmax).depth) jmax = j;
  }
  const double dmax = r.at(jmax).depth;
  if (dmax <= 0.0) {
    // Speculative only (not touching yet): the nearest point; for an axial face the grid
    // points too, so that a face approached flat is held at more than one point.
    push_candidate(r.at(jmax));
    if (axial_face(r.at(jmax).feature)) {
      const bool coarse_grid = r.coarse();
      for (int j = 0; j < r.len; ++j) {
        if (r.on_grid(j, coarse_grid) && j != jmax) push_candidate(r.at(j));
      }
    }
    return;
  }
  const double band = (1.0 - settings_.plateau_tolerance) * dmax;
  // Plateau around the deepest sample.
  int lo = jmax, hi = jmax;
  while ((r.full ? hi - lo + 1 < r.len : lo > 0) && r.at(lo - 1).depth >= band) --lo;
  while ((r.full ? hi - lo + 1 < r.len : hi < r.len - 1) && r.at(hi + 1).depth >= band) ++hi;
  push_supports(r, !profile.is_polygon(), refine_deepest(r, profile, jmax, eval_at), lo, hi, dmax);
}

// The run's deepest sample, refined on the exact curve for circles.
template <typename EvalAt>
PegHoleCollider::Eval PegHoleCollider::refine_deepest(const RingRun& r, const Profile& profile, int jmax,
                                                      EvalAt& eval_at) const noexcept {
  Eval deepest = r.at(jmax);
  const bool circle = !profile.is_polygon();
  const bool has_neighbours = r.full || (jmax > 0 && jmax < r.len - 1);
  if (circle && has_neighbours && r.len >= 3) {
    const double dparam = 2.0 * std::numbers::pi / r.n;
    const double dm = r.at(jmax - 1).depth, d0 = r.at(jmax).depth, dp = r.at(jmax + 1).depth;
    const double curv = dm - 2.0 * d0 + dp;
    if (curv < 0.0) {
      const double delta = std::clamp(0.5 * (dm - dp) / curv, -1.0, 1.0);
      const double param = profile.samples()[static_cast<size_t>(r.index(jmax))].param + delta * dparam;
      const Eval e = eval_at(profile.sample_at(param));
      if (e.hit && e.feature == deepest.feature && e.depth >= d0) deepest = e;
    }
  }
  return deepest;
}

// The candidates of a touching run with plateau [lo, hi] around its deepest point.
void PegHoleCollider::push_supports(const RingRun& r, bool circle, const Eval& deepest, int lo, int hi,
                                    double dmax) noexcept {
  const double tol = settings_.plateau_tolerance;
  // Radial and chamfer contacts are lines along the wall; axial faces support over an area.
  const bool radial = is_radial(deepest.feature) || is_chamfer(deepest.feature);
  // On a circle a short plateau of a radial contact is one conformal contact (peg and bore
  // of nearly equal radius): grid points on it would add near-parallel, redundant rows.
  const bool conformal = circle && radial && hi - lo < r.n / 18;
  // An axial face (with its skin) supports the peg wherever the run touches it: every grid
  // point of the run, so that a resting face has a support that does not rock.
  if (!radial) {
    lo = 0;
    hi = r.len - 1;
  }
  const bool coarse = r.coarse();
  double grid_depth = 0.0;
  int grid_points = 0;
  if (!conformal) {
    for (int j = lo; j <= hi; ++j) {
      if (r.on_grid(j, coarse)) {
        push_candidate(r.at(j));
        grid_depth = std::max(grid_depth, r.at(j).depth);
        ++grid_points;
      }
    }
  }
  // The deepest point unless the grid already carries the plateau's depth (flat contact).
  if (grid_points == 0 || deepest.depth > (1.0 + tol) * grid_depth) push_candidate(deepest);
  // The extremes of the contact region: a face's run ends (a crescent's horns reach beyond
  // the grid), a polygon wall plateau's ends (a flat face on a flat wall).
  if (!radial && !r.full) {
    push_candidate(r.at(0));
    push_candidate(r.at(r.len - 1));
  } else if (radial && !circle && lo != hi) {
    push_candidate(r.at(lo));
    push_candidate(r.at(hi));
  }
  // Polygon corners beside the plateau that still carry half the depth (a slightly
  // inclined flat contact).
  if (!circle) {
    for (int j = 0; j < r.len; ++j) {
      if ((j < lo || j > hi) && r.on_grid(j, coarse) && r.at(j).depth >= 0.5 * dmax) push_candidate(r.at(j));
    }
  }
}

int PegHoleCollider::collide(const Eigen::Isometry3d& H_T_P, ContactPoint* out, int capacity) noexcept {
  last_count_ = run(H_T_P, std::min(capacity, static_cast<int>(last_.size())));
  for (int i = 0; i < last_count_; ++i) out[i] = last_[static_cast<size_t>(i)];
  return last_count_;
}

int PegHoleCollider::run(const Eigen::Isometry3d& H_T_P, int capacity) noexcept {
  ContactPoint* out = last_.data();
  candidates_.clear();
  last_raw_features_ = 0;
  const int cap = std::min(capacity, settings_.max_contacts);
  if (cap <= 0) return 0;

  // Broad test: the lowest point of the peg must be below the top surface (and its skin and
  // speculative margin).
  const Eigen::Vector3d axis = H_T_P.linear().col(2);
  const double zc = H_T_P.translation().z();
  const double spread = peg_.section.circumradius() * std::sqrt(std::max(0.0, 1.0 - axis.z() * axis.z()));
  const double zmin = std::min(zc, zc - peg_.length * axis.z()) - spread;
  if (zmin >= settings_.face_skin + settings_.speculative_margin) return 0;

  const Eigen::Isometry3d P_T_H = H_T_P.inverse();
  // Misses (most samples) only clear the flag: no full Eval is built for them.
  for (Ring& ring : rings_) {
    const auto& samples = ring.profile.samples();
    for (size_t k = 0; k < samples.size(); ++k) {
      Eval& e = ring.evals[k];
      if (ring.peg ? maybe_peg_rim(H_T_P, samples[k], ring.z, ring.rho) : maybe_bore_rim(P_T_H, samples[k], ring.z, ring.rho)) {
        e = ring.peg ? eval_peg_rim(H_T_P, samples[k], ring.z, ring.rho)
                     : eval_bore_rim(H_T_P, P_T_H, samples[k], ring.z, ring.rho);
      } else {
        e.hit = false;
      }
      if (e.hit && e.depth > settings_.max_depth) {
        e.hit = false;
        ++ignored_deep_;
      }
      if (e.hit && e.depth > 0.0) last_raw_features_ |= 1u << static_cast<unsigned>(e.feature);
    }
  }
  for (const Ring& ring : rings_) {
    const double z = ring.z, rho = ring.rho;
    if (ring.peg) {
      reduce_ring(ring.evals, ring.profile, ring.grid,
                  [&](const Profile::Sample& s) { return eval_peg_rim(H_T_P, s, z, rho); });
    } else {
      reduce_ring(ring.evals, ring.profile, ring.grid,
                  [&](const Profile::Sample& s) { return eval_bore_rim(H_T_P, P_T_H, s, z, rho); });
    }
  }
  if (candidates_.empty()) return 0;

  order_.clear();
  for (size_t i = 0; i < candidates_.size(); ++i) order_.push_back(static_cast<int>(i));
  // Deepest geometric penetration first (face contacts resting in their skin have none), then
  // the constraint depth.
  std::sort(order_.begin(), order_.end(), [&](int a, int b) {
    const Eval& x = candidates_[static_cast<size_t>(a)];
    const Eval& y = candidates_[static_cast<size_t>(b)];
    if (x.penetration != y.penetration) return x.penetration > y.penetration;
    return x.depth > y.depth;
  });
  const double sep2 = settings_.min_separation * settings_.min_separation;
  int count = 0;
  for (int idx : order_) {
    const Eval& c = candidates_[static_cast<size_t>(idx)];
    if (c.depth > settings_.max_depth) continue;
    bool merged = false;
    for (int j = 0; j < count && !merged; ++j) merged = (out[j].position - c.position).squaredNorm() < sep2;
    if (merged) continue;
    out[count++] = ContactPoint{c.position, c.normal, c.depth, c.penetration, c.feature};
    if (count == cap) break;
  }
  return count;
}

}  // namespace sa::sim
