#include "tandem/kkt/ldlt.hpp"

#include <Eigen/OrderingMethods>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace tandem::kkt {

void SparseLdlt::analyse(int n, const std::vector<int>& rows, const std::vector<int>& cols) {
  if (n < 0 || rows.size() != cols.size())
    throw std::invalid_argument("SparseLdlt::analyse: a negative size or rows and cols differ");
  n_ = n;
  const size_t nnz = rows.size();
  for (size_t e = 0; e < nnz; ++e)
    if (rows[e] < 0 || rows[e] >= n || cols[e] < 0 || cols[e] >= n)
      throw std::invalid_argument("SparseLdlt::analyse: entry " + std::to_string(e) +
                                  " outside the matrix");
  // The ordering, from the whole symmetric pattern.
  std::vector<Eigen::Triplet<double, int>> triplets;
  triplets.reserve(2 * nnz + static_cast<size_t>(n));
  for (size_t e = 0; e < nnz; ++e) {
    triplets.emplace_back(rows[e], cols[e], 1.0);
    if (rows[e] != cols[e]) triplets.emplace_back(cols[e], rows[e], 1.0);
  }
  for (int i = 0; i < n; ++i) triplets.emplace_back(i, i, 1.0);
  Eigen::SparseMatrix<double, Eigen::ColMajor, int> pattern(n, n);
  pattern.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> order;
  Eigen::AMDOrdering<int>()(pattern, order);
  order_.assign(order.indices().data(), order.indices().data() + n);
  std::vector<int> position(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) position[static_cast<size_t>(order_[static_cast<size_t>(k)])] = k;

  // The permuted upper triangle by columns, and where each entry goes.
  ap_.assign(static_cast<size_t>(n) + 1, 0);
  std::vector<int> row(nnz), col(nnz);
  for (size_t e = 0; e < nnz; ++e) {
    const int a = position[static_cast<size_t>(rows[e])],
              b = position[static_cast<size_t>(cols[e])];
    row[e] = std::min(a, b);
    col[e] = std::max(a, b);
    ++ap_[static_cast<size_t>(col[e]) + 1];
  }
  for (int j = 0; j < n; ++j) ap_[static_cast<size_t>(j) + 1] += ap_[static_cast<size_t>(j)];
  std::vector<int> next(ap_.begin(), ap_.end() - 1);
  ai_.resize(nnz);
  slot_.resize(nnz);
  for (size_t e = 0; e < nnz; ++e) {
    const int s = next[static_cast<size_t>(col[e])]++;
    ai_[static_cast<size_t>(s)] = row[e];
    slot_[e] = s;
  }
  ax_.assign(nnz, 0.0);

  // Elimination tree and the nonzeros of each column of L.
  parent_.assign(static_cast<size_t>(n), -1);
  lnz_.assign(static_cast<size_t>(n), 0);
  flag_.assign(static_cast<size_t>(n), -1);
  for (int k = 0; k < n; ++k) {
    flag_[static_cast<size_t>(k)] = k;
    for (int p = ap_[static_cast<size_t>(k)]; p < ap_[static_cast<size_t>(k) + 1]; ++p)
      for (int i = ai_[static_cast<size_t>(p)]; i < k && flag_[static_cast<size_t>(i)] != k;
           i = parent_[static_cast<size_t>(i)]) {
        if (parent_[static_cast<size_t>(i)] == -1) parent_[static_cast<size_t>(i)] = k;
        ++lnz_[static_cast<size_t>(i)];
        flag_[static_cast<size_t>(i)] = k;
      }
  }
  lp_.assign(static_cast<size_t>(n) + 1, 0);
  for (int k = 0; k < n; ++k)
    lp_[static_cast<size_t>(k) + 1] = lp_[static_cast<size_t>(k)] + lnz_[static_cast<size_t>(k)];
  li_.assign(static_cast<size_t>(lp_.back()), 0);
  lx_.assign(static_cast<size_t>(lp_.back()), 0.0);
  d_.assign(static_cast<size_t>(n), 0.0);
  pattern_.assign(static_cast<size_t>(n), 0);
  y_.assign(static_cast<size_t>(n), 0.0);
  row_max_.assign(static_cast<size_t>(n), 0.0);
  x_.assign(static_cast<size_t>(n), 0.0);
  r_.assign(static_cast<size_t>(n), 0.0);
  rhs_.assign(static_cast<size_t>(n), 0.0);
}

Inertia SparseLdlt::factor(const double* values) {
  Inertia inertia;
  const size_t nnz = slot_.size();
  for (size_t e = 0; e < nnz; ++e) ax_[static_cast<size_t>(slot_[e])] = values[e];
  // The largest entry of each row (of the whole symmetric matrix): the pivots' scale.
  std::fill(row_max_.begin(), row_max_.end(), 0.0);
  for (int j = 0; j < n_; ++j)
    for (int p = ap_[static_cast<size_t>(j)]; p < ap_[static_cast<size_t>(j) + 1]; ++p) {
      const double a = std::abs(ax_[static_cast<size_t>(p)]);
      double& r = row_max_[static_cast<size_t>(ai_[static_cast<size_t>(p)])];
      r = std::max(r, a);
      row_max_[static_cast<size_t>(j)] = std::max(row_max_[static_cast<size_t>(j)], a);
    }
  for (int k = 0; k < n_; ++k) {
    const auto K = static_cast<size_t>(k);
    // Row k of L: solve L(0:k-1, 0:k-1) D y = A(0:k-1, k) on the pattern the tree gives.
    y_[K] = 0.0;
    int top = n_;
    flag_[K] = k;
    lnz_[K] = 0;
    for (int p = ap_[K]; p < ap_[K + 1]; ++p) {
      int i = ai_[static_cast<size_t>(p)];
      y_[static_cast<size_t>(i)] += ax_[static_cast<size_t>(p)];
      int len = 0;
      for (; flag_[static_cast<size_t>(i)] != k; i = parent_[static_cast<size_t>(i)]) {
        pattern_[static_cast<size_t>(len++)] = i;
        flag_[static_cast<size_t>(i)] = k;
      }
      while (len > 0) pattern_[static_cast<size_t>(--top)] = pattern_[static_cast<size_t>(--len)];
    }
    double d = y_[K];
    y_[K] = 0.0;
    for (; top < n_; ++top) {
      const auto i = static_cast<size_t>(pattern_[static_cast<size_t>(top)]);
      const double yi = y_[i];
      y_[i] = 0.0;
      const int end = lp_[i] + lnz_[i];
      for (int p = lp_[i]; p < end; ++p)
        y_[static_cast<size_t>(li_[static_cast<size_t>(p)])] -= lx_[static_cast<size_t>(p)] * yi;
      const double l = yi / d_[i];
      d -= l * yi;
      li_[static_cast<size_t>(end)] = k;
      lx_[static_cast<size_t>(end)] = l;
      ++lnz_[i];
    }
    const double tolerance = pivot_tolerance * std::max(1.0, row_max_[K]);
    if (!(std::abs(d) > tolerance)) {
      d = d > 0.0 ? tolerance : -tolerance;
      ++inertia.perturbed;
    }
    d_[K] = d;
    ++(d > 0.0 ? inertia.positive : inertia.negative);
  }
  perturbed_ = inertia.perturbed;
  return inertia;
}

void SparseLdlt::solve_permuted(std::vector<double>& x) const {
  for (int j = 0; j < n_; ++j) {
    const double xj = x[static_cast<size_t>(j)];
    for (int p = lp_[static_cast<size_t>(j)]; p < lp_[static_cast<size_t>(j) + 1]; ++p)
      x[static_cast<size_t>(li_[static_cast<size_t>(p)])] -= lx_[static_cast<size_t>(p)] * xj;
  }
  for (int j = 0; j < n_; ++j) x[static_cast<size_t>(j)] /= d_[static_cast<size_t>(j)];
  for (int j = n_ - 1; j >= 0; --j) {
    double xj = x[static_cast<size_t>(j)];
    for (int p = lp_[static_cast<size_t>(j)]; p < lp_[static_cast<size_t>(j) + 1]; ++p)
      xj -= lx_[static_cast<size_t>(p)] * x[static_cast<size_t>(li_[static_cast<size_t>(p)])];
    x[static_cast<size_t>(j)] = xj;
  }
}

void SparseLdlt::solve(double* b) const {
  for (int k = 0; k < n_; ++k) rhs_[static_cast<size_t>(k)] = b[order_[static_cast<size_t>(k)]];
  x_ = rhs_;
  solve_permuted(x_);
  // After static pivoting the factors are of a nearby matrix: refine on the matrix itself.
  for (int step = 0; perturbed_ > 0 && step < refinement_steps; ++step) {
    r_ = rhs_;
    for (int j = 0; j < n_; ++j)
      for (int p = ap_[static_cast<size_t>(j)]; p < ap_[static_cast<size_t>(j) + 1]; ++p) {
        const auto i = static_cast<size_t>(ai_[static_cast<size_t>(p)]);
        const double a = ax_[static_cast<size_t>(p)];
        r_[i] -= a * x_[static_cast<size_t>(j)];
        if (i != static_cast<size_t>(j)) r_[static_cast<size_t>(j)] -= a * x_[i];
      }
    solve_permuted(r_);
    for (int k = 0; k < n_; ++k) x_[static_cast<size_t>(k)] += r_[static_cast<size_t>(k)];
  }
  for (int k = 0; k < n_; ++k) b[order_[static_cast<size_t>(k)]] = x_[static_cast<size_t>(k)];
}

}  // namespace tandem::kkt
