#include "tandem/dynamics/kinematics.hpp"

#include "tandem/dynamics/check.hpp"

namespace tandem::dynamics {

SE3 joint_transform(const Joint& joint, double q) {
  SE3 T;
  if (joint.type == JointType::kRevolute && joint.axis_index >= 0) {
    // About a coordinate axis only two columns of the placement rotation mix.
    const double s = std::sin(q), c = std::cos(q);
    const int k = joint.axis_index, a = (k + 1) % 3, b = (k + 2) % 3;
    const Eigen::Matrix3d& P = joint.placement.R;
    T.R.col(k) = P.col(k);
    T.R.col(a) = c * P.col(a) + s * P.col(b);
    T.R.col(b) = c * P.col(b) - s * P.col(a);
    T.p = joint.placement.p;
  } else if (joint.type == JointType::kRevolute) {
    // Rodrigues' formula on the unit axis: cheaper than Eigen::AngleAxis, no normalisation.
    const double s = std::sin(q), c = std::cos(q);
    const Eigen::Matrix3d K = skew(joint.axis);
    T.R = joint.placement.R * (Eigen::Matrix3d::Identity() + s * K + (1.0 - c) * K * K);
    T.p = joint.placement.p;
  } else {
    T.R = joint.placement.R;
    T.p = joint.placement.p + joint.placement.R * (joint.axis * q);
  }
  return T;
}

const std::vector<SE3>& forward_kinematics(const Model& model, Workspace& ws,
                                           const Eigen::Ref<const Eigen::VectorXd>& q) {
  check_size("forward_kinematics", "q", q.size(), model.nq());
  for (int i = 0; i < model.nq(); ++i) {
    const Joint& j = model.joint(i);
    const auto ui = static_cast<size_t>(i);
    ws.liMi[ui] = joint_transform(j, q[i]);
    ws.oMi[ui] = j.parent < 0 ? ws.liMi[ui] : ws.oMi[static_cast<size_t>(j.parent)] * ws.liMi[ui];
  }
  return ws.oMi;
}

SE3 frame_placement(const Model& model, const Workspace& ws, int frame) {
  const Frame& f = model.frame(frame);
  return f.body < 0 ? f.placement : ws.oMi[static_cast<size_t>(f.body)] * f.placement;
}

const Matrix6X& frame_jacobian(const Model& model, Workspace& ws, int frame, ReferenceFrame rf) {
  const Frame& fr = model.frame(frame);
  ws.J.setZero();
  for (int j = fr.body; j >= 0; j = model.parent(j))
    ws.J.col(j) = world_motion_subspace(model.joint(j), ws.oMi[static_cast<size_t>(j)]);
  if (rf == ReferenceFrame::kWorld) return ws.J;
  const SE3 oMf = frame_placement(model, ws, frame);
  for (int j = fr.body; j >= 0; j = model.parent(j)) {
    // Moving the reference point from the world origin to the frame origin: v_f = v_o + w x p_f.
    auto col = ws.J.col(j);
    col.head<3>() += col.tail<3>().cross(oMf.p);
    if (rf == ReferenceFrame::kLocal) {
      col.head<3>() = oMf.R.transpose() * col.head<3>().eval();
      col.tail<3>() = oMf.R.transpose() * col.tail<3>().eval();
    }
  }
  return ws.J;
}

const Matrix6X& frame_jacobian(const Model& model, Workspace& ws,
                               const Eigen::Ref<const Eigen::VectorXd>& q, int frame,
                               ReferenceFrame rf) {
  check_size("frame_jacobian", "q", q.size(), model.nq());
  // The chain from the root down to the frame's body, in increasing (parent-first) order.
  int depth = 0;
  for (int j = model.frame(frame).body; j >= 0; j = model.parent(j)) ws.chain[depth++] = j;
  for (int k = depth - 1; k >= 0; --k) {
    const int i = ws.chain[static_cast<size_t>(k)];
    const auto ui = static_cast<size_t>(i);
    const int p = model.parent(i);
    ws.liMi[ui] = joint_transform(model.joint(i), q[i]);
    ws.oMi[ui] = p < 0 ? ws.liMi[ui] : ws.oMi[static_cast<size_t>(p)] * ws.liMi[ui];
  }
  return frame_jacobian(model, ws, frame, rf);
}

void point_jacobian(const Model& model, const Workspace& ws, int frame,
                    const Eigen::Vector3d& point, Eigen::Ref<Eigen::Matrix3Xd> out) {
  check_size("point_jacobian", "out.cols", out.cols(), model.nv());
  const Frame& fr = model.frame(frame);
  const Eigen::Vector3d p = frame_placement(model, ws, frame).act_point(point);
  out.setZero();
  for (int j = fr.body; j >= 0; j = model.parent(j)) {
    const Vector6 s = world_motion_subspace(model.joint(j), ws.oMi[static_cast<size_t>(j)]);
    out.col(j) = s.head<3>() + s.tail<3>().cross(p);
  }
}

namespace {
// World axis (angular part) and the point Jacobian column of joint j for a world point p.
void joint_columns(const Model& model, const Workspace& ws, int j, const Eigen::Vector3d& p,
                   Eigen::Vector3d& w, Eigen::Vector3d& jp) {
  const Vector6 s = world_motion_subspace(model.joint(j), ws.oMi[static_cast<size_t>(j)]);
  w = s.tail<3>();
  jp = s.head<3>() + w.cross(p);
}
}  // namespace

void frame_jacobian_derivative(const Model& model, const Workspace& ws, int frame, int j,
                               Eigen::Ref<Matrix6X> out) {
  check_size("frame_jacobian_derivative", "out.cols", out.cols(), model.nv());
  out.setZero();
  const int body = model.frame(frame).body;
  bool j_on_chain = false;
  for (int k = body; k >= 0; k = model.parent(k)) j_on_chain |= (k == j);
  if (!j_on_chain) return;
  const Eigen::Vector3d p = frame_placement(model, ws, frame).p;
  Eigen::Vector3d wj, jpj;
  joint_columns(model, ws, j, p, wj, jpj);
  for (int k = body; k >= 0; k = model.parent(k)) {
    Eigen::Vector3d wk, jpk;
    joint_columns(model, ws, k, p, wk, jpk);
    // Below j on the chain (k >= j: j is an ancestor of k) the column turns with joint j; above
    // it, only the point the column refers to moves.
    if (k >= j) {
      out.col(k).head<3>() = wj.cross(jpk);
      out.col(k).tail<3>() = wj.cross(wk);
    } else {
      out.col(k).head<3>() = wk.cross(jpj);
    }
  }
}

void add_point_hessian(const Model& model, const Workspace& ws, int frame,
                       const Eigen::Vector3d& point, const Eigen::Vector3d& weights,
                       Eigen::Ref<Eigen::MatrixXd> H) {
  check_size("add_point_hessian", "H.rows", H.rows(), model.nv());
  check_size("add_point_hessian", "H.cols", H.cols(), model.nv());
  const Eigen::Vector3d p = frame_placement(model, ws, frame).act_point(point);
  const int body = model.frame(frame).body;
  // d^2 p / dq_a dq_b = w_a x Jp_b for a an ancestor of (or equal to) b.
  for (int b = body; b >= 0; b = model.parent(b)) {
    Eigen::Vector3d wb, jpb;
    joint_columns(model, ws, b, p, wb, jpb);
    const Eigen::Vector3d jpb_weighted = jpb.cross(weights);  // w_a . (jpb x weights) below
    for (int a = b; a >= 0; a = model.parent(a)) {
      Eigen::Vector3d wa, jpa;
      joint_columns(model, ws, a, p, wa, jpa);
      const double h = wa.dot(jpb_weighted);  // weights . (w_a x Jp_b)
      H(a, b) += h;
      if (a != b) H(b, a) += h;
    }
  }
}

Vector6 frame_jacobian_time_variation(const Model& model, Workspace& ws,
                                      const Eigen::Ref<const Eigen::VectorXd>& q,
                                      const Eigen::Ref<const Eigen::VectorXd>& qd, int frame) {
  check_size("frame_jacobian_time_variation", "q", q.size(), model.nq());
  check_size("frame_jacobian_time_variation", "qd", qd.size(), model.nv());
  forward_kinematics(model, ws, q);
  for (int i = 0; i < model.nq(); ++i) {
    const auto ui = static_cast<size_t>(i);
    const int p = model.parent(i);
    const Vector6 s = world_motion_subspace(model.joint(i), ws.oMi[ui]);
    const Vector6 vp = p < 0 ? Vector6::Zero() : ws.ov[static_cast<size_t>(p)];
    const Vector6 ap = p < 0 ? Vector6::Zero() : ws.oa[static_cast<size_t>(p)];
    ws.ov[ui] = vp + s * qd[i];
    ws.oa[ui] = ap + cross_motion(ws.ov[ui], s) * qd[i];
  }
  const int body = model.frame(frame).body;
  if (body < 0) return Vector6::Zero();
  const Vector6& v = ws.ov[static_cast<size_t>(body)];
  const Vector6& a = ws.oa[static_cast<size_t>(body)];
  const Eigen::Vector3d p = frame_placement(model, ws, frame).p;
  // Spatial (world-origin) quantities to the classical acceleration of the point p.
  const Eigen::Vector3d w = v.tail<3>();
  const Eigen::Vector3d vp = v.head<3>() + w.cross(p);
  Vector6 out;
  out.head<3>() = a.head<3>() + a.tail<3>().cross(p) + w.cross(vp);
  out.tail<3>() = a.tail<3>();
  return out;
}

}  // namespace tandem::dynamics
