#pragma once
// Exact analytical derivatives of inverse dynamics, in the world frame (after Carpentier and
// Mansard, "Analytical derivatives of rigid body dynamics algorithms", RSS 2018, derived again
// for [linear; angular] vectors and world-fixed external wrenches; see rnea_derivatives.cpp).
#include <span>

#include "tandem/dynamics/model.hpp"
#include "tandem/dynamics/workspace.hpp"

namespace tandem::dynamics {

/// d tau / d q and d tau / d qd of tau = rnea(q, qd, qdd, wrenches), with the wrenches held
/// fixed in world-aligned axes at their frames (as a payload's weight is). Writes ws.dtau_dq,
/// ws.dtau_dqd (nv x nv), ws.tau and, as a by-product, ws.M (= d tau / d qdd).
void rnea_derivatives(const Model& model, Workspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                      const Eigen::Ref<const Eigen::VectorXd>& qd,
                      const Eigen::Ref<const Eigen::VectorXd>& qdd,
                      std::span<const FrameWrench> wrenches = {});

namespace internal {
// The passes of rnea_derivatives, shared with aba_derivatives (which solves for qdd between
// them instead of running ABA first).
/// Placements, twists, per-body inertias, bias forces (with the wrenches) and the subtree sums
/// of inertia and Coriolis blocks: everything that does not depend on qdd.
void derivative_kinematics(const Model& model, Workspace& ws,
                           const Eigen::Ref<const Eigen::VectorXd>& q,
                           const Eigen::Ref<const Eigen::VectorXd>& qd,
                           std::span<const FrameWrench> wrenches);
/// Accelerations and subtree forces for qdd; writes ws.tau.
void derivative_forces(const Model& model, Workspace& ws,
                       const Eigen::Ref<const Eigen::VectorXd>& qd,
                       const Eigen::Ref<const Eigen::VectorXd>& qdd);
/// ws.M from the composite inertias; leaves ws.U = Ic S per body for derivative_fill.
void mass_matrix_from_composites(const Model& model, Workspace& ws);
/// ws.dtau_dq and ws.dtau_dqd from the passes above (mass_matrix_from_composites included).
void derivative_fill(const Model& model, Workspace& ws);
}  // namespace internal

}  // namespace tandem::dynamics
