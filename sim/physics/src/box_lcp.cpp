#include "sa/sim/box_lcp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sa::sim {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

BoxLcp::BoxLcp() : llt_(kMaxRows) { resize(0); }

void BoxLcp::resize(int n) {
  n_ = std::clamp(n, 0, kMaxRows);
  A_.resize(n_, n_);
  b_.resize(n_);
  x_.resize(n_);
  w_.resize(n_);
  for (int i = 0; i < n_; ++i) {
    box_lo_[static_cast<size_t>(i)] = -kInf;
    box_hi_[static_cast<size_t>(i)] = kInf;
    mu_[static_cast<size_t>(i)] = 0.0;
    findex_[static_cast<size_t>(i)] = -1;
    guess_[static_cast<size_t>(i)] = kFree;
  }
}

void BoxLcp::set_bounds(int i, double lo, double hi) {
  box_lo_[static_cast<size_t>(i)] = lo;
  box_hi_[static_cast<size_t>(i)] = hi;
  findex_[static_cast<size_t>(i)] = -1;
}

void BoxLcp::set_friction(int i, int j, double mu) {
  findex_[static_cast<size_t>(i)] = j;
  mu_[static_cast<size_t>(i)] = std::max(0.0, mu);
}

int BoxLcp::broken_rows(bool update_all, int& last) noexcept {
  const double tol_x = 1e-10 * std::max(1.0, x_.cwiseAbs().maxCoeff());
  const double tol_w = 1e-10 * std::max(1.0, b_.cwiseAbs().maxCoeff());
  int count = 0;
  last = -1;
  for (int i = 0; i < n_; ++i) {
    const size_t u = static_cast<size_t>(i);
    State& s = state_[u];
    State want = s;
    if (s == kFree) {
      if (x_[i] < lo_[u] - tol_x) want = kLo;
      else if (x_[i] > hi_[u] + tol_x) want = kHi;
    } else if (hi_[u] > lo_[u]) {
      // A collapsed box (friction of a normal at zero) holds x_i whatever w_i is.
      if ((s == kLo && w_[i] < -tol_w) || (s == kHi && w_[i] > tol_w)) want = kFree;
    }
    if (want != s) {
      ++count;
      last = i;
      if (update_all) s = want;
    }
  }
  return count;
}

void BoxLcp::clamp_to_bounds() noexcept {
  if (!x_.allFinite()) x_.setZero();
  for (int i = 0; i < n_; ++i) x_[i] = std::clamp(x_[i], lo_[static_cast<size_t>(i)], hi_[static_cast<size_t>(i)]);
}

bool BoxLcp::solve_fixed(int max_iterations, int& iterations) noexcept {
  for (int i = 0; i < n_; ++i) {
    const size_t u = static_cast<size_t>(i);
    if (lo_[u] == hi_[u]) state_[u] = kLo;
    else if (state_[u] == kLo && !std::isfinite(lo_[u])) state_[u] = kFree;
    else if (state_[u] == kHi && !std::isfinite(hi_[u])) state_[u] = kFree;
  }
  if (pivot(max_iterations, iterations)) return true;
  // Nearly redundant contacts (A close to singular) can make the pivoting cycle in floating
  // point. Projected Gauss-Seidel converges for any positive definite A: run it from the
  // clamped iterate, take the states it settles in, and pivot again from there.
  clamp_to_bounds();
  for (int sweep = 0; sweep < 500; ++sweep) {
    double change = 0.0;
    for (int i = 0; i < n_; ++i) {
      const size_t u = static_cast<size_t>(i);
      const double xi = std::clamp(x_[i] - (A_.row(i).dot(x_) - b_[i]) / A_(i, i), lo_[u], hi_[u]);
      change = std::max(change, std::abs(xi - x_[i]));
      x_[i] = xi;
    }
    if (change <= 1e-12 * std::max(1.0, x_.cwiseAbs().maxCoeff())) break;
  }
  const double tol = 1e-9 * std::max(1.0, x_.cwiseAbs().maxCoeff());
  for (int i = 0; i < n_; ++i) {
    const size_t u = static_cast<size_t>(i);
    state_[u] = x_[i] <= lo_[u] + tol ? kLo : x_[i] >= hi_[u] - tol ? kHi : kFree;
  }
  gauss_seidel_ = x_;
  if (pivot(max_iterations, iterations)) return true;
  // Still not: the Gauss-Seidel solution stands. (The pivoting's last iterate is not a
  // solution: its free rows can be far outside their bounds; clamped, it put kN-sized forces on
  // a wedged peg and flung it out of the bore.)
  x_ = gauss_seidel_;
  return false;
}

bool BoxLcp::pivot(int max_iterations, int& iterations) noexcept {
  int best = n_ + 1, stall = 0;
  for (int it = 1; it <= max_iterations; ++it) {
    ++iterations;
    // Bound rows at their bounds; the free rows from A_FF x_F = b_F - A_FB x_B (Cholesky).
    int nf = 0;
    for (int i = 0; i < n_; ++i) {
      const size_t u = static_cast<size_t>(i);
      if (state_[u] == kFree) {
        free_[static_cast<size_t>(nf++)] = i;
      } else {
        x_[i] = state_[u] == kLo ? lo_[u] : hi_[u];
      }
    }
    if (nf > 0) {
      K_.resize(nf, nf);
      r_.resize(nf);
      for (int a = 0; a < nf; ++a) {
        const int i = free_[static_cast<size_t>(a)];
        double rhs = b_[i];
        for (int j = 0; j < n_; ++j) {
          if (state_[static_cast<size_t>(j)] != kFree) rhs -= A_(i, j) * x_[j];
        }
        r_[a] = rhs;
        for (int c = 0; c <= a; ++c) K_(a, c) = A_(i, free_[static_cast<size_t>(c)]);
      }
      llt_.compute(K_);
      if (llt_.info() != Eigen::Success) return false;
      llt_.solveInPlace(r_);
      for (int a = 0; a < nf; ++a) x_[free_[static_cast<size_t>(a)]] = r_[a];
    }
    if (!x_.allFinite()) return false;
    w_.noalias() = A_ * x_;
    w_ -= b_;
    int last = -1;
    const int broken = broken_rows(false, last);
    if (broken == 0) return true;
    if (broken < best) {
      best = broken;
      stall = 0;
    } else {
      ++stall;
    }
    if (stall < 3) {
      broken_rows(true, last);
    } else {
      // Murty's rule: move only the last broken row.
      const size_t u = static_cast<size_t>(last);
      if (state_[u] != kFree) state_[u] = kFree;
      else state_[u] = x_[last] < lo_[u] ? kLo : kHi;
    }
  }
  return false;
}

BoxLcp::Result BoxLcp::solve(int max_iterations) noexcept {
  Result res;
  res.converged = true;
  if (n_ == 0) return res;
  std::copy(guess_.begin(), guess_.begin() + n_, state_.begin());
  bool friction = false;
  for (int i = 0; i < n_; ++i) {
    const size_t u = static_cast<size_t>(i);
    const bool f = findex_[u] >= 0;
    friction |= f;
    lo_[u] = f ? 0.0 : box_lo_[u];
    hi_[u] = f ? 0.0 : box_hi_[u];
  }
  for (int phase = 0; phase < (friction ? 2 : 1); ++phase) {
    if (phase == 1) {
      for (int i = 0; i < n_; ++i) {
        const size_t u = static_cast<size_t>(i);
        if (findex_[u] < 0) continue;
        const double bound = mu_[u] * std::max(0.0, x_[findex_[u]]);
        lo_[u] = -bound;
        hi_[u] = bound;
        state_[u] = guess_[u];
      }
    }
    if (solve_fixed(max_iterations, res.iterations)) continue;
    // No convergence: the last iterate, clamped.
    res.converged = false;
    clamp_to_bounds();
    w_.noalias() = A_ * x_;
    w_ -= b_;
  }
  return res;
}

}  // namespace sa::sim
