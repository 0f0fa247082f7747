#include "tandem/dynamics/aba_derivatives.hpp"

#include "tandem/dynamics/check.hpp"
#include "tandem/dynamics/rnea_derivatives.hpp"

namespace tandem::dynamics {

void aba_derivatives(const Model& model, Workspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& qd,
                     const Eigen::Ref<const Eigen::VectorXd>& tau,
                     std::span<const FrameWrench> wrenches) {
  check_size("aba_derivatives", "q", q.size(), model.nq());
  check_size("aba_derivatives", "qd", qd.size(), model.nv());
  check_size("aba_derivatives", "tau", tau.size(), model.nv());
  // The kinematic pass of the RNEA derivatives gives M and, with qdd = 0, the bias torques, so
  // qdd = M^-1 (tau - bias) comes from the factor needed anyway, without a separate ABA.
  internal::derivative_kinematics(model, ws, q, qd, wrenches);
  ws.qdd.setZero();
  internal::derivative_forces(model, ws, qd, ws.qdd);
  internal::mass_matrix_from_composites(model, ws);
  // M^-1 once, then products: for nv <= 30 Eigen's dense kernels beat tree-sparse solves
  // (bench/README.md). Nothing allocates: the factor is sized in the workspace and the products
  // are small enough for Eigen's stack.
  ws.llt.compute(ws.M);
  ws.Minv.setIdentity();
  ws.llt.solveInPlace(ws.Minv);
  ws.u_vec = tau - ws.tau;
  ws.qdd.noalias() = ws.Minv * ws.u_vec;
  internal::derivative_forces(model, ws, qd, ws.qdd);
  internal::derivative_fill(model, ws);
  ws.dqdd_dq.noalias() = -ws.Minv * ws.dtau_dq;
  ws.dqdd_dqd.noalias() = -ws.Minv * ws.dtau_dqd;
}

}  // namespace tandem::dynamics
