#include "tandem/dynamics/aba_derivatives.hpp"

#include "tandem/dynamics/aba.hpp"
#include "tandem/dynamics/rnea_derivatives.hpp"

namespace tandem::dynamics {

void aba_derivatives(const Model& model, Workspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& qd,
                     const Eigen::Ref<const Eigen::VectorXd>& tau,
                     std::span<const FrameWrench> wrenches) {
  aba(model, ws, q, qd, tau, wrenches);
  rnea_derivatives(model, ws, q, qd, ws.qdd, wrenches);
  // M^-1 once, then two products: for nv <= 30 Eigen's dense kernels beat tree-sparse solves
  // (measured: a Featherstone LTL solve was 30 % slower for the dual arm). Nothing allocates:
  // the factor is sized in the workspace and the products are small enough for Eigen's stack.
  ws.llt.compute(ws.M);
  ws.Minv.setIdentity();
  ws.llt.solveInPlace(ws.Minv);
  ws.dqdd_dq.noalias() = -ws.Minv * ws.dtau_dq;
  ws.dqdd_dqd.noalias() = -ws.Minv * ws.dtau_dqd;
}

}  // namespace tandem::dynamics
