#pragma once
// Kinetic and potential energy of the multi-body, for energy-balance checks of simulations and
// integrators.
#include "tandem/dynamics/model.hpp"
#include "tandem/dynamics/workspace.hpp"

namespace tandem::dynamics {

/// 1/2 sum_i v_i^T I_i v_i (J) from the body twists at positions q and velocities qd (size nv
/// each); equals 1/2 qd^T M(q) qd. Writes ws.liMi, ws.oMi, ws.v.
double kinetic_energy(const Model& model, Workspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                      const Eigen::Ref<const Eigen::VectorXd>& qd);

/// -sum_i m_i g . c_i (J), c_i the world position of body i's centre of mass, zero at height
/// zero. Writes ws.liMi, ws.oMi.
double potential_energy(const Model& model, Workspace& ws,
                        const Eigen::Ref<const Eigen::VectorXd>& q);

}  // namespace tandem::dynamics
