#include "sa/sim/peg_hole_contact.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "sa/common/error.hpp"

namespace sa::sim {

std::string_view to_string(ContactFeature f) {
  switch (f) {
    case ContactFeature::kPegRimBoreWall: return "peg_rim_bore_wall";
    case ContactFeature::kPegRimTopSurface: return "peg_rim_top_surface";
    case ContactFeature::kPegRimHoleBottom: return "peg_rim_hole_bottom";
    case ContactFeature::kBoreRimPegSide: return "bore_rim_peg_side";
    case ContactFeature::kBoreRimPegFace: return "bore_rim_peg_face";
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
  if (!(peg_.length > 0.0) || !(hole_.depth > 0.0)) bad("peg length and hole depth must be > 0");
  if (!(hole_.outer_half_x > hole_.bore.circumradius() && hole_.outer_half_y > hole_.bore.circumradius())) {
    bad("the fixture's top surface must be larger than the bore");
  }
  bore_r2_ = hole_.bore.circumradius() * hole_.bore.circumradius();
  peg_r2_ = peg_.section.circumradius() * peg_.section.circumradius();
  ring_a_.resize(peg_.section.samples().size());
  ring_b_.resize(hole_.bore.samples().size());
  auto make_grid = [](const Profile& p) {
    const auto& s = p.samples();
    const int n = static_cast<int>(s.size());
    const int fine = std::max(1, n / 8);
    std::vector<std::uint8_t> g(s.size(), 0);
    for (int k = 0; k < n; ++k) {
      if (p.is_polygon()) {
        g[static_cast<size_t>(k)] = s[static_cast<size_t>(k)].vertex ? 3 : 0;
      } else {
        g[static_cast<size_t>(k)] = static_cast<std::uint8_t>((k % fine == 0 ? 1 : 0) | (k % (2 * fine) == 0 ? 2 : 0));
      }
    }
    return g;
  };
  grid_a_ = make_grid(peg_.section);
  grid_b_ = make_grid(hole_.bore);
  candidates_.reserve(4 * (ring_a_.size() + ring_b_.size()) + 16);
  order_.reserve(candidates_.capacity());
}

// A peg edge point against the fixture: the top surface (z = 0, outside the bore), the
// bore wall and the bottom. It leaves through the nearest face (geometric depths); the axial
// faces carry the skin.
PegHoleCollider::Eval PegHoleCollider::eval_peg_rim(const Eigen::Isometry3d& H_T_P,
                                                    const Profile::Sample& s) const noexcept {
  Eval e;
  const double skin = settings_.face_skin;
  const Eigen::Vector3d p = H_T_P * Eigen::Vector3d(s.point.x(), s.point.y(), 0.0);
  if (p.z() >= skin || p.z() <= -(hole_.depth + hole_.base_thickness)) return e;
  if (std::abs(p.x()) > hole_.outer_half_x || std::abs(p.y()) > hole_.outer_half_y) return e;
  // Fast reject (most samples of a peg in the bore): over the bore and above its bottom.
  if (p.z() >= -hole_.depth + skin && inside_bore_fast(p.x(), p.y())) return e;
  // Polygon bores: separation from the most violated face (a peg corner in a bore corner
  // presses on faces, and its neighbours on the peg's edges supply the other face).
  Eigen::Vector2d n2;
  const double sd = hole_.bore.face_distance(p.head<2>(), &n2);
  e.position = p;
  auto axial = [&](ContactFeature f, double geometric) {
    e.hit = true;
    e.feature = f;
    e.depth = geometric + skin;
    e.penetration = std::max(0.0, geometric);
    e.normal = Eigen::Vector3d::UnitZ();
  };
  if (sd < 0.0) {
    // Over the bore: only the bottom is material.
    if (p.z() < -hole_.depth + skin) axial(ContactFeature::kPegRimHoleBottom, -hole_.depth - p.z());
    return e;
  }
  // In the wall column: up through the top surface (or, below the bottom, through the
  // bottom) or sideways into the bore. Above the top surface only the skin can touch.
  const bool below_bottom = p.z() < -hole_.depth;
  const double up = below_bottom ? -hole_.depth - p.z() : -p.z();
  if (p.z() >= 0.0 || up < sd) {
    axial(below_bottom ? ContactFeature::kPegRimHoleBottom : ContactFeature::kPegRimTopSurface, up);
  } else {
    e.hit = true;
    e.feature = ContactFeature::kPegRimBoreWall;
    e.depth = e.penetration = sd;
    e.normal = Eigen::Vector3d(-n2.x(), -n2.y(), 0.0);
  }
  return e;
}

// A bore mouth edge point against the peg: the peg's tip face (with skin) and side wall.
PegHoleCollider::Eval PegHoleCollider::eval_bore_rim(const Eigen::Isometry3d& H_T_P, const Eigen::Isometry3d& P_T_H,
                                                     const Profile::Sample& s) const noexcept {
  Eval e;
  const double skin = settings_.face_skin;
  const Eigen::Vector3d b(s.point.x(), s.point.y(), 0.0);
  const Eigen::Vector3d bp = P_T_H * b;
  if (bp.z() >= skin || bp.z() <= -peg_.length) return e;
  if (!inside_peg_fast(bp.x(), bp.y())) return e;
  Eigen::Vector2d m2;
  const double sd = peg_.section.signed_distance(bp.head<2>(), &m2);
  if (sd >= 0.0) return e;
  const double face = -bp.z();
  const double side = -sd;
  e.hit = true;
  e.position = b;
  if (bp.z() >= 0.0 || face < side) {
    e.feature = ContactFeature::kBoreRimPegFace;
    e.depth = face + skin;
    e.penetration = std::max(0.0, face);
    e.normal = -H_T_P.linear().col(2);
  } else {
    e.feature = ContactFeature::kBoreRimPegSide;
    e.depth = e.penetration = side;
    e.normal = H_T_P.linear() * Eigen::Vector3d(-m2.x(), -m2.y(), 0.0);
  }
  return e;
}

// Quick rejections matching the first tests of the eval functions.
bool PegHoleCollider::maybe_peg_rim(const Eigen::Isometry3d& H_T_P, const Profile::Sample& s) const noexcept {
  const Eigen::Matrix3d& R = H_T_P.linear();
  const Eigen::Vector3d& t = H_T_P.translation();
  const double x = R(0, 0) * s.point.x() + R(0, 1) * s.point.y() + t.x();
  const double y = R(1, 0) * s.point.x() + R(1, 1) * s.point.y() + t.y();
  const double z = R(2, 0) * s.point.x() + R(2, 1) * s.point.y() + t.z();
  if (z >= settings_.face_skin) return false;
  return !(z >= -hole_.depth + settings_.face_skin && inside_bore_fast(x, y));
}

bool PegHoleCollider::maybe_bore_rim(const Eigen::Isometry3d& P_T_H, const Profile::Sample& s) const noexcept {
  const Eigen::Matrix3d& R = P_T_H.linear();
  const Eigen::Vector3d& t = P_T_H.translation();
  const double x = R(0, 0) * s.point.x() + R(0, 1) * s.point.y() + t.x();
  const double y = R(1, 0) * s.point.x() + R(1, 1) * s.point.y() + t.y();
  const double z = R(2, 0) * s.point.x() + R(2, 1) * s.point.y() + t.z();
  if (z >= settings_.face_skin || z <= -peg_.length) return false;
  return inside_peg_fast(x, y);
}

// Cheap interior tests (no square root, no normal): circles by squared radius, polygons by
// their face lines.
bool PegHoleCollider::inside_bore_fast(double x, double y) const noexcept {
  const Profile& b = hole_.bore;
  if (!b.is_polygon()) return x * x + y * y < bore_r2_;
  const auto& n = b.face_normals();
  const auto& o = b.face_offsets();
  for (size_t i = 0; i < n.size(); ++i) {
    if (n[i].x() * x + n[i].y() * y >= o[i]) return false;
  }
  return true;
}

bool PegHoleCollider::inside_peg_fast(double x, double y) const noexcept {
  const Profile& b = peg_.section;
  if (!b.is_polygon()) return x * x + y * y < peg_r2_;
  const auto& n = b.face_normals();
  const auto& o = b.face_offsets();
  for (size_t i = 0; i < n.size(); ++i) {
    if (n[i].x() * x + n[i].y() * y >= o[i]) return false;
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
  const double tol = settings_.plateau_tolerance;
  const bool circle = !profile.is_polygon();
  const double dparam = circle ? 2.0 * std::numbers::pi / n : 0.0;
  // Support points are material points on a fixed grid (circle: every 45 deg, every 90 deg
  // for a run around most of the ring; polygon: the corners), so that a flat contact's
  // support does not jump between ticks when its depths change by nanometres (that made
  // resting contact chatter). grid[k]: bit 0 fine grid, bit 1 coarse grid.
  auto on_grid = [&](int k, bool coarse) { return (grid[static_cast<size_t>(k)] & (coarse ? 2 : 1)) != 0; };

  auto process_run = [&](int begin, int len, bool full) {
    auto index = [&](int j) { return wrap(begin + j); };
    auto at = [&](int j) -> const Eval& { return ring[static_cast<size_t>(index(j))]; };
    int jmax = 0;
    for (int j = 1; j < len; ++j) {
      if (at(j).depth > at(jmax).depth) jmax = j;
    }
    const double dmax = at(jmax).depth;
    const double band = (1.0 - tol) * dmax;
    // Plateau around the deepest sample.
    int lo = jmax, hi = jmax;
    while ((full ? hi - lo + 1 < len : lo > 0) && at(lo - 1).depth >= band) --lo;
    while ((full ? hi - lo + 1 < len : hi < len - 1) && at(hi + 1).depth >= band) ++hi;

    // Deepest point, refined on the exact curve for circles.
    Eval deepest = at(jmax);
    const bool has_neighbours = full || (jmax > 0 && jmax < len - 1);
    if (circle && has_neighbours && len >= 3) {
      const double dm = at(jmax - 1).depth, d0 = dmax, dp = at(jmax + 1).depth;
      const double curv = dm - 2.0 * d0 + dp;
      if (curv < 0.0) {
        const double delta = std::clamp(0.5 * (dm - dp) / curv, -1.0, 1.0);
        const double param = profile.samples()[static_cast<size_t>(index(jmax))].param + delta * dparam;
        const Eval r = eval_at(profile.sample_at(param));
        if (r.hit && r.feature == deepest.feature && r.depth >= d0) deepest = r;
      }
    }
    const bool radial = is_radial(deepest.feature);
    // On a circle a short plateau of a radial contact is one conformal contact (peg and bore
    // of nearly equal radius): grid points on it would add near-parallel, redundant rows.
    const bool conformal = circle && radial && hi - lo < n / 18;
    // An axial face (with its skin) supports the peg wherever the run touches it: every grid
    // point of the run, so that a resting face has a support that does not rock.
    if (!radial) {
      lo = 0;
      hi = len - 1;
    }
    const bool coarse = 4 * len > 3 * n;
    double grid_depth = 0.0;
    int grid_points = 0;
    if (!conformal) {
      for (int j = lo; j <= hi; ++j) {
        if (on_grid(index(j), coarse)) {
          push_candidate(at(j));
          grid_depth = std::max(grid_depth, at(j).depth);
          ++grid_points;
        }
      }
    }
    // The deepest point unless the grid already carries the plateau's depth (flat contact).
    if (grid_points == 0 || deepest.depth > (1.0 + tol) * grid_depth) push_candidate(deepest);
    // The extremes of the contact region: a face's run ends (a crescent's horns reach beyond
    // the grid), a polygon wall plateau's ends (a flat face on a flat wall).
    if (!radial && !full) {
      push_candidate(at(0));
      push_candidate(at(len - 1));
    } else if (radial && !circle && lo != hi) {
      push_candidate(at(lo));
      push_candidate(at(hi));
    }
    // Polygon corners beside the plateau that still carry half the depth (a slightly
    // inclined flat contact).
    if (!circle) {
      for (int j = 0; j < len; ++j) {
        if ((j < lo || j > hi) && on_grid(index(j), coarse) && at(j).depth >= 0.5 * dmax) push_candidate(at(j));
      }
    }
  };

  if (start < 0) {
    if (ring[0].hit) process_run(0, n, true);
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
    process_run(k, len, false);
    i += len;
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

  // Broad test: the lowest point of the peg must be below the top surface.
  const Eigen::Vector3d axis = H_T_P.linear().col(2);
  const double zc = H_T_P.translation().z();
  const double spread = peg_.section.circumradius() * std::sqrt(std::max(0.0, 1.0 - axis.z() * axis.z()));
  const double zmin = std::min(zc, zc - peg_.length * axis.z()) - spread;
  if (zmin >= settings_.face_skin) return 0;

  const Eigen::Isometry3d P_T_H = H_T_P.inverse();
  const auto& ps = peg_.section.samples();
  const size_t na = ps.size(), nb = hole_.bore.samples().size();
  // Misses (most samples) only clear the flag: no full Eval is built for them.
  for (size_t k = 0; k < na; ++k) {
    if (maybe_peg_rim(H_T_P, ps[k])) {
      ring_a_[k] = eval_peg_rim(H_T_P, ps[k]);
    } else {
      ring_a_[k].hit = false;
    }
  }
  const auto& bs = hole_.bore.samples();
  for (size_t k = 0; k < nb; ++k) {
    if (maybe_bore_rim(P_T_H, bs[k])) {
      ring_b_[k] = eval_bore_rim(H_T_P, P_T_H, bs[k]);
    } else {
      ring_b_[k].hit = false;
    }
  }
  for (auto* ring : {&ring_a_, &ring_b_}) {
    for (auto& e : *ring) {
      if (e.hit && e.depth > settings_.max_depth) {
        e.hit = false;
        ++ignored_deep_;
      }
      if (e.hit) last_raw_features_ |= 1u << static_cast<unsigned>(e.feature);
    }
  }

  reduce_ring(ring_a_, peg_.section, grid_a_, [&](const Profile::Sample& s) { return eval_peg_rim(H_T_P, s); });
  reduce_ring(ring_b_, hole_.bore, grid_b_, [&](const Profile::Sample& s) { return eval_bore_rim(H_T_P, P_T_H, s); });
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
