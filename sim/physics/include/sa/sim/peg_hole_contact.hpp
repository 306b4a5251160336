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
//   bore rim (mouth edge) vs peg side  normal radial, the peg side wall's normal (perpendicular
//                                      to the peg axis; tilted by the peg's tilt)
//   bore rim vs peg tip face           normal axial, along the peg axis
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

#include "sa/sim/profile.hpp"

namespace sa::sim {

struct HoleGeometry {
  Profile bore = Profile::circle(0.02);  // bore cross-section in the H xy-plane
  double depth = 0.03;                   // m, mouth (z = 0) to bottom (z = -depth)
  double outer_half_x = 0.05;            // m, half extent of the fixture's top surface along x_H
  double outer_half_y = 0.05;            // m, along y_H
  double base_thickness = 0.01;          // m, material below the bottom
};

struct PegGeometry {
  Profile section = Profile::circle(0.02);  // cross-section in the P xy-plane
  double length = 0.05;                     // m
};

enum class ContactFeature : std::uint8_t {
  kPegRimBoreWall,
  kPegRimTopSurface,
  kPegRimHoleBottom,
  kBoreRimPegSide,
  kBoreRimPegFace,
};
inline constexpr int kContactFeatureCount = 5;
std::string_view to_string(ContactFeature f);
// Features whose normal is radial (bore wall contact inside the bore).
inline bool is_radial(ContactFeature f) {
  return f == ContactFeature::kPegRimBoreWall || f == ContactFeature::kBoreRimPegSide;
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
  Eval eval_peg_rim(const Eigen::Isometry3d& H_T_P, const Profile::Sample& s) const noexcept;
  Eval eval_bore_rim(const Eigen::Isometry3d& H_T_P, const Eigen::Isometry3d& P_T_H,
                     const Profile::Sample& s) const noexcept;
  // Appends the points chosen from one cyclic ring of evaluations to candidates_.
  template <typename EvalAt>
  void reduce_ring(const std::vector<Eval>& ring, const Profile& profile, const std::vector<std::uint8_t>& grid,
                   EvalAt&& eval_at) noexcept;
  void push_candidate(const Eval& e) noexcept;
  bool inside_bore_fast(double x, double y) const noexcept;
  bool maybe_peg_rim(const Eigen::Isometry3d& H_T_P, const Profile::Sample& s) const noexcept;
  bool maybe_bore_rim(const Eigen::Isometry3d& P_T_H, const Profile::Sample& s) const noexcept;
  bool inside_peg_fast(double x, double y) const noexcept;
  int run(const Eigen::Isometry3d& H_T_P, int capacity) noexcept;

  PegGeometry peg_;
  HoleGeometry hole_;
  ColliderSettings settings_;
  std::vector<Eval> ring_a_, ring_b_, candidates_;
  std::vector<int> order_;
  std::vector<std::uint8_t> grid_a_, grid_b_;
  double bore_r2_ = 0.0, peg_r2_ = 0.0;
  std::uint64_t ignored_deep_ = 0;
  std::array<ContactPoint, 32> last_{};
  int last_count_ = 0;
  std::uint32_t last_raw_features_ = 0;
};

}  // namespace sa::sim
