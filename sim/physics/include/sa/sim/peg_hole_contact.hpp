#pragma once
// Analytic peg-in-hole contact generation (pure geometry, no ODE).
//
// Frames: H = hole frame: origin at the centre of the bore mouth in the top surface, z_H
// along the hole axis pointing out of the hole (up for a hole in a table), the bore occupies
// z_H in [-depth, 0]. P = peg frame = tool frame EE: origin at the centre of the peg's tip
// face, z_P along the peg axis pointing out of the tip (the insertion direction); the peg
// occupies z_P in [-length, 0]. An aligned peg has z_P = -z_H (P_R = RotX(pi) in H).
//
// Contact features (edge against face; the normal is the face's normal):
//   peg rim (tip edge) vs bore wall    normal radial, the bore wall's normal
//   peg rim vs top surface             normal axial (+z_H)
//   peg rim vs hole bottom             normal axial (+z_H)
//   peg rim vs hole chamfer            the mouth chamfer's normal (inward and up)
//   bore rim (mouth edge) vs peg side  normal radial, the peg side wall's normal (perpendicular
//                                      to the peg axis; tilted by the peg's tilt)
//   bore rim vs peg tip face           normal axial, along the peg axis
//   bore rim vs peg chamfer            the tip chamfer's normal (backward and inward)
// Chamfers (HoleGeometry::mouth_chamfer, PegGeometry::tip_chamfer) split an edge in two: the
// peg's rims are the tip face's edge (the section shrunk by the chamfer width) and the side
// wall's lower edge (depth h_p); the bore's rims are the top surface's edge (the bore grown
// by the width) and the bore wall's upper edge (depth h_h). Every rim is tested against the
// other part's solid, which near a chamfered edge is an intersection of half-planes (end
// face, chamfer plane, side wall) in the meridian section (s = section distance, z = axial):
// the penetration is the least of the plane distances. The chamfer's two edges are rounded
// (edge_radius): near a corner the solid's surface is a circle arc, so a peg edge sitting
// on the bore's edge is pushed along the arc's normal (between the two faces) instead of the
// singular choice between them.
// A penetrating edge point leaves through the face it is least deep behind, which decides
// the feature. Depths are exact for the analytic profiles; the edges are evaluated at
// Profile::samples() (vertices included), and for circles the deepest point of each run is
// refined on the exact curve. Each run of penetrating samples yields its deepest point, the
// ends of its plateau (points within plateau_tolerance of the deepest, so flat face-on-face
// contact gets support at both ends) and polygon corners; the set is then merged
// (min_separation) and cut to max_contacts, deepest first. The feature is chosen on the
// geometric depths; axial features then get the face skin added (ColliderSettings).
#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sa/task/part_geometry.hpp"

namespace sa::sim {

using task::Chamfer;
using task::HoleGeometry;
using task::PegGeometry;
using task::Profile;
using task::Shape;

enum class ContactFeature : std::uint8_t {
  kPegRimBoreWall,
  kPegRimTopSurface,
  kPegRimHoleBottom,
  kBoreRimPegSide,
  kBoreRimPegFace,
  kPegRimHoleChamfer,
  kBoreRimPegChamfer,
};
inline constexpr int kContactFeatureCount = 7;
std::string_view to_string(ContactFeature f);
// Features whose normal is radial (bore wall contact inside the bore).
inline bool is_radial(ContactFeature f) {
  return f == ContactFeature::kPegRimBoreWall || f == ContactFeature::kBoreRimPegSide;
}
// Features on a chamfer face (inclined: part radial, part axial).
inline bool is_chamfer(ContactFeature f) {
  return f == ContactFeature::kPegRimHoleChamfer || f == ContactFeature::kBoreRimPegChamfer;
}

struct ContactPoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // H frame, m: the penetrating edge point
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   // H frame, unit: moving the PEG along it separates
  double depth = 0.0;        // m, > 0: constraint depth handed to ODE (includes the face skin)
  double penetration = 0.0;  // m, >= 0: geometric interpenetration of the solids
  ContactFeature feature = ContactFeature::kPegRimTopSurface;
};

struct ColliderSettings {
  int max_contacts = 8;             // hard cap per call
  double min_separation = 1.0e-3;   // m, contacts closer than this are merged (the deeper kept)
  double plateau_tolerance = 0.05;  // relative depth band that forms a run's plateau
  double max_depth = 5.0e-3;        // m, deeper samples are ignored (tunnelled edge), and counted
  // m, elastic skin on the axial faces (top surface, bottom, peg tip face): their contacts
  // engage this far before the solids touch, so a peg resting on a face under a load
  // F < n kp face_skin floats above it instead of sinking in by F / (n kp). Radial contacts
  // have no skin: the bore clearance stays exact.
  double face_skin = 5.0e-6;
  // m, speculative contacts: edge points of the peg within this gap of the bore wall or a
  // chamfer (and bore edge points within it of the peg's side or chamfer) become contacts
  // with a negative depth. Their constraint only acts if the peg would close the gap within
  // the substep, so a peg that is released (a wedge slipping, the grasp's stored deflection
  // springing back) cannot pass through the wall between two collision checks. 0: off
  // (ODE's contact joints treat a negative depth as zero and would stick).
  double speculative_margin = 20e-6;
};

class PegHoleCollider {
 public:
  // Throws sa::ConfigError if the settings are out of range (max_contacts in 1..32, ...).
  PegHoleCollider(PegGeometry peg, HoleGeometry hole, ColliderSettings settings = {});

  // Contacts for the peg at H_T_P (pose of P in H). Writes at most min(capacity,
  // max_contacts) points to `out`, returns the count. noexcept, allocation-free (uses
  // buffers sized at construction; not reentrant).
  int collide(const Eigen::Isometry3d& H_T_P, ContactPoint* out, int capacity) noexcept;

  const PegGeometry& peg() const { return peg_; }
  const HoleGeometry& hole() const { return hole_; }
  const ColliderSettings& settings() const { return settings_; }
  // The points of the most recent collide() call (H frame), in output order. ODE's
  // dContactGeom loses the feature; the scene reads it here after dCollide.
  const ContactPoint* last_contacts() const { return last_.data(); }
  int last_count() const { return last_count_; }
  // Bit i set if any edge sample of the last call hit with ContactFeature i, before merging.
  std::uint32_t last_raw_features() const { return last_raw_features_; }
  // Samples deeper than max_depth seen so far (a sign of tunnelling).
  std::uint64_t ignored_deep_samples() const { return ignored_deep_; }

 private:
  struct Eval {
    bool hit = false;
    ContactFeature feature{};
    double depth = 0.0;
    double penetration = 0.0;
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  };
  // One edge ring: the boundary of `profile` at height z of its part's frame (P for the peg's
  // rims, H for the bore's), with its evaluations and support grid.
  // A rounded edge is its arc's centre circle (profile at height z) swept by a sphere of
  // radius rho: a contact's depth is the centre's depth in the other solid plus rho.
  struct Ring {
    Profile profile = Profile::circle(1.0);
    double z = 0.0;
    double rho = 0.0;
    bool peg = true;
    std::vector<Eval> evals;
    std::vector<std::uint8_t> grid;
  };
  // Chamfer plane in the meridian section (s = section distance, z = axial): its width w,
  // depth h and 1 / sqrt(w^2 + h^2).
  struct ChamferPlane {
    bool on = false;
    double w = 0.0, h = 0.0, inv_len = 0.0;
  };
  // A part's solid near its mouth/tip edge in the meridian section: up to three half-planes in
  // order around the edge (end face, chamfer, side wall), depth = offset - n . (s, z) >= 0 in
  // the material, consecutive ones meeting at convex corners rounded with radius rho.
  struct Meridian {
    struct Face {
      Eigen::Vector2d n = Eigen::Vector2d::UnitY();  // outward unit normal (s, z)
      double offset = 0.0;
      ContactFeature feature{};
      bool axial = false;  // carries the face skin
    };
    std::array<Face, 3> faces{};
    int count = 0;
    double rho = 0.0;
    std::array<Eigen::Vector2d, 2> corners{};  // of the set shrunk by rho, between faces k and k + 1
    void add(const Eigen::Vector2d& n, double offset, ContactFeature f, bool axial);
    void finish(double radius);
    struct Hit {
      bool hit = false;
      double depth = 0.0;     // m, > 0 inside (skin included)
      double geometric = 0.0; // m, without the skin, >= 0
      double skin = 0.0;      // m, the skin in depth
      Eigen::Vector2d normal = Eigen::Vector2d::UnitY();  // outward (s, z)
      ContactFeature feature{};
    };
    Hit eval(const Eigen::Vector2d& p) const noexcept;
  };
  void add_ring(const Profile& profile, double z, double rho, bool peg);
  Eval eval_peg_rim(const Eigen::Isometry3d& H_T_P, const Profile::Sample& s, double z, double rho) const noexcept;
  Eval eval_bore_rim(const Eigen::Isometry3d& H_T_P, const Eigen::Isometry3d& P_T_H, const Profile::Sample& s,
                     double z, double rho) const noexcept;
  // Appends the points chosen from one cyclic ring of evaluations to candidates_.
  template <typename EvalAt>
  void reduce_ring(const std::vector<Eval>& ring, const Profile& profile, const std::vector<std::uint8_t>& grid,
                   EvalAt&& eval_at) noexcept;
  // A run of `len` ring samples from `begin` on (cyclic) with the same feature; `full`: the
  // whole ring. grid[k]: bit 0 fine support grid, bit 1 coarse.
  struct RingRun {
    const std::vector<Eval>& ring;
    const std::vector<std::uint8_t>& grid;
    int n, begin, len;
    bool full;
    // Indices stay within (-n, 2n): wrap without a division.
    int index(int j) const noexcept {
      const int i = begin + j;
      return i >= n ? i - n : (i < 0 ? i + n : i);
    }
    const Eval& at(int j) const noexcept { return ring[static_cast<size_t>(index(j))]; }
    bool on_grid(int j, bool coarse) const noexcept {
      return (grid[static_cast<size_t>(index(j))] & (coarse ? 2 : 1)) != 0;
    }
    bool coarse() const noexcept { return 4 * len > 3 * n; }  // a run around most of the ring
  };
  template <typename EvalAt>
  void reduce_run(const RingRun& r, const Profile& profile, EvalAt& eval_at) noexcept;
  template <typename EvalAt>
  Eval refine_deepest(const RingRun& r, const Profile& profile, int jmax, EvalAt& eval_at) const noexcept;
  void push_supports(const RingRun& r, bool circle, const Eval& deepest, int lo, int hi, double dmax) noexcept;
  void push_candidate(const Eval& e) noexcept;
  // Inside the bore shrunk by `shrink` / the peg grown by `grow` (m), by the cheap tests.
  bool inside_bore_fast(double x, double y, double shrink = 0.0) const noexcept;
  bool maybe_peg_rim(const Eigen::Isometry3d& H_T_P, const Profile::Sample& s, double z, double rho) const noexcept;
  bool maybe_bore_rim(const Eigen::Isometry3d& P_T_H, const Profile::Sample& s, double z, double rho) const noexcept;
  bool inside_peg_fast(double x, double y, double grow = 0.0) const noexcept;
  int run(const Eigen::Isometry3d& H_T_P, int capacity) noexcept;

  PegGeometry peg_;
  HoleGeometry hole_;
  ColliderSettings settings_;
  std::vector<Ring> rings_;
  ChamferPlane hole_chamfer_, peg_chamfer_;
  Meridian hole_meridian_, peg_meridian_;
  double hole_wall_only_z_ = 0.0, peg_side_only_z_ = 0.0;  // m, see the constructor
  std::vector<Eval> candidates_;
  std::vector<int> order_;
  double bore_r2_ = 0.0, peg_r2_ = 0.0;
  std::uint64_t ignored_deep_ = 0;
  std::array<ContactPoint, 32> last_{};
  int last_count_ = 0;
  std::uint32_t last_raw_features_ = 0;
};

}  // namespace sa::sim
