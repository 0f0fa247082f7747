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
    ws.J.col(j) = ws.oMi[static_cast<size_t>(j)].act_motion(ws.S[static_cast<size_t>(j)]);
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

void point_jacobian(const Model& model, const Workspace& ws, int frame,
                    const Eigen::Vector3d& point, Eigen::Ref<Eigen::Matrix3Xd> out) {
  check_size("point_jacobian", "out.cols", out.cols(), model.nv());
  const Frame& fr = model.frame(frame);
  const Eigen::Vector3d p = frame_placement(model, ws, frame).act_point(point);
  out.setZero();
  for (int j = fr.body; j >= 0; j = model.parent(j)) {
    const Vector6 s = ws.oMi[static_cast<size_t>(j)].act_motion(ws.S[static_cast<size_t>(j)]);
    out.col(j) = s.head<3>() + s.tail<3>().cross(p);
  }
}

}  // namespace tandem::dynamics
