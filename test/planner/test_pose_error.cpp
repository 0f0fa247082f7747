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

namespace tandem::planner {
namespace {

// The relative orientation error of robot A's TCP and robot B's left TCP, each robot with its own
// variables: values at a known relative rotation, Jacobians and Hessian blocks against central
// finite differences.
TEST(RelativeOrientation, DerivativesMatchFiniteDifferencesAcrossTwoRobots) {
  const auto a = test::robot("robot_a");
  const auto b = test::robot("robot_b");
  dynamics::Workspace ws_a(*a.model), ws_b(*b.model);
  const FramePair f{a.model.get(), &ws_a, a.tcp_frames[0], b.model.get(), &ws_b, b.tcp_frames[0]};
  const int na = a.model->nv(), nb = b.model->nv();
  std::mt19937 rng(53);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Matrix3d C =
      Eigen::AngleAxisd(1.9, Eigen::Vector3d(0.2, -1.0, 0.4).normalized()).toRotationMatrix();
  const Eigen::Vector3d weights(0.8, -1.3, 0.6);
  Eigen::Matrix3Xd Ja(3, na), Jb(3, nb), Jpa(3, na), Jpb(3, nb), Jma(3, na), Jmb(3, nb);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd qa = *a.home, qb = *b.home;
    for (int j = 0; j < na; ++j) qa[j] += u(rng);
    for (int j = 0; j < nb; ++j) qb[j] += u(rng);
    auto eval = [&](const Eigen::VectorXd& x_a, const Eigen::VectorXd& x_b, Eigen::Matrix3Xd& J_a,
                    Eigen::Matrix3Xd& J_b) {
      dynamics::forward_kinematics(*a.model, ws_a, x_a);
      dynamics::forward_kinematics(*b.model, ws_b, x_b);
      return relative_orientation_error(f, C, J_a, J_b);
    };
    const Eigen::Vector3d e = eval(qa, qb, Ja, Jb);
    Eigen::MatrixXd Haa = Eigen::MatrixXd::Zero(na, na), Hbb = Eigen::MatrixXd::Zero(nb, nb),
                    Hba = Eigen::MatrixXd::Zero(nb, na);
    add_relative_orientation_hessian(f, C, weights, Haa, Hbb, Hba);
    // The value is sin(angle / 2) axis of C^T R_a^T R_b.
    const Eigen::AngleAxisd E(
        C.transpose() * dynamics::frame_placement(*a.model, ws_a, a.tcp_frames[0]).R.transpose() *
        dynamics::frame_placement(*b.model, ws_b, b.tcp_frames[0]).R);
    EXPECT_LT((e - std::sin(E.angle() / 2) * E.axis()).norm(), 1e-12);
    const double h = 1e-6;
    for (int j = 0; j < na + nb; ++j) {
      Eigen::VectorXd pa = qa, ma = qa, pb = qb, mb = qb;
      if (j < na) {
        pa[j] += h;
        ma[j] -= h;
      } else {
        pb[j - na] += h;
        mb[j - na] -= h;
      }
      const Eigen::Vector3d fd = (eval(pa, pb, Jpa, Jpb) - eval(ma, mb, Jma, Jmb)) / (2 * h);
      const Eigen::Vector3d analytic = j < na ? Eigen::Vector3d(Ja.col(j)) : Jb.col(j - na);
      EXPECT_LT((analytic - fd).norm(), 1e-6 * (1.0 + fd.norm())) << j;
      // Column j of the Hessian: the derivative of J^T weights.
      const Eigen::VectorXd dga = (Jpa - Jma).transpose() * weights / (2 * h);
      const Eigen::VectorXd dgb = (Jpb - Jmb).transpose() * weights / (2 * h);
      if (j < na) {
        EXPECT_LT((Haa.col(j) - dga).norm(), 1e-5 * (1.0 + Haa.norm())) << j;
        EXPECT_LT((Hba.col(j) - dgb).norm(), 1e-5 * (1.0 + Hba.norm())) << j;
      } else {
        EXPECT_LT((Hbb.col(j - na) - dgb).norm(), 1e-5 * (1.0 + Hbb.norm())) << j;
        EXPECT_LT((Hba.row(j - na).transpose() - dga).norm(), 1e-5 * (1.0 + Hba.norm())) << j;
      }
    }
  }
}

// Both of robot B's TCPs: one set of variables, so the derivatives are the folded sums.
TEST(RelativeOrientation, FoldedDerivativesMatchFiniteDifferencesOnOneRobot) {
  const auto b = test::robot("robot_b");
  const auto& model = *b.model;
  dynamics::Workspace ws(model);
  const FramePair f{&model, &ws, b.tcp_frames[0], &model, &ws, b.tcp_frames[1]};
  const int n = model.nv();
  std::mt19937 rng(59);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Matrix3d C = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d weights(-0.4, 1.1, 0.9);
  Eigen::Matrix3Xd Ja(3, n), Jb(3, n);
  auto gradient = [&](const Eigen::VectorXd& q, Eigen::Vector3d& e) -> Eigen::Matrix3Xd {
    dynamics::forward_kinematics(model, ws, q);
    e = relative_orientation_error(f, C, Ja, Jb);
    return Ja + Jb;
  };
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd q = *b.home;
    for (int j = 0; j < n; ++j) q[j] += u(rng);
    Eigen::Vector3d e, ep, em;
    const Eigen::Matrix3Xd J = gradient(q, e);
    Eigen::MatrixXd Haa = Eigen::MatrixXd::Zero(n, n), Hbb = Haa, Hba = Haa;
    add_relative_orientation_hessian(f, C, weights, Haa, Hbb, Hba);
    const Eigen::MatrixXd H = Haa + Hbb + Hba + Hba.transpose();
    const double h = 1e-6;
    for (int j = 0; j < n; ++j) {
      Eigen::VectorXd qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      const Eigen::Matrix3Xd Jp = gradient(qp, ep), Jm = gradient(qm, em);
      const Eigen::Vector3d fd = (ep - em) / (2 * h);
      EXPECT_LT((J.col(j) - fd).norm(), 1e-6 * (1.0 + fd.norm())) << j;
      EXPECT_LT((H.col(j) - (Jp - Jm).transpose() * weights / (2 * h)).norm(),
                1e-5 * (1.0 + H.norm()))
          << j;
    }
  }
}

}  // namespace
}  // namespace tandem::planner
