// Frame poses and Jacobians against central finite differences of forward kinematics.
#include <gtest/gtest.h>

#include "tandem/dynamics/error.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "test_util.hpp"

namespace tandem::dynamics {
namespace {

// Angular velocity (world axes) that takes Ra to Rb in unit time.
Eigen::Vector3d rotation_difference(const Eigen::Matrix3d& Rb, const Eigen::Matrix3d& Ra) {
  const Eigen::AngleAxisd aa(Rb * Ra.transpose());
  return aa.angle() * aa.axis();
}

class Kinematics : public ::testing::TestWithParam<std::string> {};

TEST_P(Kinematics, FrameJacobiansMatchFiniteDifferences) {
  const auto model = build_model_from_urdf_file(GetParam());
  Workspace ws(*model);
  std::mt19937 rng(7);
  const double h = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = test::random_q(*model, rng);
    for (int f = 0; f < static_cast<int>(model->frames().size()); ++f) {
      Matrix6X fd(6, model->nv());
      for (int j = 0; j < model->nv(); ++j) {
        Eigen::VectorXd qp = q, qm = q;
        qp[j] += h;
        qm[j] -= h;
        forward_kinematics(*model, ws, qp);
        const SE3 Tp = frame_placement(*model, ws, f);
        forward_kinematics(*model, ws, qm);
        const SE3 Tm = frame_placement(*model, ws, f);
        fd.col(j).head<3>() = (Tp.p - Tm.p) / (2 * h);
        fd.col(j).tail<3>() = rotation_difference(Tp.R, Tm.R) / (2 * h);
      }
      forward_kinematics(*model, ws, q);
      const SE3 T = frame_placement(*model, ws, f);
      const Matrix6X J = frame_jacobian(*model, ws, f, ReferenceFrame::kLocalWorldAligned);
      ASSERT_LT((J - fd).norm(), 1e-7 * (1.0 + J.norm())) << model->frame(f).name;
      // The one-call form walks only the frame's chain and must agree.
      Workspace fresh(*model);
      EXPECT_LT(
          (frame_jacobian(*model, fresh, q, f, ReferenceFrame::kLocalWorldAligned) - J).norm(),
          1e-14 * (1.0 + J.norm()));
      // The other reference frames are the same motion seen differently.
      const Matrix6X Jl = frame_jacobian(*model, ws, f, ReferenceFrame::kLocal);
      Matrix6X Jl_expected(6, model->nv());
      Jl_expected.topRows<3>() = T.R.transpose() * J.topRows<3>();
      Jl_expected.bottomRows<3>() = T.R.transpose() * J.bottomRows<3>();
      ASSERT_LT((Jl - Jl_expected).norm(), 1e-12 * (1.0 + J.norm()));
      const Matrix6X Jw = frame_jacobian(*model, ws, f, ReferenceFrame::kWorld);
      for (int j = 0; j < model->nv(); ++j) {
        const Eigen::Vector3d v_origin = J.col(j).head<3>() - J.col(j).tail<3>().cross(T.p);
        ASSERT_LT((Jw.col(j).head<3>() - v_origin).norm(), 1e-12 * (1.0 + J.norm()));
      }
      // A point on the frame: its Jacobian against the same finite differences.
      const Eigen::Vector3d point(0.1, -0.2, 0.3);
      Eigen::Matrix3Xd Jp(3, model->nv());
      point_jacobian(*model, ws, f, point, Jp);
      for (int j = 0; j < model->nv(); ++j) {
        const Eigen::Vector3d r = T.R * point;
        const Eigen::Vector3d expected = fd.col(j).head<3>() + fd.col(j).tail<3>().cross(r);
        ASSERT_LT((Jp.col(j) - expected).norm(), 1e-7 * (1.0 + J.norm()));
      }
    }
  }
}

TEST_P(Kinematics, SecondOrderMatchesFiniteDifferences) {
  const auto model = build_model_from_urdf_file(GetParam());
  Workspace ws(*model);
  std::mt19937 rng(17);
  const double h = 1e-6;
  const int n = model->nv();
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q = test::random_q(*model, rng);
    const Eigen::VectorXd qd = test::random_vector(rng, n, 1.5);
    for (int f = 0; f < static_cast<int>(model->frames().size()); ++f) {
      auto jacobian_at = [&](const Eigen::VectorXd& x) {
        forward_kinematics(*model, ws, x);
        return Matrix6X(frame_jacobian(*model, ws, f, ReferenceFrame::kLocalWorldAligned));
      };
      Matrix6X dJ(6, n);
      for (int j = 0; j < n; ++j) {
        Eigen::VectorXd qp = q, qm = q;
        qp[j] += h;
        qm[j] -= h;
        const Matrix6X fd = (jacobian_at(qp) - jacobian_at(qm)) / (2 * h);
        forward_kinematics(*model, ws, q);
        frame_jacobian_derivative(*model, ws, f, j, dJ);
        ASSERT_LT((dJ - fd).norm(), 1e-6 * (1.0 + fd.norm())) << model->frame(f).name << " q" << j;
      }
      // Weighted point Hessian: the derivative of weights^T Jp.
      const Eigen::Vector3d point(0.05, 0.1, -0.2), weights(0.3, -1.2, 0.7);
      Eigen::Matrix3Xd Jp(3, n);
      Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n), fdH(n, n);
      for (int j = 0; j < n; ++j) {
        Eigen::VectorXd qp = q, qm = q;
        qp[j] += h;
        qm[j] -= h;
        forward_kinematics(*model, ws, qp);
        point_jacobian(*model, ws, f, point, Jp);
        const Eigen::VectorXd gp = Jp.transpose() * weights;
        forward_kinematics(*model, ws, qm);
        point_jacobian(*model, ws, f, point, Jp);
        fdH.col(j) = (gp - Jp.transpose() * weights) / (2 * h);
      }
      forward_kinematics(*model, ws, q);
      add_point_hessian(*model, ws, f, point, weights, H);
      ASSERT_LT((H - fdH).norm(), 1e-6 * (1.0 + H.norm())) << model->frame(f).name;
      ASSERT_LT((H - H.transpose()).norm(), 1e-12 * (1.0 + H.norm()));
      // dJ/dt qd along q(t) = q + t qd.
      const Matrix6X Jdot = (jacobian_at(q + h * qd) - jacobian_at(q - h * qd)) / (2 * h);
      const Vector6 expected = Jdot * qd;
      const Vector6 a = frame_jacobian_time_variation(*model, ws, q, qd, f);
      ASSERT_LT((a - expected).norm(), 1e-6 * (1.0 + expected.norm())) << model->frame(f).name;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, Kinematics, ::testing::ValuesIn(test::robot_urdfs()));

TEST(Kinematics, WrongSizeIsAnError) {
  const auto model = build_model_from_urdf_file(test::robot_urdfs()[0]);
  Workspace ws(*model);
  EXPECT_THROW(forward_kinematics(*model, ws, Eigen::VectorXd::Zero(3)), Error);
}

}  // namespace
}  // namespace tandem::dynamics
