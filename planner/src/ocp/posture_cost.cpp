#include "ocp/costs.hpp"

namespace tandem::planner::internal {

PostureCost::PostureCost(const Layout& layout, std::vector<Eigen::VectorXd> home,
                         std::vector<Eigen::VectorXd> weight)
    : Term("posture"), L_(layout), home_(std::move(home)), weight_(std::move(weight)) {}

bool PostureCost::cost(const Number* x, double& f) {
  for (size_t r = 0; r < home_.size(); ++r)
    for (Eigen::Index j = 0; j < home_[r].size(); ++j) {
      const double d = x[L_.q(L_.K, static_cast<int>(r), static_cast<int>(j))] - home_[r][j];
      f += 0.5 * weight_[r][j] * d * d;
    }
  return true;
}

void PostureCost::add_gradient(const Number* x, Number* grad) {
  for (size_t r = 0; r < home_.size(); ++r)
    for (Eigen::Index j = 0; j < home_[r].size(); ++j) {
      const int i = L_.q(L_.K, static_cast<int>(r), static_cast<int>(j));
      grad[i] += weight_[r][j] * (x[i] - home_[r][j]);
    }
}

void PostureCost::hessian_knots(std::vector<int>& knots) const {
  knots.push_back(L_.K);
}

void PostureCost::knot_hessian(int, double obj_factor, const Number*, KnotHessian& H) {
  for (size_t r = 0; r < home_.size(); ++r) H.block(r).diagonal() += obj_factor * weight_[r];
}

}  // namespace tandem::planner::internal
