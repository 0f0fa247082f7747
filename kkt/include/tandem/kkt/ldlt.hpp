#pragma once
// A sparse LDL^T factorization of symmetric indefinite matrices with their inertia, for the
// small KKT systems of Ipopt's interior point (a few thousand rows, ~10^4 nonzeros), where
// MUMPS spends most of each iteration on its own overhead (robot A: ~2.5 ms of an iteration's
// 3 ms for a matrix this factorization handles in a tenth of that).
//
// Simplicial and up-looking (the elimination tree, then one row of L at a time), ordered by
// approximate minimum degree (Eigen's AMD), with static pivoting instead of 2x2 pivots: a pivot
// smaller than `pivot_tolerance` times its row's largest entry is replaced by that size with its
// sign (zero: negative, the sign of a constraint row of a KKT matrix). The factorization is then
// that of a nearby matrix; solve() refines on the matrix itself and Ipopt's iterative refinement
// on the whole system absorbs the rest, as with the static pivoting of Pardiso (IPARM(10)) and
// MA57.
#include <vector>

namespace tandem::kkt {

struct Inertia {
  int positive = 0, negative = 0;
  int perturbed = 0;  ///< pivots replaced (static pivoting)
};

class SparseLdlt {
 public:
  /// The pattern: entry e is A(rows[e], cols[e]) of an n x n symmetric matrix, each off-diagonal
  /// pair given once (either triangle). Every diagonal entry should be given (a missing one is
  /// zero). Allocates; factor() and solve() do not.
  void analyse(int n, const std::vector<int>& rows, const std::vector<int>& cols);
  /// Factorizes the values of the entries in the order analyse() was given them.
  Inertia factor(const double* values);
  /// Overwrites b (n values) with A^-1 b, the A of the last factor(). When that perturbed
  /// pivots, the solution is refined refinement_steps times on A itself.
  void solve(double* b) const;

  int size() const { return n_; }
  int factor_nonzeros() const { return static_cast<int>(li_.size()); }
  double pivot_tolerance = 1e-10;
  int refinement_steps = 2;

 private:
  int n_ = 0;
  std::vector<int> order_;    ///< order_[k]: the original index eliminated k-th
  std::vector<int> ap_, ai_;  ///< the permuted upper triangle, by columns
  std::vector<int> slot_;     ///< entry e -> its place in ai_ / ax_
  std::vector<double> ax_;    ///< its values
  std::vector<int> parent_;   ///< elimination tree
  std::vector<int> lp_, li_;  ///< L by columns (strictly below the diagonal)
  std::vector<double> lx_, d_;
  // Scratch of factor() and solve().
  std::vector<int> lnz_, flag_, pattern_;
  std::vector<double> y_, row_max_;
  int perturbed_ = 0;  ///< pivots perturbed by the last factor()
  mutable std::vector<double> x_, r_, rhs_;
  void solve_permuted(std::vector<double>& x) const;
};

/// The value of Ipopt's linear_solver option under which it finds SparseLdlt (this library, by
/// its name; src/pardiso_api.cpp).
const char* ipopt_linear_solver();

}  // namespace tandem::kkt
