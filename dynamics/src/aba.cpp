#include "tandem/dynamics/aba.hpp"

#include "tandem/dynamics/check.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "tandem/dynamics/rnea.hpp"

namespace tandem::dynamics {
namespace {

// X^T A X for the motion transform X = iX_parent (A in the child frame, result in the parent):
// moves an articulated or composite inertia from a body to its parent.
Matrix6 inertia_to_parent(const SE3& liMi, const Matrix6& A) {
  const Matrix6 X = liMi.inverse().motion_matrix();
  return X.transpose() * A * X;
}

}  // namespace

const Eigen::VectorXd& aba(const Model& model, Workspace& ws,
                           const Eigen::Ref<const Eigen::VectorXd>& q,
                           const Eigen::Ref<const Eigen::VectorXd>& qd,
                           const Eigen::Ref<const Eigen::VectorXd>& tau,
                           std::span<const FrameWrench> wrenches) {
  check_size("aba", "q", q.size(), model.nq());
  check_size("aba", "qd", qd.size(), model.nv());
  check_size("aba", "tau", tau.size(), model.nv());
  const int n = model.nq();
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<size_t>(i);
    const Joint& j = model.joint(i);
    ws.liMi[ui] = joint_transform(j, q[i]);
    const Vector6 vj = ws.S[ui] * qd[i];
    if (j.parent < 0) {
      ws.oMi[ui] = ws.liMi[ui];
      ws.v[ui] = vj;
      ws.c[ui].setZero();
    } else {
      const auto up = static_cast<size_t>(j.parent);
      ws.oMi[ui] = ws.oMi[up] * ws.liMi[ui];
      ws.v[ui] = ws.liMi[ui].act_inv_motion(ws.v[up]) + vj;
      ws.c[ui] = cross_motion(ws.v[ui], vj);
    }
    ws.IA[ui] = ws.I6[ui];
    ws.pA[ui] = cross_force(ws.v[ui], model.inertias()[ui] * ws.v[ui]);
  }
  if (!wrenches.empty()) {
    internal::set_external_wrenches(model, ws, wrenches);
    for (int i = 0; i < n; ++i) ws.pA[static_cast<size_t>(i)] -= ws.f_ext[static_cast<size_t>(i)];
  }
  for (int i = n - 1; i >= 0; --i) {
    const auto ui = static_cast<size_t>(i);
    ws.U[ui].noalias() = ws.IA[ui] * ws.S[ui];
    ws.D[ui] = ws.S[ui].dot(ws.U[ui]);
    ws.u[ui] = tau[i] - ws.S[ui].dot(ws.pA[ui]);
    const int p = model.joint(i).parent;
    if (p < 0) continue;
    const Matrix6 Ia = ws.IA[ui] - ws.U[ui] * ws.U[ui].transpose() / ws.D[ui];
    const Vector6 pa = ws.pA[ui] + Ia * ws.c[ui] + ws.U[ui] * (ws.u[ui] / ws.D[ui]);
    const auto up = static_cast<size_t>(p);
    ws.IA[up] += inertia_to_parent(ws.liMi[ui], Ia);
    ws.pA[up] += ws.liMi[ui].act_force(pa);
  }
  Vector6 a0 = Vector6::Zero();
  a0.head<3>() = -model.gravity();
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<size_t>(i);
    const int p = model.joint(i).parent;
    const Vector6 a_parent = ws.liMi[ui].act_inv_motion(p < 0 ? a0 : ws.a[static_cast<size_t>(p)]);
    ws.a[ui] = a_parent + ws.c[ui];
    ws.qdd[i] = (ws.u[ui] - ws.U[ui].dot(ws.a[ui])) / ws.D[ui];
    ws.a[ui] += ws.S[ui] * ws.qdd[i];
  }
  return ws.qdd;
}

const Eigen::MatrixXd& crba(const Model& model, Workspace& ws,
                            const Eigen::Ref<const Eigen::VectorXd>& q) {
  forward_kinematics(model, ws, q);
  const int n = model.nq();
  ws.M.setZero();  // entries of joints on different branches stay zero
  for (int i = 0; i < n; ++i) ws.IA[static_cast<size_t>(i)] = ws.I6[static_cast<size_t>(i)];
  for (int i = n - 1; i >= 0; --i) {
    const auto ui = static_cast<size_t>(i);
    Vector6 F = ws.IA[ui] * ws.S[ui];
    ws.M(i, i) = ws.S[ui].dot(F);
    int j = i;
    while (model.joint(j).parent >= 0) {
      F = ws.liMi[static_cast<size_t>(j)].act_force(F);
      j = model.joint(j).parent;
      ws.M(i, j) = ws.M(j, i) = ws.S[static_cast<size_t>(j)].dot(F);
    }
    const int p = model.joint(i).parent;
    if (p >= 0) ws.IA[static_cast<size_t>(p)] += inertia_to_parent(ws.liMi[ui], ws.IA[ui]);
  }
  return ws.M;
}

}  // namespace tandem::dynamics
