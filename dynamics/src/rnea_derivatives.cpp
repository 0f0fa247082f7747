#include "tandem/dynamics/rnea_derivatives.hpp"

#include "tandem/dynamics/check.hpp"
#include "tandem/dynamics/kinematics.hpp"

// Derivation, all in world coordinates. For body k below joint j (j an ancestor of k or k):
//   dS_k/dq_j = S_j x S_k,  dv_k/dq_j = S_j x (v_k - v_p),  p = parent(j),
//   da_k/dq_j = S_j x (a_k - a_p) + c_j x (v_k - v_p),  c_j = v_p x S_j  (= dS_j/dt),
//   dI_k/dq_j = S_j x* I_k - I_k S_j x,
//   dv_k/dqd_j = S_j,  da_k/dqd_j = S_j x v_k + 2 c_j.
// With h_k = I_k v_k and f_k = I_k a_k + v_k x* h_k this gives
//   df_k/dq_j = S_j x* f_k + I_k psi_j + B_k c_j,  psi_j = a_p x S_j + v_p x c_j,
//   df_k/dqd_j = B_k S_j + 2 I_k c_j,  B_k = -I_k (v_k x) + (v_k x*) I_k + (h_k x-bar),
// where (h x-bar) m = m x* h. With subtree sums Ic, Bc, F and tau_i = S_i^T F_i:
//   i in subtree(j):  dtau_i/dq_j = S_i^T (Ic_i psi_j + Bc_i c_j)   (the S_j x* F_i term cancels
//                     against dS_i/dq_j^T F_i),  dtau_i/dqd_j = S_i^T (Bc_i S_j + 2 Ic_i c_j);
//   i above j:        dtau_i/dq_j = S_i^T (S_j x* F_j + Ic_j psi_j + Bc_j c_j),
//                     dtau_i/dqd_j = S_i^T (Bc_j S_j + 2 Ic_j c_j).
// A wrench fixed in world axes at a point p of body k does not turn with the body: its
// derivative is the turning one, S_j x* (-w_k), plus the force (w_ang(S_j) x F) at p with the
// moment w_ang(S_j) x n, i.e. E_k w_ang(S_j) with E_k = [-(F x); -(n x) - (p x)(F x)].
namespace tandem::dynamics {

namespace internal {

void derivative_kinematics(const Model& model, Workspace& ws,
                           const Eigen::Ref<const Eigen::VectorXd>& q,
                           const Eigen::Ref<const Eigen::VectorXd>& qd,
                           std::span<const FrameWrench> wrenches) {
  const int n = model.nq();
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<size_t>(i);
    const int p = model.parent(i);
    ws.liMi[ui] = joint_transform(model.joint(i), q[i]);
    ws.oMi[ui] = p < 0 ? ws.liMi[ui] : ws.oMi[static_cast<size_t>(p)] * ws.liMi[ui];
    const Vector6 vp = p < 0 ? Vector6::Zero() : ws.ov[static_cast<size_t>(p)];
    const Vector6& S = ws.oS[ui] = world_motion_subspace(model.joint(i), ws.oMi[ui]);
    const Vector6& v = ws.ov[ui] = vp + S * qd[i];
    ws.oc[ui] = cross_motion(vp, S);
    const OriginInertia& I = ws.oIb[ui] = OriginInertia::from(model.inertias()[ui], ws.oMi[ui]);
    const Vector6 h = I * v;
    ws.of0[ui] = cross_force(v, h);
    // B = [[0, -2 [h_lin]x], [0, B22]]: the linear columns vanish, so B is kept as h_lin and the
    // 3x3 block B22 = [w]x I_o - I_o [w]x - ([v]x [m c]x + [m c]x [v]x) - [h_ang]x.
    const Eigen::Vector3d w = v.tail<3>(), vl = v.head<3>(), mc = I.first_moment;
    const Eigen::Matrix3d X = skew(w) * I.rotational;
    CompositeCoriolis& B = ws.oBc[ui];
    B.h_lin = h.head<3>();
    B.B22 = X + X.transpose() - mc * vl.transpose() - vl * mc.transpose() - skew(h.tail<3>());
    B.B22.diagonal().array() += 2.0 * vl.dot(mc);
    ws.oIo[ui] = I;
    ws.oEc[ui].setZero();
  }
  for (const FrameWrench& w : wrenches) {
    if (w.frame < 0 || w.frame >= static_cast<int>(model.frames().size()))
      throw Error("external wrench: frame index " + std::to_string(w.frame) + " out of range");
    const int b = model.frame(w.frame).body;
    if (b < 0) continue;
    const auto ub = static_cast<size_t>(b);
    const Eigen::Vector3d p = frame_placement(model, ws, w.frame).p;
    const Eigen::Vector3d F = w.wrench.head<3>(), m = w.wrench.tail<3>();
    ws.of0[ub].head<3>() -= F;
    ws.of0[ub].tail<3>() -= m + p.cross(F);
    ws.oEc[ub].topRows<3>() -= skew(F);
    ws.oEc[ub].bottomRows<3>() -= skew(m) + skew(p) * skew(F);
  }
  // Subtree sums of what does not depend on qdd.
  for (int i = n - 1; i >= 0; --i) {
    const int p = model.parent(i);
    if (p < 0) continue;
    const auto ui = static_cast<size_t>(i), up = static_cast<size_t>(p);
    ws.oIo[up] += ws.oIo[ui];
    ws.oBc[up].h_lin += ws.oBc[ui].h_lin;
    ws.oBc[up].B22 += ws.oBc[ui].B22;
    ws.oEc[up] += ws.oEc[ui];
  }
}

void derivative_forces(const Model& model, Workspace& ws,
                       const Eigen::Ref<const Eigen::VectorXd>& qd,
                       const Eigen::Ref<const Eigen::VectorXd>& qdd) {
  const int n = model.nq();
  Vector6 a0 = Vector6::Zero();
  a0.head<3>() = -model.gravity();
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<size_t>(i);
    const int p = model.parent(i);
    const Vector6& ap = p < 0 ? a0 : ws.oa[static_cast<size_t>(p)];
    const Vector6& S = ws.oS[ui];
    ws.oa[ui] = ap + S * qdd[i] + cross_motion(ws.ov[ui], S) * qd[i];
    const Vector6 vp = p < 0 ? Vector6::Zero() : ws.ov[static_cast<size_t>(p)];
    ws.opsi[ui] = cross_motion(ap, S) + cross_motion(vp, ws.oc[ui]);
    ws.oF[ui] = ws.oIb[ui] * ws.oa[ui] + ws.of0[ui];
  }
  for (int i = n - 1; i >= 0; --i) {
    const auto ui = static_cast<size_t>(i);
    ws.tau[i] = ws.oS[ui].dot(ws.oF[ui]);
    const int p = model.parent(i);
    if (p >= 0) ws.oF[static_cast<size_t>(p)] += ws.oF[ui];
  }
}

void mass_matrix_from_composites(const Model& model, Workspace& ws) {
  ws.M.setZero();
  for (int j = 0; j < model.nq(); ++j) {
    const auto uj = static_cast<size_t>(j);
    ws.U[uj] = ws.oIo[uj] * ws.oS[uj];
    for (int i = j; i >= 0; i = model.parent(i))
      ws.M(i, j) = ws.oS[static_cast<size_t>(i)].dot(ws.U[uj]);
  }
  ws.M.triangularView<Eigen::StrictlyLower>() = ws.M.transpose();
}

void derivative_fill(const Model& model, Workspace& ws) {
  const int n = model.nq();
  // Rows S_i^T Ic_i (ws.U, left by mass_matrix_from_composites; Ic is symmetric) and S_i^T Bc_i
  // once per body; every entry is then a few dot products.
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<size_t>(i);
    ws.pA[ui] = ws.oBc[ui].transpose_times(ws.oS[ui]);
    ws.oe[ui].noalias() = ws.oEc[ui].transpose() * ws.oS[ui];
  }
  ws.dtau_dq.setZero();
  ws.dtau_dqd.setZero();
  for (int j = 0; j < n; ++j) {
    const auto uj = static_cast<size_t>(j);
    const Vector6& Sj = ws.oS[uj];
    const Vector6& cj = ws.oc[uj];
    const Vector6& psij = ws.opsi[uj];
    const Eigen::Vector3d wj = Sj.tail<3>();
    for (int i = j; i < model.subtree_end(j); ++i) {
      const auto ui = static_cast<size_t>(i);
      ws.dtau_dq(i, j) = ws.U[ui].dot(psij) + ws.pA[ui].dot(cj) + ws.oe[ui].dot(wj);
      ws.dtau_dqd(i, j) = ws.pA[ui].dot(Sj) + 2.0 * ws.U[ui].dot(cj);
    }
    const Vector6 g =
        cross_force(Sj, ws.oF[uj]) + ws.oIo[uj] * psij + ws.oBc[uj] * cj + ws.oEc[uj] * wj;
    const Vector6 gv = ws.oBc[uj] * Sj + 2.0 * (ws.oIo[uj] * cj);
    for (int i = model.parent(j); i >= 0; i = model.parent(i)) {
      ws.dtau_dq(i, j) = ws.oS[static_cast<size_t>(i)].dot(g);
      ws.dtau_dqd(i, j) = ws.oS[static_cast<size_t>(i)].dot(gv);
    }
  }
}

}  // namespace internal

void rnea_derivatives(const Model& model, Workspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                      const Eigen::Ref<const Eigen::VectorXd>& qd,
                      const Eigen::Ref<const Eigen::VectorXd>& qdd,
                      std::span<const FrameWrench> wrenches) {
  check_size("rnea_derivatives", "q", q.size(), model.nq());
  check_size("rnea_derivatives", "qd", qd.size(), model.nv());
  check_size("rnea_derivatives", "qdd", qdd.size(), model.nv());
  internal::derivative_kinematics(model, ws, q, qd, wrenches);
  internal::derivative_forces(model, ws, qd, qdd);
  internal::mass_matrix_from_composites(model, ws);
  internal::derivative_fill(model, ws);
}

}  // namespace tandem::dynamics
