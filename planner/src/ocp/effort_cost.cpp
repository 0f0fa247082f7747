#include "ocp/costs.hpp"

namespace tandem::planner::internal {

EffortCost::EffortCost(const Layout& layout, double weight)
    : Term("effort"), L_(layout), w_(weight) {}

double EffortCost::rate(const Number* x, int k) const {
  const Eigen::Map<const Eigen::VectorXd> ua(x + L_.u(k, 0), L_.nt), ub(x + L_.u(k + 1, 0), L_.nt);
  if (!simpson()) return 0.5 * w_ * (ua.squaredNorm() + ub.squaredNorm());
  const Eigen::Map<const Eigen::VectorXd> um(x + L_.um(k, 0), L_.nt);
  return w_ * (ua.squaredNorm() + 4.0 * um.squaredNorm() + ub.squaredNorm()) / 6.0;
}

bool EffortCost::cost(const Number* x, double& f) {
  for (int k = 0; k < L_.K; ++k) f += x[L_.h(k)] * rate(x, k);
  return true;
}

void EffortCost::add_gradient(const Number* x, Number* grad) {
  const double c = simpson() ? 1.0 / 3.0 : 1.0;  // 2 x the end knots' quadrature weight
  for (int k = 0; k < L_.K; ++k) {
    const double h = x[L_.h(k)];
    grad[L_.h(k)] += rate(x, k);
    for (int j = 0; j < L_.nt; ++j) {
      grad[L_.u(k, j)] += c * h * w_ * x[L_.u(k, j)];
      grad[L_.u(k + 1, j)] += c * h * w_ * x[L_.u(k + 1, j)];
      if (simpson()) grad[L_.um(k, j)] += 4.0 / 3.0 * h * w_ * x[L_.um(k, j)];
    }
  }
}

void EffortCost::declare_hessian(Sparsity& s) const {
  for (int k = 0; k < L_.K; ++k)
    for (int j = 0; j < L_.nt; ++j) {
      s.add_lower(L_.h(k), L_.u(k, j));
      s.add_lower(L_.h(k), L_.u(k + 1, j));
      s.add_lower(L_.u(k, j), L_.u(k, j));
      s.add_lower(L_.u(k + 1, j), L_.u(k + 1, j));
      if (!simpson()) continue;
      s.add_lower(L_.h(k), L_.um(k, j));
      s.add_lower(L_.um(k, j), L_.um(k, j));
    }
}

bool EffortCost::hessian(const Number* x, double obj_factor, const Number*, Entries& e) {
  const double c = obj_factor * w_ * (simpson() ? 1.0 / 3.0 : 1.0);
  for (int k = 0; k < L_.K; ++k) {
    const double h = x[L_.h(k)];
    for (int j = 0; j < L_.nt; ++j) {
      e.put_lower(L_.h(k), L_.u(k, j), c * x[L_.u(k, j)]);
      e.put_lower(L_.h(k), L_.u(k + 1, j), c * x[L_.u(k + 1, j)]);
      e.put_lower(L_.u(k, j), L_.u(k, j), c * h);
      e.put_lower(L_.u(k + 1, j), L_.u(k + 1, j), c * h);
      if (!simpson()) continue;
      e.put_lower(L_.h(k), L_.um(k, j), 4.0 * c * x[L_.um(k, j)]);
      e.put_lower(L_.um(k, j), L_.um(k, j), 4.0 * c * h);
    }
  }
  return true;
}

}  // namespace tandem::planner::internal
