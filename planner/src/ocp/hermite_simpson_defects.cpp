#include "ocp/collocation_defects.hpp"

namespace tandem::planner::internal {

// Simpson with the midpoint state of the cubic through both knots; for u = qdd it is the exact
// integral of a control quadratic on the interval (u_m, the midpoint control, a variable):
//   q_b - q_a - h / 2 (qd_a + qd_b) - h^2 / 12 (u_a - u_b),
//   qd_b - qd_a - h / 6 (u_a + 4 u_m + u_b).
HermiteSimpsonDefects::HermiteSimpsonDefects(const Layout& layout)
    : Term("Hermite-Simpson defects"), L_(layout) {}

void HermiteSimpsonDefects::declare_rows(std::vector<Index>& rows) const {
  for (int row = 0; row < L_.K * 2 * L_.nt; ++row) rows.push_back(row);
}

bool HermiteSimpsonDefects::value(const Number* x, Number* g) {
  for (int k = 0; k < L_.K; ++k) {
    const double h = x[L_.h(k)];
    for (int j = 0; j < L_.nt; ++j) {
      const int row = k * 2 * L_.nt + j;
      const double ua = x[L_.u(k, j)], ub = x[L_.u(k + 1, j)];
      g[row] = Trapezoid::value(L_, x, k, L_.q(k, j)) - h * h / 12.0 * (ua - ub);
      g[row + L_.nt] =
          x[L_.qd(k + 1, j)] - x[L_.qd(k, j)] - h / 6.0 * (ua + 4.0 * x[L_.um(k, j)] + ub);
    }
  }
  return true;
}

void HermiteSimpsonDefects::declare_jacobian(Sparsity& s) const {
  for (int k = 0; k < L_.K; ++k)
    for (int j = 0; j < L_.nt; ++j) {
      const int row = k * 2 * L_.nt + j;
      Trapezoid::declare(L_, row, k, L_.q(k, j), s);
      s.add(row, L_.u(k, j));
      s.add(row, L_.u(k + 1, j));
      for (const int col :
           {L_.qd(k, j), L_.qd(k + 1, j), L_.u(k, j), L_.u(k + 1, j), L_.h(k), L_.um(k, j)})
        s.add(row + L_.nt, col);
    }
}

bool HermiteSimpsonDefects::jacobian(const Number* x, Entries& e) {
  for (int k = 0; k < L_.K; ++k) {
    const double h = x[L_.h(k)];
    for (int j = 0; j < L_.nt; ++j) {
      const int row = k * 2 * L_.nt + j, v = row + L_.nt;
      const int qa = L_.q(k, j), qb = L_.q(k + 1, j);
      const double ua = x[L_.u(k, j)], ub = x[L_.u(k + 1, j)], um = x[L_.um(k, j)];
      e.put(row, qa, -1.0);
      e.put(row, qb, 1.0);
      e.put(row, qa + L_.nt, -0.5 * h);
      e.put(row, qb + L_.nt, -0.5 * h);
      e.put(row, L_.h(k), -0.5 * (x[qa + L_.nt] + x[qb + L_.nt]) - h / 6.0 * (ua - ub));
      e.put(row, L_.u(k, j), -h * h / 12.0);
      e.put(row, L_.u(k + 1, j), h * h / 12.0);
      e.put(v, L_.qd(k, j), -1.0);
      e.put(v, L_.qd(k + 1, j), 1.0);
      e.put(v, L_.u(k, j), -h / 6.0);
      e.put(v, L_.u(k + 1, j), -h / 6.0);
      e.put(v, L_.h(k), -(ua + 4.0 * um + ub) / 6.0);
      e.put(v, L_.um(k, j), -4.0 * h / 6.0);
    }
  }
  return true;
}

void HermiteSimpsonDefects::declare_hessian(Sparsity& s) const {
  for (int k = 0; k < L_.K; ++k)
    for (int j = 0; j < L_.nt; ++j)
      for (const int col :
           {L_.qd(k, j), L_.qd(k + 1, j), L_.u(k, j), L_.u(k + 1, j), L_.h(k), L_.um(k, j)})
        s.add_lower(L_.h(k), col);
}

bool HermiteSimpsonDefects::hessian(const Number* x, double, const Number* lambda, Entries& e) {
  for (int k = 0; k < L_.K; ++k) {
    const int T = L_.h(k);
    const double h = x[T];
    for (int j = 0; j < L_.nt; ++j) {
      const double lp = lambda[k * 2 * L_.nt + j], lv = lambda[k * 2 * L_.nt + L_.nt + j];
      const double ua = x[L_.u(k, j)], ub = x[L_.u(k + 1, j)];
      e.put_lower(T, L_.qd(k, j), -0.5 * lp);
      e.put_lower(T, L_.qd(k + 1, j), -0.5 * lp);
      e.put_lower(T, L_.u(k, j), -h / 6.0 * lp - lv / 6.0);
      e.put_lower(T, L_.u(k + 1, j), h / 6.0 * lp - lv / 6.0);
      e.put_lower(T, T, -(ua - ub) / 6.0 * lp);
      e.put_lower(T, L_.um(k, j), -4.0 / 6.0 * lv);
    }
  }
  return true;
}

}  // namespace tandem::planner::internal
