#include "tandem/dynamics/rnea.hpp"

#include "tandem/dynamics/check.hpp"
#include "tandem/dynamics/kinematics.hpp"

namespace tandem::dynamics {

namespace internal {
void set_external_wrenches(const Model& model, Workspace& ws,
                           std::span<const FrameWrench> wrenches) {
  for (auto& fe : ws.f_ext) fe.setZero();
  for (const FrameWrench& w : wrenches) {
    if (w.frame < 0 || w.frame >= static_cast<int>(model.frames().size()))
      throw Error("external wrench: frame index " + std::to_string(w.frame) + " out of range");
    const Frame& fr = model.frame(w.frame);
    if (fr.body < 0) continue;  // a wrench on the world moves nothing
    const SE3& oMb = ws.oMi[static_cast<size_t>(fr.body)];
    const Eigen::Vector3d p = frame_placement(model, ws, w.frame).p;
    // World-aligned wrench at the frame origin -> wrench at the world origin -> body frame.
    Vector6 at_origin;
    at_origin.head<3>() = w.wrench.head<3>();
    at_origin.tail<3>() = w.wrench.tail<3>() + p.cross(w.wrench.head<3>());
    ws.f_ext[static_cast<size_t>(fr.body)] += oMb.act_inv_force(at_origin);
  }
}
}  // namespace internal

const Eigen::VectorXd& rnea(const Model& model, Workspace& ws,
                            const Eigen::Ref<const Eigen::VectorXd>& q,
                            const Eigen::Ref<const Eigen::VectorXd>& qd,
                            const Eigen::Ref<const Eigen::VectorXd>& qdd,
                            std::span<const FrameWrench> wrenches) {
  check_size("rnea", "q", q.size(), model.nq());
  check_size("rnea", "qd", qd.size(), model.nv());
  check_size("rnea", "qdd", qdd.size(), model.nv());
  const int n = model.nq();
  // Gravity enters as an upward acceleration of the world (Featherstone's trick).
  Vector6 a0 = Vector6::Zero();
  a0.head<3>() = -model.gravity();
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<size_t>(i);
    const Joint& j = model.joint(i);
    ws.liMi[ui] = joint_transform(j, q[i]);
    const Vector6 vj = ws.S[ui] * qd[i];
    if (j.parent < 0) {
      ws.oMi[ui] = ws.liMi[ui];
      ws.v[ui] = vj;
      ws.a[ui] = ws.liMi[ui].act_inv_motion(a0) + ws.S[ui] * qdd[i];
    } else {
      const auto up = static_cast<size_t>(j.parent);
      ws.oMi[ui] = ws.oMi[up] * ws.liMi[ui];
      ws.v[ui] = ws.liMi[ui].act_inv_motion(ws.v[up]) + vj;
      ws.a[ui] =
          ws.liMi[ui].act_inv_motion(ws.a[up]) + ws.S[ui] * qdd[i] + cross_motion(ws.v[ui], vj);
    }
    const Inertia& I = model.inertias()[ui];
    ws.f[ui] = I * ws.a[ui] + cross_force(ws.v[ui], I * ws.v[ui]);
  }
  if (!wrenches.empty()) {
    internal::set_external_wrenches(model, ws, wrenches);
    for (int i = 0; i < n; ++i) ws.f[static_cast<size_t>(i)] -= ws.f_ext[static_cast<size_t>(i)];
  }
  for (int i = n - 1; i >= 0; --i) {
    const auto ui = static_cast<size_t>(i);
    ws.tau[i] = ws.S[ui].dot(ws.f[ui]);
    const int p = model.joint(i).parent;
    if (p >= 0) ws.f[static_cast<size_t>(p)] += ws.liMi[ui].act_force(ws.f[ui]);
  }
  return ws.tau;
}

const Eigen::VectorXd& gravity_torques(const Model& model, Workspace& ws,
                                       const Eigen::Ref<const Eigen::VectorXd>& q) {
  ws.qdd.setZero();  // reused as the zero vector: no allocation
  return rnea(model, ws, q, ws.qdd, ws.qdd);
}

const Eigen::VectorXd& nonlinear_effects(const Model& model, Workspace& ws,
                                         const Eigen::Ref<const Eigen::VectorXd>& q,
                                         const Eigen::Ref<const Eigen::VectorXd>& qd) {
  ws.qdd.setZero();
  return rnea(model, ws, q, qd, ws.qdd);
}

}  // namespace tandem::dynamics
