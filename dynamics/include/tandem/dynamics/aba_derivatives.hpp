#pragma once
// Exact derivatives of forward dynamics: with qdd = aba(q, qd, tau) and tau = rnea(q, qd, qdd),
// d qdd / d x = -M^-1 d rnea / d x for x = q, qd, and d qdd / d tau = M^-1.
#include <span>

#include "tandem/dynamics/model.hpp"
#include "tandem/dynamics/workspace.hpp"

namespace tandem::dynamics {

/// Writes ws.qdd, ws.dqdd_dq, ws.dqdd_dqd and ws.Minv (nv x nv each); ws.dtau_dq, ws.dtau_dqd
/// and ws.M are overwritten on the way. Wrenches are held fixed in world-aligned axes.
void aba_derivatives(const Model& model, Workspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& qd,
                     const Eigen::Ref<const Eigen::VectorXd>& tau,
                     std::span<const FrameWrench> wrenches = {});

}  // namespace tandem::dynamics
