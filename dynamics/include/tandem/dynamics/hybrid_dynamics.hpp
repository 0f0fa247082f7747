#pragma once
// The paper's FD model (eq. 9) as hybrid dynamics: platform joints follow their commanded
// accelerations, arm joints their efforts, with the coupling through the mass matrix kept.
#include <span>

#include "tandem/dynamics/hybrid_split.hpp"
#include "tandem/dynamics/model.hpp"
#include "tandem/dynamics/workspace.hpp"

namespace tandem::dynamics {

/// Joint accelerations for positions q, velocities qd and controls u (size nv each; u in joint
/// order, see HybridSplit): qdd_p = u_p on the platform, and on the arm
///   M_aa qdd_a = u_a - h_a(q, qd) - M_ap u_p,   h = C(q, qd) qd + g(q) - sum_k J_k^T w_k,
/// i.e. the arm rows of rnea(q, qd, qdd) equal u_a. An empty platform gives aba, a full one
/// qdd = u. Writes ws.qdd; ws.tau, ws.M, ws.Hinv and the factor ws.llt are overwritten.
const Eigen::VectorXd& hybrid_dynamics(const Model& model, Workspace& ws, const HybridSplit& split,
                                       const Eigen::Ref<const Eigen::VectorXd>& q,
                                       const Eigen::Ref<const Eigen::VectorXd>& qd,
                                       const Eigen::Ref<const Eigen::VectorXd>& u,
                                       std::span<const FrameWrench> wrenches = {});

/// The inverse: the controls that give accelerations qdd, u_p = qdd_p and u_a = rnea(q, qd,
/// qdd)_a. Maps integrator-chain (INT) trajectories, whose controls are qdd, into FD controls.
/// Writes ws.control (size nv, joint order) and ws.tau (all of rnea) on the way.
const Eigen::VectorXd& hybrid_inverse_dynamics(const Model& model, Workspace& ws,
                                               const HybridSplit& split,
                                               const Eigen::Ref<const Eigen::VectorXd>& q,
                                               const Eigen::Ref<const Eigen::VectorXd>& qd,
                                               const Eigen::Ref<const Eigen::VectorXd>& qdd,
                                               std::span<const FrameWrench> wrenches = {});

namespace internal {
/// Size checks of the hybrid algorithms, naming `function`.
void check_hybrid_arguments(const char* function, const Model& model, const HybridSplit& split,
                            long q, long qd, long u);
}  // namespace internal

}  // namespace tandem::dynamics
