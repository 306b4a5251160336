#pragma once
// Exact solver for the boxed LCP of contact and friction rows (pure math, no ODE):
//
//   w = A x - b,  for every row i one of
//     x_i = lo_i and w_i >= 0,   x_i = hi_i and w_i <= 0,   lo_i < x_i < hi_i and w_i = 0,
//
// with A symmetric positive definite (a Delassus matrix plus the rows' positive CFM). A row
// with findex_i = j >= 0 is a friction row of normal row j with bounds -+mu_i x_j, x_j taken
// as ODE's dSolveLCP takes it: from the solution without friction (the normal rows are
// processed before the friction rows). So: phase 1 solves with the friction rows held at 0,
// phase 2 with their bounds fixed from phase 1. With fixed bounds and A positive definite the
// problem is a strictly convex box QP: its solution is unique.
//
// Method, per phase: block principal pivoting on the row states {at lo, free, at hi}
// (Judice & Pires): each iteration solves the linear system the states imply (bound rows
// x_i = bound, free rows w_i = 0: a Cholesky solve of A's free block), then moves every row
// whose solution breaks its state's condition. If the count of broken rows does not fall for
// a few iterations, only the last broken row moves (Murty's rule). The result is exact to
// round-off. Nearly redundant rows can still make the pivoting cycle in floating point; then
// projected Gauss-Seidel (convergent for positive definite A) finds the states and the
// pivoting restarts from them.
// Allocation-free: storage for kMaxRows is part of the object.
#include <array>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Cholesky>

namespace sa::sim {

class BoxLcp {
 public:
  static constexpr int kMaxRows = 104;
  using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxRows, kMaxRows>;
  using Vector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxRows, 1>;

  BoxLcp();

  // Sets up a problem of n rows (0 <= n <= kMaxRows); then fill A(), b() and the bounds.
  // Rows default to lo = -inf, hi = +inf, findex = -1, mu = 0.
  void resize(int n);
  Matrix& A() { return A_; }
  Vector& b() { return b_; }
  // Fixed bounds (ignored for a friction row) ...
  void set_bounds(int i, double lo, double hi);
  // ... or friction row i of normal row j with coefficient mu (bounds -mu x_j .. mu x_j).
  void set_friction(int i, int j, double mu);

  // Row states: a first guess for the next solve (resize() resets it to free) and, after a
  // solve, where each row ended (a warm start for a similar problem).
  enum State : std::uint8_t { kFree, kLo, kHi };
  void set_guess(int i, State s) { guess_[static_cast<size_t>(i)] = s; }
  State state(int i) const { return state_[static_cast<size_t>(i)]; }

  struct Result {
    bool converged = false;
    int iterations = 0;
  };
  // Solves; the solution is x(). Without convergence (iteration cap, per phase) x() is
  // projected Gauss-Seidel's, within the bounds.
  Result solve(int max_iterations = 64) noexcept;
  const Vector& x() const { return x_; }
  // w = A x - b of the last solve.
  const Vector& w() const { return w_; }

 private:
  // One phase with the bounds in lo_/hi_ (the box rows' working bounds).
  bool solve_fixed(int max_iterations, int& iterations) noexcept;
  // Block principal pivoting from the current states.
  bool pivot(int max_iterations, int& iterations) noexcept;
  // x into the phase's bounds (a non-finite x restarts from 0).
  void clamp_to_bounds() noexcept;
  // Rows whose solution breaks their state's condition; with update, moves them.
  int broken_rows(bool update_all, int& last) noexcept;

  int n_ = 0;
  std::array<double, kMaxRows> box_lo_{}, box_hi_{};
  Matrix A_, K_;
  Vector b_, r_, x_, w_, gauss_seidel_;
  Eigen::LLT<Matrix, Eigen::Lower> llt_;
  std::array<int, kMaxRows> free_{};
  std::array<double, kMaxRows> lo_{}, hi_{}, mu_{};  // working bounds of the phase; mu
  std::array<int, kMaxRows> findex_{};
  std::array<State, kMaxRows> state_{}, guess_{};
};

}  // namespace sa::sim
