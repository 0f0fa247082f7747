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
  // In-place Cholesky solves: no temporaries, so nothing is allocated.
  ws.llt.compute(ws.M);
  ws.Minv.setIdentity();
  ws.llt.solveInPlace(ws.Minv);
  ws.dqdd_dq = -ws.dtau_dq;
  ws.llt.solveInPlace(ws.dqdd_dq);
  ws.dqdd_dqd = -ws.dtau_dqd;
  ws.llt.solveInPlace(ws.dqdd_dqd);
}

}  // namespace tandem::dynamics
