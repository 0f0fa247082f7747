#pragma once
// Recursive Newton-Euler inverse dynamics.
#include <span>

#include "tandem/dynamics/model.hpp"
#include "tandem/dynamics/workspace.hpp"

namespace tandem::dynamics {

/// tau = M(q) qdd + C(q, qd) qd + g(q) - sum_k J_k(q)^T w_k, for joint positions q, velocities qd
/// and accelerations qdd (size nv each) and external wrenches w_k at frames. Writes ws.tau (N m
/// or N) and, on the way, ws.liMi, ws.oMi, ws.v, ws.a, ws.f.
const Eigen::VectorXd& rnea(const Model& model, Workspace& ws,
                            const Eigen::Ref<const Eigen::VectorXd>& q,
                            const Eigen::Ref<const Eigen::VectorXd>& qd,
                            const Eigen::Ref<const Eigen::VectorXd>& qdd,
                            std::span<const FrameWrench> wrenches = {});

/// Gravity torques g(q) (rnea with qd = qdd = 0). Writes ws.tau.
const Eigen::VectorXd& gravity_torques(const Model& model, Workspace& ws,
                                       const Eigen::Ref<const Eigen::VectorXd>& q);

/// Nonlinear effects C(q, qd) qd + g(q) (rnea with qdd = 0). Writes ws.tau.
const Eigen::VectorXd& nonlinear_effects(const Model& model, Workspace& ws,
                                         const Eigen::Ref<const Eigen::VectorXd>& q,
                                         const Eigen::Ref<const Eigen::VectorXd>& qd);

namespace internal {
/// Converts frame wrenches into body-frame wrenches in ws.f_ext (needs ws.oMi).
void set_external_wrenches(const Model& model, Workspace& ws,
                           std::span<const FrameWrench> wrenches);
}  // namespace internal

}  // namespace tandem::dynamics
