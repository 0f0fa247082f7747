#include "ocp/costs.hpp"

namespace tandem::planner::internal {

TimeCost::TimeCost(const Layout& layout) : Term("time"), L_(layout) {}

bool TimeCost::cost(const Number* x, double& f) {
  for (int k = 0; k < L_.K; ++k) f += x[L_.h(k)] * (1.0 + (k < L_.pk(1) ? price : 0.0));
  return true;
}

void TimeCost::add_gradient(const Number*, Number* grad) {
  for (int k = 0; k < L_.K; ++k) grad[L_.h(k)] += 1.0 + (k < L_.pk(1) ? price : 0.0);
}

}  // namespace tandem::planner::internal
