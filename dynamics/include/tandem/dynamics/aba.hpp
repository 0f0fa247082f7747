#pragma once
// Articulated-body forward dynamics and the composite-rigid-body mass matrix.
#include <span>

#include "tandem/dynamics/hybrid_split.hpp"
#include "tandem/dynamics/model.hpp"
#include "tandem/dynamics/workspace.hpp"

namespace tandem::dynamics {

/// Joint accelerations qdd = M(q)^-1 (tau - C(q, qd) qd - g(q) + sum_k J_k^T w_k) for positions q,
/// velocities qd and efforts tau (size nv each) and external wrenches at frames. Writes ws.qdd.
const Eigen::VectorXd& aba(const Model& model, Workspace& ws,
                           const Eigen::Ref<const Eigen::VectorXd>& q,
                           const Eigen::Ref<const Eigen::VectorXd>& qd,
                           const Eigen::Ref<const Eigen::VectorXd>& tau,
                           std::span<const FrameWrench> wrenches = {});

/// Joint-space mass matrix M(q), nv x nv, symmetric positive definite. Writes ws.M (both
/// triangles).
const Eigen::MatrixXd& crba(const Model& model, Workspace& ws,
                            const Eigen::Ref<const Eigen::VectorXd>& q);

namespace internal {
/// The articulated-body passes behind aba and hybrid_dynamics: joints the split marks as platform
/// follow their acceleration u[i], the others their effort u[i] (all of them for a null split).
/// No argument checks.
const Eigen::VectorXd& articulated_body(const Model& model, Workspace& ws,
                                        const Eigen::Ref<const Eigen::VectorXd>& q,
                                        const Eigen::Ref<const Eigen::VectorXd>& qd,
                                        const Eigen::Ref<const Eigen::VectorXd>& u,
                                        const HybridSplit* split,
                                        std::span<const FrameWrench> wrenches);
}  // namespace internal

}  // namespace tandem::dynamics
