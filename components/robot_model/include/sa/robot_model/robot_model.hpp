#pragma once
// Kinematics and dynamics of a 7-DoF serial arm from its RobotDescription.
//
// Description vs workspace (as Pinocchio's Model/Data): RobotModel holds the
// constants, ModelData the preallocated mutable results. Every compute function
// writes into ModelData and allocates nothing (1 kHz path).
//
// Frames (see components/robot_model/README.md): O base, i link frame (modified DH),
// F flange, EE tool frame (F_T_EE). Jacobians use rows (v; w) and the EE origin as
// reference point. Gravity along description.gravity_O (default -z of O).
//
// Dynamics include the payload (rigidly attached to the flange) as part of link 7.
//   M(q) ddq + c(q, dq) + g(q) = tau + tau_ext
#include <array>

#include "sa/robot_model/robot_description.hpp"

namespace sa::robot_model {

struct ModelData {
  // Forward kinematics: O_T_i for i = 1..7 at index 0..6, flange at 7, EE at 8.
  std::array<Eigen::Isometry3d, kDof + 2> O_T{};
  Jacobian J_O = Jacobian::Zero();   // geometric Jacobian of EE, expressed in O
  Jacobian J_EE = Jacobian::Zero();  // body Jacobian of EE, expressed in EE
  Matrix7 M = Matrix7::Zero();       // joint-space mass matrix
  Vector7 c = Vector7::Zero();       // Coriolis and centrifugal torques C(q, dq) dq
  Vector7 g = Vector7::Zero();       // gravity torques
  // Scratch space for the recursive algorithms (implementation detail): joint i's
  // rotation {i-1}_R_i at index i-1, and the per-link Newton-Euler quantities.
  std::array<Eigen::Matrix3d, kDof> scratch_R{};
  std::array<Eigen::Vector3d, kDof> scratch_w{}, scratch_dw{}, scratch_a{}, scratch_f{}, scratch_n{};
};

// Every compute function fills only the ModelData fields it names (and scratch).
class RobotModel {
 public:
  // Throws sa::ConfigError for an invalid description (negative mass, non-symmetric or
  // indefinite inertia, q_min >= q_max, non-positive velocity/torque limits, F_T_EE not a
  // proper rigid transform, non-finite values).
  explicit RobotModel(RobotDescription description);

  const RobotDescription& description() const { return desc_; }
  const JointLimits& limits() const { return desc_.limits; }

  // Tool transform F_T_EE and payload (in F); both default to the description's.
  // Configuration-time calls (set_payload recomputes the link constants); throw
  // sa::ConfigError like the constructor. Not safe concurrently with the compute functions.
  void set_tool(const Eigen::Isometry3d& F_T_EE);
  void set_payload(const LinkInertia& payload_in_F);

  // Link frames, flange and EE for q.
  void forward_kinematics(const Vector7& q, ModelData& d) const noexcept;
  Eigen::Isometry3d ee_pose(const Vector7& q, ModelData& d) const noexcept;  // O_T_EE
  // Fills J_O and J_EE (runs forward_kinematics).
  void jacobians(const Vector7& q, ModelData& d) const noexcept;
  // Fills M (composite rigid bodies).
  void mass_matrix(const Vector7& q, ModelData& d) const noexcept;
  // Fills c = C(q, dq) dq (recursive Newton-Euler with gravity off).
  void coriolis(const Vector7& q, const Vector7& dq, ModelData& d) const noexcept;
  // Fills g (recursive Newton-Euler with dq = ddq = 0).
  void gravity(const Vector7& q, ModelData& d) const noexcept;
  // Everything the controllers need in one pass: FK, J_O, J_EE, M, c, g.
  void update(const Vector7& q, const Vector7& dq, ModelData& d) const noexcept;

  // tau = M ddq + c + g (recursive Newton-Euler).
  Vector7 inverse_dynamics(const Vector7& q, const Vector7& dq, const Vector7& ddq, ModelData& d) const noexcept;
  // ddq = M^-1 (tau - c - g). Also fills d.M.
  Vector7 forward_dynamics(const Vector7& q, const Vector7& dq, const Vector7& tau, ModelData& d) const noexcept;

  // Kinetic energy 0.5 dq^T M dq (J), summed from the links' spatial velocities (so it is an
  // independent check of M), and potential energy -sum m_i g^T p_com,i (J, zero at p = 0).
  double kinetic_energy(const Vector7& q, const Vector7& dq, ModelData& d) const noexcept;
  double potential_energy(const Vector7& q, ModelData& d) const noexcept;

  // Damped least-squares inverse kinematics to O_T_EE target, starting at q_seed,
  // respecting joint limits. Returns false if not converged (position 1e-6 m,
  // orientation 1e-6 rad, errors as in rotation_error) within max_iterations. Levenberg-Marquardt
  // damping; joints are clamped to [q_min, q_max] (q_seed too). q_out is the best iterate
  // found either way. Fills d (FK, Jacobians) as a side effect.
  bool inverse_kinematics(const Eigen::Isometry3d& O_T_EE_target, const Vector7& q_seed, Vector7& q_out,
                          ModelData& d, int max_iterations = 200) const noexcept;

  // Total payload-including inertia of link 7 in frame 7 (for the simulator).
  const LinkInertia& link_inertia(int i) const { return links_[static_cast<size_t>(i)]; }

 private:
  void rebuild_links();
  // Fills d.scratch_R from q (the only trigonometry of every algorithm).
  void local_rotations(const Vector7& q, ModelData& d) const noexcept;
  // The algorithms below read d.scratch_R.
  void fk_from_rotations(ModelData& d) const noexcept;
  void jacobians_from_fk(ModelData& d) const noexcept;
  void crba(ModelData& d) const noexcept;
  // tau = RNEA(dq, ddq) with base acceleration a_base (= -gravity); kVelocity / kAcceleration
  // false skip the dq / ddq terms (treated as zero).
  template <bool kVelocity, bool kAcceleration>
  void rnea(const Vector7& dq, const Vector7& ddq, const Eigen::Vector3d& a_base, ModelData& d,
            Vector7& tau) const noexcept;

  RobotDescription desc_;
  std::array<LinkInertia, kDof> links_{};  // link 7 includes the payload
  // Constants derived from desc_ (rebuild_links): joint i's offset {i-1}_p_i, cos/sin alpha_{i-1},
  // and each link's mass, first moment h = m c and inertia about its frame origin (all in frame i).
  std::array<Eigen::Vector3d, kDof> p_local_{};
  std::array<double, kDof> cos_alpha_{}, sin_alpha_{};
  std::array<double, kDof> mass_{};
  std::array<Eigen::Vector3d, kDof> h_{};
  std::array<Eigen::Matrix3d, kDof> I_origin_{};
};

// Orientation error as a rotation vector: the axis-angle of R_desired * R_current^T,
// so that a proportional term K * error rotates current toward desired. |angle| <= pi.
Eigen::Vector3d rotation_error(const Eigen::Matrix3d& R_desired, const Eigen::Matrix3d& R_current) noexcept;

// Cross-product matrix: skew(v) r = v x r.
Eigen::Matrix3d skew(const Eigen::Vector3d& v) noexcept;

}  // namespace sa::robot_model
