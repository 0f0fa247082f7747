// The terminal pose constraint's Jacobian against central finite differences, and its values at
// known rotations (sin(angle / 2) axis; the branch's trace).
#include <gtest/gtest.h>

#include <random>

#include "tandem/description/robot.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "tandem/planner/pose_error.hpp"
#include "test_problems.hpp"

namespace tandem::planner {
namespace {

TEST(PoseError, JacobianMatchesFiniteDifferences) {
  const auto robot = test::robot("robot_b");
  const auto& model = *robot.model;
  dynamics::Workspace ws(model);
  std::mt19937 rng(43);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  dynamics::SE3 target;
  target.p = {0.5, 0.2, 1.0};
  target.R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  PoseError e, ep, em;
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd q = *robot.home;
    for (int j = 0; j < model.nq(); ++j) q[j] += u(rng);
    for (int frame : robot.tcp_frames) {
      dynamics::forward_kinematics(model, ws, q);
      pose_error(model, ws, frame, target, e);
      for (int j = 0; j < model.nv(); ++j) {
        const double h = 1e-6;
        Eigen::VectorXd qp = q, qm = q;
        qp[j] += h;
        qm[j] -= h;
        dynamics::forward_kinematics(model, ws, qp);
        pose_error(model, ws, frame, target, ep);
        dynamics::forward_kinematics(model, ws, qm);
        pose_error(model, ws, frame, target, em);
        const Eigen::Matrix<double, 7, 1> fd = (ep.value - em.value) / (2 * h);
        EXPECT_LT((e.jacobian.col(j) - fd).norm(), 1e-6 * (1.0 + fd.norm()));
      }
    }
  }
}

TEST(PoseError, ValuesAtKnownRotations) {
  const auto robot = test::robot("robot_a");
  const auto& model = *robot.model;
  dynamics::Workspace ws(model);
  dynamics::forward_kinematics(model, ws, *robot.home);
  const int tcp = robot.tcp_frames[0];
  const dynamics::SE3 T = dynamics::frame_placement(model, ws, tcp);
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  for (const double angle : {0.0, 0.4, 2.0, 3.0}) {
    dynamics::SE3 target = T;
    // R = R_target * Rot(axis_local, angle): the error is sin(angle / 2) about that axis.
    target.R = T.R * Eigen::AngleAxisd(-angle, axis).toRotationMatrix();
    PoseError e;
    pose_error(model, ws, tcp, target, e);
    EXPECT_LT(e.value.head<3>().norm(), 1e-15);
    EXPECT_LT((e.value.segment<3>(3) - std::sin(angle / 2) * axis).norm(), 1e-12) << angle;
    EXPECT_NEAR(e.value[6], 1.0 + 2.0 * std::cos(angle), 1e-12);
  }
}

}  // namespace
}  // namespace tandem::planner

namespace tandem::planner {
namespace {

TEST(PoseError, HessianMatchesFiniteDifferencesOfTheJacobian) {
  const auto robot = test::robot("robot_a");
  const auto& model = *robot.model;
  dynamics::Workspace ws(model);
  std::mt19937 rng(47);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  dynamics::SE3 target;
  target.p = {0.7, -0.1, 0.9};
  target.R = Eigen::AngleAxisd(2.2, Eigen::Vector3d(-1, 0.5, 2).normalized()).toRotationMatrix();
  Eigen::Matrix<double, 7, 1> weights;
  weights << 0.3, -0.7, 1.1, 2.0, -1.5, 0.4, 0.9;
  const int n = model.nv();
  PoseError ep, em;
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd q = *robot.home;
    for (int j = 0; j < n; ++j) q[j] += u(rng);
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n), fd(n, n);
    dynamics::forward_kinematics(model, ws, q);
    add_pose_error_hessian(model, ws, robot.tcp_frames[0], target, weights, H);
    for (int j = 0; j < n; ++j) {
      const double h = 1e-6;
      Eigen::VectorXd qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      dynamics::forward_kinematics(model, ws, qp);
      pose_error(model, ws, robot.tcp_frames[0], target, ep);
      dynamics::forward_kinematics(model, ws, qm);
      pose_error(model, ws, robot.tcp_frames[0], target, em);
      fd.col(j) = (ep.jacobian - em.jacobian).transpose() * weights / (2 * h);
    }
    EXPECT_LT((H - fd).norm(), 1e-5 * (1.0 + H.norm()));
    EXPECT_LT((H - H.transpose()).norm(), 1e-12 * (1.0 + H.norm()));
  }
}

}  // namespace
}  // namespace tandem::planner
