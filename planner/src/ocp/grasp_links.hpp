#pragma once
// Grasps: each other holder of a workpiece against its first holder at knots 1..K (knot 0 is the
// fixed start), rigid (3 world rows: TCP j where the grasp put it in TCP i's frame) or the
// paper's form (1 row: the TCPs' distance kept), then 3 rows of relative orientation.
#include <vector>

#include "ocp/term.hpp"
#include "tandem/dynamics/collision.hpp"

namespace tandem::planner::internal {

class GraspLinks : public Term {
 public:
  /// The problem's grasps (their offsets from grasp_offset), rows from `row0`.
  GraspLinks(const OcpProblem& problem, Kinematics& kinematics, int row0);
  /// Rows per knot.
  int rows_per_knot() const { return link_rows_; }
  bool empty() const { return links_.empty(); }

  void declare_rows(std::vector<Index>& rows) const override;
  bool value(const Number* x, Number* g) override;
  void declare_jacobian(Sparsity& s) const override;
  bool jacobian(const Number* x, Entries& e) override;
  void hessian_knots(std::vector<int>& knots) const override;
  void knot_hessian(int k, double obj_factor, const Number* lambda, KnotHessian& H) override;

 private:
  /// A grasp's holder j against its first holder i, with the scratch of its evaluation.
  struct Link {
    int ri, fi, rj, fj;
    GraspForm form;
    int rows;                            ///< 6 (rigid) or 4 (paper)
    int row;                             ///< first row within a knot's grasp rows
    dynamics::SE3 offset;                ///< TCP j in TCP i's frame at the start
    double distance;                     ///< |offset.p|, the paper's constant distance
    dynamics::SphereGroup tcp_i, tcp_j;  ///< zero-radius spheres at the TCPs: their distance
    Eigen::Matrix<double, 6, 1> value;
    Eigen::Matrix<double, 6, Eigen::Dynamic> J_i, J_j;  ///< J_i holds the sum on one robot
    Eigen::Matrix3Xd Jp_i, Jp_j, Jo_i, Jo_j;
    Eigen::VectorXd g_i, g_j;
    Eigen::MatrixXd H_ba;  ///< d^2 / dq_j dq_i, nv_j x nv_i
  };
  int row(int k, const Link& l) const { return row0_ + (k - 1) * link_rows_ + l.row; }
  void evaluate(Link& l);  ///< the rows and Jacobians, the knot's kinematics in place
  void add_hessian(Link& l, const Number* weights, KnotHessian& H);

  Kinematics& kin_;
  std::vector<Link> links_;
  int row0_ = 0, link_rows_ = 0;
};

}  // namespace tandem::planner::internal
