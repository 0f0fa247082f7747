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

}  // namespace tandem::planner
