#pragma once
// A sparse LDL^T factorization of symmetric indefinite matrices with their inertia, for the KKT
// systems of Ipopt's interior point (10^3-10^4 rows), where MUMPS spends most of each iteration
// on its own overhead (docs/design.md has the figures).
//
// Supernodal and multifrontal: columns with the same structure below the diagonal (relaxed by
// an amalgamation rule like CHOLMOD's) are factorized together as one dense front, by a
// triangular solve and a lower-triangular product (BLAS for the large ones), and each front
// passes its Schur complement to its parent's. Ordered by AMD, or for the larger matrices by
// nested dissection (ldlt.cpp says how), whichever needs fewer operations.
//
// Pivoting, as Pardiso's: 1x1 and 2x2 Bunch-Kaufman pivots within a front's own columns, and a
// static perturbation where no pivot there is large enough (smaller than `pivot_tolerance` times
// its row's largest entry: replaced by that size with its sign, zero taken as negative). So that
// a constraint row of zero diagonal has a 2x2 pivot to make, each such row is given a neighbour
// of nonzero diagonal of its own, eliminated before it or just before it in the same front.
// Because that needs the values (which diagonals are zero), the ordering is chosen at the first
// factor() and kept for every later one.
//
// After perturbed pivots the factors are of a nearby matrix: solve() refines on the matrix itself,
// and Ipopt's iterative refinement of the whole system absorbs the rest.
#include <vector>

namespace tandem::kkt {

struct Inertia {
  int positive = 0, negative = 0;
  int perturbed = 0;  ///< pivots replaced (static pivoting)
};

/// The fill-reducing ordering (chosen at the first factor()).
enum class Ordering {
  kFewerOperations,   ///< minimum degree, or nested dissection where that needs fewer
  kMinimumDegree,     ///< approximate minimum degree (Eigen's AMD)
  kNestedDissection,  ///< by level sets (ldlt.cpp)
};

class SparseLdlt {
 public:
  /// The pattern: entry e is A(rows[e], cols[e]) of an n x n symmetric matrix, each off-diagonal
  /// pair given once (either triangle). Every diagonal entry should be given (a missing one is
  /// zero). Allocates, as does the first factor() after it (the ordering and the fronts); later
  /// factor() and solve() calls do not.
  void analyse(int n, const std::vector<int>& rows, const std::vector<int>& cols);
  /// Factorizes the values of the entries in the order analyse() was given them.
  Inertia factor(const double* values);
  /// Overwrites b (n values) with A^-1 b, the A of the last factor(). When that perturbed
  /// pivots, the solution is refined refinement_steps times on A itself.
  void solve(double* b) const;

  int size() const { return n_; }
  /// Entries stored below the diagonal of L, the explicit zeros of merged fronts included
  /// (0 before the first factor()).
  long factor_nonzeros() const { return lx_.empty() ? 0 : static_cast<long>(below_); }
  Ordering ordering = Ordering::kFewerOperations;
  double pivot_tolerance = 1e-10;
  int refinement_steps = 2;

 private:
  void order(const double* values);
  void factor_front(int s, Inertia& inertia);

  int n_ = 0;
  // The matrix as given: its pattern from analyse(), its values from the last factor().
  std::vector<int> rows_, cols_;
  std::vector<double> values_;
  bool ordered_ = false;

  std::vector<int> order_;  ///< position k -> the original index eliminated k-th
  // Front s holds the positions first_[s] .. first_[s+1]-1 and, below them, the positions
  // below_rows_[row_start_[s] ..]; its columns of L are a dense (columns + rows below) x columns
  // block of lx_ at panel_[s], column-major.
  std::vector<int> first_, row_start_, below_rows_;
  std::vector<long> panel_;
  std::vector<int> children_;  ///< how many fronts pass their Schur complement to front s
  std::vector<int> relative_;  ///< below_rows_[i] -> its row in the parent's front
  std::vector<long> target_;   ///< entry e -> its place in lx_
  long below_ = 0;
  std::vector<double> lx_;
  std::vector<double> d_, e_;      ///< D: diagonal, and e_[k] couples k and k+1 in a 2x2 block
  std::vector<int> pivot_;         ///< position first + i -> the front's column of its i-th pivot
  std::vector<double> tolerance_;  ///< by original index: the size a pivot must exceed
  // Scratch of factor() and solve().
  std::vector<double> stack_;      ///< the Schur complements waiting for their parent's front
  std::vector<int> stack_fronts_;  ///< whose they are, bottom to top
  std::vector<double> work_;
  int perturbed_ = 0;
  mutable std::vector<double> x_, r_, rhs_, original_, residual_, gather_;
  void solve_ordered(std::vector<double>& x) const;
};

/// The value of Ipopt's linear_solver option under which it finds SparseLdlt (this library, by
/// its name; src/pardiso_api.cpp).
const char* ipopt_linear_solver();

}  // namespace tandem::kkt
