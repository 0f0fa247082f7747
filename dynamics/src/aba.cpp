#include "tandem/dynamics/aba.hpp"

#include "tandem/dynamics/check.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "tandem/dynamics/rnea.hpp"

namespace tandem::dynamics {
namespace {

// Moves a spatial inertia (rigid, articulated or composite) from a body frame to its parent's,
// I_p = A I_c A^T with A = [[R, 0], [[p]x R, R]] the force transform of liMi = (R, p): a rotation
// of the three 3x3 blocks, then a shift by p. A third of the flops of two 6x6 products.
Matrix6 inertia_to_parent(const SE3& liMi, const Matrix6& A) {
  const Eigen::Matrix3d& R = liMi.R;
  const Eigen::Matrix3d M = R * A.topLeftCorner<3, 3>() * R.transpose();
  const Eigen::Matrix3d H = R * A.topRightCorner<3, 3>() * R.transpose();
  const Eigen::Matrix3d J = R * A.bottomRightCorner<3, 3>() * R.transpose();
  const Eigen::Matrix3d T = skew(liMi.p);
  const Eigen::Matrix3d L = T * M + H.transpose();
  Matrix6 out;
  out.topLeftCorner<3, 3>() = M;
  out.topRightCorner<3, 3>() = L.transpose();
  out.bottomLeftCorner<3, 3>() = L;
  out.bottomRightCorner<3, 3>() = J + T * H - L * T;
  return out;
}

}  // namespace

namespace internal {

const Eigen::VectorXd& articulated_body(const Model& model, Workspace& ws,
                                        const Eigen::Ref<const Eigen::VectorXd>& q,
                                        const Eigen::Ref<const Eigen::VectorXd>& qd,
                                        const Eigen::Ref<const Eigen::VectorXd>& u,
                                        const HybridSplit* split,
                                        std::span<const FrameWrench> wrenches) {
  auto prescribed = [split](int i) { return split != nullptr && split->is_platform(i); };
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
    const int p = model.parent(i);
    if (prescribed(i)) {
      // A joint of given acceleration hands its whole articulated inertia to its parent, with
      // the bias of that acceleration (Featherstone's hybrid dynamics).
      if (p < 0) continue;
      const Vector6 pa = ws.pA[ui] + ws.IA[ui] * (ws.c[ui] + ws.S[ui] * u[i]);
      const auto up = static_cast<size_t>(p);
      ws.IA[up] += inertia_to_parent(ws.liMi[ui], ws.IA[ui]);
      ws.pA[up] += ws.liMi[ui].act_force(pa);
      continue;
    }
    ws.U[ui].noalias() = ws.IA[ui] * ws.S[ui];
    ws.D[ui] = ws.S[ui].dot(ws.U[ui]);
    ws.u[ui] = u[i] - ws.S[ui].dot(ws.pA[ui]);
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
    const int p = model.parent(i);
    const Vector6 a_parent = ws.liMi[ui].act_inv_motion(p < 0 ? a0 : ws.a[static_cast<size_t>(p)]);
    ws.a[ui] = a_parent + ws.c[ui];
    ws.qdd[i] = prescribed(i) ? u[i] : (ws.u[ui] - ws.U[ui].dot(ws.a[ui])) / ws.D[ui];
    ws.a[ui] += ws.S[ui] * ws.qdd[i];
  }
  return ws.qdd;
}

}  // namespace internal

const Eigen::VectorXd& aba(const Model& model, Workspace& ws,
                           const Eigen::Ref<const Eigen::VectorXd>& q,
                           const Eigen::Ref<const Eigen::VectorXd>& qd,
                           const Eigen::Ref<const Eigen::VectorXd>& tau,
                           std::span<const FrameWrench> wrenches) {
  check_size("aba", "q", q.size(), model.nq());
  check_size("aba", "qd", qd.size(), model.nv());
  check_size("aba", "tau", tau.size(), model.nv());
  return internal::articulated_body(model, ws, q, qd, tau, nullptr, wrenches);
}

// In the world frame (as Pinocchio's CRBA): composite inertias add by components without
// transforms, and M(i, j) = S_i . (Ic_j S_j) for each ancestor i of j.
const Eigen::MatrixXd& crba(const Model& model, Workspace& ws,
                            const Eigen::Ref<const Eigen::VectorXd>& q) {
  forward_kinematics(model, ws, q);
  const int n = model.nq();
  ws.M.setZero();  // entries of joints on different branches stay zero
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<size_t>(i);
    ws.oIo[ui] = OriginInertia::from(model.inertias()[ui], ws.oMi[ui]);
    ws.oS[ui] = world_motion_subspace(model.joint(i), ws.oMi[ui]);
  }
  for (int i = n - 1; i >= 0; --i) {
    const auto ui = static_cast<size_t>(i);
    const int p = model.parent(i);
    if (p >= 0) ws.oIo[static_cast<size_t>(p)] += ws.oIo[ui];
    const Vector6 F = ws.oIo[ui] * ws.oS[ui];
    // Column i, upper part: contiguous writes; the lower triangle is mirrored once below.
    for (int j = i; j >= 0; j = model.parent(j)) ws.M(j, i) = ws.oS[static_cast<size_t>(j)].dot(F);
  }
  ws.M.triangularView<Eigen::StrictlyLower>() = ws.M.transpose();
  return ws.M;
}

}  // namespace tandem::dynamics
