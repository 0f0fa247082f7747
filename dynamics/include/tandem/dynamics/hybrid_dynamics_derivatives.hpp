#pragma once
// Exact derivatives of the hybrid (FD) model, by the implicit function theorem on the arm rows
// of inverse dynamics: with qdd = hybrid_dynamics(q, qd, u) and A the hybrid matrix (M_aa on the
// arm block, identity on the platform block),
//   d qdd_a / d x = -M_aa^-1 d rnea_a / d x  (x = q, qd),   d qdd_p / d x = 0,
//   d qdd_a / d u_p = -M_aa^-1 M_ap,  d qdd_a / d u_a = M_aa^-1,  d qdd_p / d u_p = I.
#include <span>

#include "tandem/dynamics/hybrid_split.hpp"
#include "tandem/dynamics/model.hpp"
#include "tandem/dynamics/workspace.hpp"

namespace tandem::dynamics {

/// For q, qd, u as in hybrid_dynamics, writes ws.qdd, ws.dqdd_dq, ws.dqdd_dqd, ws.dqdd_du
/// (nv x nv each, u in joint order) and ws.Hinv = A^-1; ws.dtau_dq, ws.dtau_dqd (rnea's, at
/// the resulting qdd), ws.tau and ws.M are overwritten on the way. Wrenches are held fixed in
/// world-aligned axes.
void hybrid_dynamics_derivatives(const Model& model, Workspace& ws, const HybridSplit& split,
                                 const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const Eigen::Ref<const Eigen::VectorXd>& qd,
                                 const Eigen::Ref<const Eigen::VectorXd>& u,
                                 std::span<const FrameWrench> wrenches = {});

}  // namespace tandem::dynamics
