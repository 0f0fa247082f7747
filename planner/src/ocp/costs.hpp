#pragma once
// The costs: J1, the final time (with a re-solve's price of its first phase's time); J2's
// effort, the quadrature of w u^T u over each interval; and the posture term drawing the last
// knot towards home (OcpSettings::posture_weight).
#include <vector>

#include "ocp/term.hpp"

namespace tandem::planner::internal {

class TimeCost : public Term {
 public:
  explicit TimeCost(const Layout& layout);
  /// Added to the cost rate of the first phase's intervals (OcpSolver::resolve).
  double price = 0.0;
  bool cost(const Number* x, double& f) override;
  void add_gradient(const Number* x, Number* grad) override;

 private:
  const Layout& L_;
};

/// Trapezoidal h_k w (|u_k|^2 + |u_k+1|^2) / 2, Simpson h_k w (|u_k|^2 + 4 |u_m|^2 + |u_k+1|^2)
/// / 6.
class EffortCost : public Term {
 public:
  EffortCost(const Layout& layout, double weight);
  bool cost(const Number* x, double& f) override;
  void add_gradient(const Number* x, Number* grad) override;
  void declare_hessian(Sparsity& s) const override;
  bool hessian(const Number* x, double obj_factor, const Number* lambda, Entries& e) override;

 private:
  double rate(const Number* x, int k) const;  ///< interval k's effort rate
  bool simpson() const { return L_.um0 >= 0; }
  const Layout& L_;
  double w_;
};

/// sum over robots and joints of weight_j (q_j(t_f) - home_j)^2 / 2.
class PostureCost : public Term {
 public:
  /// Per robot the configuration drawn to and each joint's weight.
  PostureCost(const Layout& layout, std::vector<Eigen::VectorXd> home,
              std::vector<Eigen::VectorXd> weight);
  bool cost(const Number* x, double& f) override;
  void add_gradient(const Number* x, Number* grad) override;
  void hessian_knots(std::vector<int>& knots) const override;
  void knot_hessian(int k, double obj_factor, const Number* lambda, KnotHessian& H) override;

 private:
  const Layout& L_;
  std::vector<Eigen::VectorXd> home_, weight_;
};

}  // namespace tandem::planner::internal
