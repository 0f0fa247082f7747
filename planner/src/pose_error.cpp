#include "tandem/planner/pose_error.hpp"

#include "tandem/dynamics/kinematics.hpp"

namespace tandem::planner {
namespace {
Eigen::Vector3d vee_of_skew_part(const Eigen::Matrix3d& A) {
  return {A(2, 1) - A(1, 2), A(0, 2) - A(2, 0), A(1, 0) - A(0, 1)};
}
}  // namespace

void pose_error(const dynamics::Model& model, dynamics::Workspace& ws, int frame,
                const dynamics::SE3& target, PoseError& out) {
  const dynamics::SE3 T = dynamics::frame_placement(model, ws, frame);
  const auto& J =
      dynamics::frame_jacobian(model, ws, frame, dynamics::ReferenceFrame::kLocalWorldAligned);
  const Eigen::Matrix3d E = target.R.transpose() * T.R;
  const double trace = E.trace();
  // 1 + tr E >= 0.1 wherever the branch inequality holds; clamp so that iterates outside it
  // still give finite values for Ipopt to move back from.
  const double s = std::sqrt(std::max(1.0 + trace, 1e-6));
  const Eigen::Vector3d v = vee_of_skew_part(E);
  out.value.head<3>() = T.p - target.p;
  out.value.segment<3>(3) = v / (2.0 * s);
  out.value[6] = trace;
  out.jacobian.resize(7, model.nv());
  out.jacobian.topRows<3>() = J.topRows<3>();
  // dR/dq_j = [w_j]x R, so dE = R_t^T [w_j]x R: its skew part and trace give the rest.
  for (int j = 0; j < model.nv(); ++j) {
    const Eigen::Vector3d w = J.col(j).tail<3>();
    if (w.isZero()) {
      out.jacobian.col(j).tail<4>().setZero();
      continue;
    }
    const Eigen::Matrix3d dE = target.R.transpose() * dynamics::skew(w) * T.R;
    const double dtrace = dE.trace();
    out.jacobian.col(j).segment<3>(3) =
        vee_of_skew_part(dE) / (2.0 * s) - v * (dtrace / (4.0 * s * s * s));
    out.jacobian(6, j) = dtrace;
  }
}

void add_pose_error_hessian(const dynamics::Model& model, const dynamics::Workspace& ws, int frame,
                            const dynamics::SE3& target, const Eigen::Matrix<double, 7, 1>& weights,
                            Eigen::Ref<Eigen::MatrixXd> H) {
  dynamics::add_point_hessian(model, ws, frame, Eigen::Vector3d::Zero(), weights.head<3>(), H);
  const dynamics::SE3 T = dynamics::frame_placement(model, ws, frame);
  const Eigen::Matrix3d E = target.R.transpose() * T.R;
  const double trace = E.trace();
  const double s = std::sqrt(std::max(1.0 + trace, 1e-6));
  const Eigen::Vector3d v = vee_of_skew_part(E);
  const Eigen::Vector3d lambda = weights.segment<3>(3);
  const double lambda_trace = weights[6];
  // e = v f(s), f = 1 / (2 s); with dR/dq_k = W_k R and d^2 R / dq_a dq_b = W_a W_b R for a an
  // ancestor of (or equal to) b, W the skew matrix of the joint's world axis.
  const double f = 0.5 / s, df = -0.5 / (s * s), d2f = 1.0 / (s * s * s);
  const int body = model.frame(frame).body;
  auto axis = [&](int j) -> Eigen::Vector3d {
    const auto& joint = model.joint(j);
    if (joint.type != dynamics::JointType::kRevolute) return Eigen::Vector3d::Zero();
    return dynamics::world_motion_subspace(joint, ws.oMi[static_cast<size_t>(j)]).tail<3>();
  };
  for (int b = body; b >= 0; b = model.parent(b)) {
    const Eigen::Vector3d wb = axis(b);
    if (wb.isZero()) continue;
    const Eigen::Matrix3d Wb = dynamics::skew(wb);
    const Eigen::Matrix3d Eb = target.R.transpose() * Wb * T.R;
    const Eigen::Vector3d vb = vee_of_skew_part(Eb);
    const double tb = Eb.trace(), sb = tb / (2.0 * s);
    for (int a = b; a >= 0; a = model.parent(a)) {
      const Eigen::Vector3d wa = axis(a);
      if (wa.isZero()) continue;
      const Eigen::Matrix3d Wa = dynamics::skew(wa);
      const Eigen::Matrix3d Ea = target.R.transpose() * Wa * T.R;
      const Eigen::Matrix3d Eab = target.R.transpose() * Wa * Wb * T.R;
      const Eigen::Vector3d va = vee_of_skew_part(Ea), vab = vee_of_skew_part(Eab);
      const double ta = Ea.trace(), tab = Eab.trace();
      const double sa = ta / (2.0 * s);
      const double sab = tab / (2.0 * s) - ta * tb / (4.0 * s * s * s);
      const Eigen::Vector3d eab =
          vab * f + (va * sb + vb * sa) * df + v * (d2f * sa * sb + df * sab);
      const double h = lambda.dot(eab) + lambda_trace * tab;
      H(a, b) += h;
      if (a != b) H(b, a) += h;
    }
  }
}

}  // namespace tandem::planner
