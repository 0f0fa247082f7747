#pragma once
// The collocation defects, 2 nt rows per interval k (rows k 2 nt + j: positions, then
// k 2 nt + nt + j: velocities): trapezoidal and Hermite-Simpson with the INT model (u = qdd),
// trapezoidal with the FD model (u: platform accelerations and arm efforts, qdd from the hybrid
// dynamics).
#include <vector>

#include "ocp/term.hpp"
#include "tandem/dynamics/hybrid_dynamics.hpp"

namespace tandem::planner::internal {

/// y_b - y_a - h / 2 (y'_a + y'_b) for the variable y at index ya of knot k (y' = y + nt).
struct Trapezoid {
  static Number value(const Layout& L, const Number* x, int k, int ya) {
    const int yb = ya + L.block;
    return x[yb] - x[ya] - 0.5 * x[L.h(k)] * (x[ya + L.nt] + x[yb + L.nt]);
  }
  static void declare(const Layout& L, int row, int k, int ya, Sparsity& s) {
    const int yb = ya + L.block;
    for (const int col : {ya, yb, ya + L.nt, yb + L.nt, L.h(k)}) s.add(row, col);
  }
  static void jacobian(const Layout& L, const Number* x, int row, int k, int ya, Entries& e) {
    const int yb = ya + L.block;
    const double h = x[L.h(k)];
    e.put(row, ya, -1.0);
    e.put(row, yb, 1.0);
    e.put(row, ya + L.nt, -0.5 * h);
    e.put(row, yb + L.nt, -0.5 * h);
    e.put(row, L.h(k), -0.5 * (x[ya + L.nt] + x[yb + L.nt]));
  }
};

class TrapezoidalDefects : public Term {
 public:
  explicit TrapezoidalDefects(const Layout& layout);
  void declare_rows(std::vector<Index>& rows) const override;
  bool value(const Number* x, Number* g) override;
  void declare_jacobian(Sparsity& s) const override;
  bool jacobian(const Number* x, Entries& e) override;
  void declare_hessian(Sparsity& s) const override;
  bool hessian(const Number* x, double obj_factor, const Number* lambda, Entries& e) override;

 private:
  const Layout& L_;
};

class HermiteSimpsonDefects : public Term {
 public:
  explicit HermiteSimpsonDefects(const Layout& layout);
  void declare_rows(std::vector<Index>& rows) const override;
  bool value(const Number* x, Number* g) override;
  void declare_jacobian(Sparsity& s) const override;
  bool jacobian(const Number* x, Entries& e) override;
  void declare_hessian(Sparsity& s) const override;
  bool hessian(const Number* x, double obj_factor, const Number* lambda, Entries& e) override;

 private:
  const Layout& L_;
};

/// FD: the velocity rows touch all of a robot's q, qd, u at both knots of the interval. Its
/// Hessian is Ipopt's approximation (none declared).
class ForwardDynamicsDefects : public Term {
 public:
  /// Each grasp's workpiece weighs on its holders in equal shares, as verification counts it.
  ForwardDynamicsDefects(const OcpProblem& problem, const Layout& layout);
  void declare_rows(std::vector<Index>& rows) const override;
  bool value(const Number* x, Number* g) override;
  void declare_jacobian(Sparsity& s) const override;
  bool jacobian(const Number* x, Entries& e) override;

  /// Robot r's accelerations at (q, qd, u).
  const Eigen::VectorXd& dynamics(size_t r, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                  const Eigen::VectorXd& u);
  /// Whether robot r's joint j is a platform joint (driven by acceleration, not effort).
  bool is_platform(size_t r, int j) const { return split_[r].is_platform(j); }
  /// The guess: the controls that give the accelerations held in the u slots of x.
  void controls_from_accelerations(Number* x);

 private:
  struct KnotState;
  KnotState knot_state(const Number* x, size_t r, int k) const;
  bool accelerations(const Number* x);  ///< into qdd_; false on a non-finite iterate
  bool derivatives(const Number* x);    ///< and their derivatives into jacobian_

  const std::vector<OcpRobot>& robots_;
  const Layout& L_;
  std::vector<dynamics::Workspace> ws_;
  std::vector<dynamics::HybridSplit> split_;
  std::vector<std::vector<dynamics::FrameWrench>> payload_;
  Eigen::VectorXd qdd_;  ///< accelerations at every knot, (K + 1) nt
  /// Per knot and robot (index k R + r), [d qdd/dq, d qdd/dqd, d qdd/du], nv x 3 nv.
  std::vector<Eigen::MatrixXd> jacobian_;
};

}  // namespace tandem::planner::internal
