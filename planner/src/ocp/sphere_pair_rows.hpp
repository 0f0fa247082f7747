#pragma once
// Sphere pairs (self and inter-robot) at least the collision margin apart: one row per screened
// (knot, pair), the rows the driver gives it.
#include <vector>

#include "ocp/term.hpp"
#include "tandem/planner/sphere_pairs.hpp"

namespace tandem::planner::internal {

class SpherePairRows : public Term {
 public:
  struct Row {
    int row, knot, pair;  ///< pair: index into pairs()
  };
  SpherePairRows(Kinematics& kinematics, const OcpSettings& settings);
  const std::vector<SpherePair>& pairs() const { return pairs_; }
  /// The rows in force, sorted by knot.
  void set_rows(std::vector<Row> rows) { rows_ = std::move(rows); }
  /// Surface distance of a pair with the kinematics of its knot in place.
  double separation(const SpherePair& p);

  void declare_rows(std::vector<Index>& rows) const override;
  void bounds(Number* g_l, Number* g_u) const override;
  bool value(const Number* x, Number* g) override;
  void declare_jacobian(Sparsity& s) const override;
  bool jacobian(const Number* x, Entries& e) override;
  void hessian_knots(std::vector<int>& knots) const override;
  void knot_hessian(int k, double obj_factor, const Number* lambda, KnotHessian& H) override;

 private:
  double distance(const SpherePair& p);  ///< and its gradients into gradient_

  Kinematics& kin_;
  const OcpSettings& settings_;
  std::vector<SpherePair> pairs_;
  std::vector<Row> rows_;
  std::vector<Eigen::VectorXd> gradient_;  ///< per robot
};

}  // namespace tandem::planner::internal
