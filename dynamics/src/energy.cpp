#include "tandem/dynamics/energy.hpp"

#include "tandem/dynamics/check.hpp"
#include "tandem/dynamics/kinematics.hpp"

namespace tandem::dynamics {

double kinetic_energy(const Model& model, Workspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                      const Eigen::Ref<const Eigen::VectorXd>& qd) {
  check_size("kinetic_energy", "qd", qd.size(), model.nv());
  forward_kinematics(model, ws, q);  // checks q
  double T = 0.0;
  for (int i = 0; i < model.nv(); ++i) {
    const auto ui = static_cast<size_t>(i);
    const int p = model.parent(i);
    ws.v[ui] = ws.S[ui] * qd[i];
    if (p >= 0) ws.v[ui] += ws.liMi[ui].act_inv_motion(ws.v[static_cast<size_t>(p)]);
    T += 0.5 * ws.v[ui].dot(model.inertias()[ui] * ws.v[ui]);
  }
  return T;
}

double potential_energy(const Model& model, Workspace& ws,
                        const Eigen::Ref<const Eigen::VectorXd>& q) {
  forward_kinematics(model, ws, q);
  double V = 0.0;
  for (int i = 0; i < model.nv(); ++i) {
    const Inertia& I = model.inertias()[static_cast<size_t>(i)];
    V -= I.mass * model.gravity().dot(ws.oMi[static_cast<size_t>(i)].act_point(I.com));
  }
  return V;
}

}  // namespace tandem::dynamics
