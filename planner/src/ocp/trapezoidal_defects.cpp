#include "ocp/collocation_defects.hpp"

namespace tandem::planner::internal {

// Positions integrate the velocities and velocities the accelerations u, each by the trapezoid.
TrapezoidalDefects::TrapezoidalDefects(const Layout& layout)
    : Term("trapezoidal defects"), L_(layout) {}

void TrapezoidalDefects::declare_rows(std::vector<Index>& rows) const {
  for (int row = 0; row < L_.K * 2 * L_.nt; ++row) rows.push_back(row);
}

bool TrapezoidalDefects::value(const Number* x, Number* g) {
  for (int k = 0; k < L_.K; ++k)
    for (int j = 0; j < L_.nt; ++j) {
      const int row = k * 2 * L_.nt + j;
      g[row] = Trapezoid::value(L_, x, k, L_.q(k, j));
      g[row + L_.nt] = Trapezoid::value(L_, x, k, L_.qd(k, j));
    }
  return true;
}

void TrapezoidalDefects::declare_jacobian(Sparsity& s) const {
  for (int k = 0; k < L_.K; ++k)
    for (int j = 0; j < L_.nt; ++j) {
      const int row = k * 2 * L_.nt + j;
      Trapezoid::declare(L_, row, k, L_.q(k, j), s);
      Trapezoid::declare(L_, row + L_.nt, k, L_.qd(k, j), s);
    }
}

bool TrapezoidalDefects::jacobian(const Number* x, Entries& e) {
  for (int k = 0; k < L_.K; ++k)
    for (int j = 0; j < L_.nt; ++j) {
      const int row = k * 2 * L_.nt + j;
      Trapezoid::jacobian(L_, x, row, k, L_.q(k, j), e);
      Trapezoid::jacobian(L_, x, row + L_.nt, k, L_.qd(k, j), e);
    }
  return true;
}

// Bilinear in h_k and the velocities (position rows) or controls (velocity rows):
// d^2 / dh_k dv = -1 / 2 for both knots of the interval.
void TrapezoidalDefects::declare_hessian(Sparsity& s) const {
  for (int k = 0; k < L_.K; ++k)
    for (int j = 0; j < L_.nt; ++j)
      for (const int col : {L_.qd(k, j), L_.qd(k + 1, j), L_.u(k, j), L_.u(k + 1, j)})
        s.add_lower(L_.h(k), col);
}

bool TrapezoidalDefects::hessian(const Number*, double, const Number* lambda, Entries& e) {
  for (int k = 0; k < L_.K; ++k)
    for (int j = 0; j < L_.nt; ++j) {
      const double lp = lambda[k * 2 * L_.nt + j], lv = lambda[k * 2 * L_.nt + L_.nt + j];
      e.put_lower(L_.h(k), L_.qd(k, j), -0.5 * lp);
      e.put_lower(L_.h(k), L_.qd(k + 1, j), -0.5 * lp);
      e.put_lower(L_.h(k), L_.u(k, j), -0.5 * lv);
      e.put_lower(L_.h(k), L_.u(k + 1, j), -0.5 * lv);
    }
  return true;
}

}  // namespace tandem::planner::internal
