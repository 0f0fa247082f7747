#include "tandem/dynamics/hybrid_dynamics_derivatives.hpp"

#include "tandem/dynamics/hybrid_dynamics.hpp"
#include "tandem/dynamics/rnea_derivatives.hpp"

namespace tandem::dynamics {
namespace {

// M, the factor ws.llt of the hybrid matrix A (M with the platform rows and columns of the
// identity) and ws.qdd from it, after the kinematic pass of the RNEA derivatives.
void hybrid_solve(const Model& model, Workspace& ws, const HybridSplit& split,
                  const Eigen::Ref<const Eigen::VectorXd>& q,
                  const Eigen::Ref<const Eigen::VectorXd>& qd,
                  const Eigen::Ref<const Eigen::VectorXd>& u,
                  std::span<const FrameWrench> wrenches) {
  // One kinematic pass gives M and, with the platform accelerations alone, h + M_:p u_p.
  internal::derivative_kinematics(model, ws, q, qd, wrenches);
  for (int i = 0; i < model.nv(); ++i) ws.u_vec[i] = split.is_platform(i) ? u[i] : 0.0;
  internal::derivative_forces(model, ws, qd, ws.u_vec);
  internal::mass_matrix_from_composites(model, ws);
  // A qdd = b with A = M whose platform rows and columns are the identity's, b_p = u_p and
  // b_a = u_a - (h + M_:p u_p)_a holds the platform's and the arm's rows in one symmetric
  // positive definite system of size nv, so the workspace's factor serves any split.
  ws.Hinv = ws.M;
  for (const int p : split.platform()) {
    ws.Hinv.row(p).setZero();
    ws.Hinv.col(p).setZero();
    ws.Hinv(p, p) = 1.0;
  }
  ws.llt.compute(ws.Hinv);
  for (int i = 0; i < model.nv(); ++i) ws.qdd[i] = split.is_platform(i) ? u[i] : u[i] - ws.tau[i];
  ws.llt.solveInPlace(ws.qdd);
}

}  // namespace

void hybrid_dynamics_derivatives(const Model& model, Workspace& ws, const HybridSplit& split,
                                 const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const Eigen::Ref<const Eigen::VectorXd>& qd,
                                 const Eigen::Ref<const Eigen::VectorXd>& u,
                                 std::span<const FrameWrench> wrenches) {
  internal::check_hybrid_arguments("hybrid_dynamics_derivatives", model, split, q.size(), qd.size(),
                                   u.size());
  hybrid_solve(model, ws, split, q, qd, u, wrenches);
  internal::derivative_forces(model, ws, qd, ws.qdd);
  internal::derivative_fill(model, ws);
  // A^-1 once, then products (as in aba_derivatives). Its platform rows and columns are the
  // identity's, so the products' arm rows are -M_aa^-1 (arm rows of the right factor).
  ws.Hinv.setIdentity();
  ws.llt.solveInPlace(ws.Hinv);
  ws.dqdd_dq.noalias() = -ws.Hinv * ws.dtau_dq;
  ws.dqdd_dqd.noalias() = -ws.Hinv * ws.dtau_dqd;
  ws.dqdd_du.noalias() = -ws.Hinv * ws.M;  // platform columns: -M_aa^-1 M_ap
  for (const int a : split.arm()) ws.dqdd_du.col(a) = ws.Hinv.col(a);
  for (const int p : split.platform()) {
    ws.dqdd_dq.row(p).setZero();
    ws.dqdd_dqd.row(p).setZero();
    ws.dqdd_du.row(p).setZero();
    ws.dqdd_du(p, p) = 1.0;
  }
}

}  // namespace tandem::dynamics
