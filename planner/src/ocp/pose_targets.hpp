#pragma once
// Terminal and waypoint poses: per target its position (3 rows) and, when prescribed, the
// quaternion vector (3) and the branch inequality (1) at the knot ending its phase.
#include <vector>

#include "ocp/term.hpp"
#include "tandem/planner/pose_error.hpp"

namespace tandem::planner::internal {

class PoseTargets : public Term {
 public:
  struct Target {
    int robot;
    const FrameTarget* target;
    int knot;  ///< where it is met: the end of its phase
    int row;   ///< first constraint row
    int size;  ///< 3 (position) or 7 (with orientation and branch)
  };
  /// Every robot's targets, rows from `row0`.
  PoseTargets(Kinematics& kinematics, int row0);
  const std::vector<Target>& targets() const { return targets_; }
  int rows() const { return rows_; }

  void declare_rows(std::vector<Index>& rows) const override;
  void bounds(Number* g_l, Number* g_u) const override;
  bool value(const Number* x, Number* g) override;
  void declare_jacobian(Sparsity& s) const override;
  bool jacobian(const Number* x, Entries& e) override;
  void hessian_knots(std::vector<int>& knots) const override;
  void knot_hessian(int k, double obj_factor, const Number* lambda, KnotHessian& H) override;

 private:
  bool errors(const Number* x);  ///< into errors_; false on a non-finite iterate
  Kinematics& kin_;
  std::vector<Target> targets_;
  std::vector<PoseError> errors_;
  int rows_ = 0;
};

}  // namespace tandem::planner::internal
