// Physical invariants of RNEA, ABA and CRBA: ABA o RNEA = identity, M = M^T > 0,
// RNEA = M qdd + h, kinetic energy = 1/2 qd^T M qd, the power balance
// qd^T (C qd) = 1/2 qd^T dM/dt qd, gravity torques as the gradient of potential energy, and
// external wrenches entering as -J^T w.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "tandem/dynamics/aba.hpp"
#include "tandem/dynamics/energy.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "tandem/dynamics/rnea.hpp"
#include "test_util.hpp"

namespace tandem::dynamics {
namespace {

// A 2R planar arm in the vertical plane with point masses at the link ends: M and g in closed
// form (Spong's textbook example).
constexpr const char* kTwoLink = R"(<robot name='two_link'>
  <link name='world'/>
  <link name='l1'><inertial><origin xyz='1 0 0'/><mass value='2'/>
    <inertia ixx='0' iyy='0' izz='0' ixy='0' ixz='0' iyz='0'/></inertial></link>
  <link name='l2'><inertial><origin xyz='0.5 0 0'/><mass value='1'/>
    <inertia ixx='0' iyy='0' izz='0' ixy='0' ixz='0' iyz='0'/></inertial></link>
  <joint name='j1' type='continuous'><parent link='world'/><child link='l1'/>
    <axis xyz='0 1 0'/></joint>
  <joint name='j2' type='continuous'><parent link='l1'/><child link='l2'/>
    <origin xyz='1 0 0'/><axis xyz='0 1 0'/></joint>
</robot>)";

class Invariants : public ::testing::TestWithParam<std::string> {};

TEST_P(Invariants, Hold) {
  const auto model = build_model_from_urdf_file(GetParam());
  Workspace ws(*model);
  const int n = model->nv();
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = test::random_q(*model, rng);
    const Eigen::VectorXd qd = test::random_vector(rng, n, 1.5);
    const Eigen::VectorXd qdd = test::random_vector(rng, n, 3.0);

    const Eigen::VectorXd tau = rnea(*model, ws, q, qd, qdd);
    const Eigen::VectorXd qdd_back = aba(*model, ws, q, qd, tau);
    EXPECT_LT((qdd_back - qdd).norm(), 1e-9 * (1.0 + qdd.norm()));

    const Eigen::MatrixXd M = crba(*model, ws, q);
    EXPECT_LT((M - M.transpose()).norm(), 1e-14 * M.norm());
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues().minCoeff(), 0.0);
    const Eigen::VectorXd h = nonlinear_effects(*model, ws, q, qd);
    EXPECT_LT((M * qdd + h - tau).norm(), 1e-9 * (1.0 + tau.norm()));
    const double T = kinetic_energy(*model, ws, q, qd);
    EXPECT_NEAR(T, 0.5 * qd.dot(M * qd), 1e-12 * (1.0 + T));

    // Power balance: the Coriolis/centrifugal power equals half of qd^T dM/dt qd.
    const Eigen::VectorXd g = gravity_torques(*model, ws, q);
    const double step = 1e-6;
    const Eigen::MatrixXd Mp = crba(*model, ws, q + step * qd);
    const Eigen::MatrixXd Mm = crba(*model, ws, q - step * qd);
    const double half_Mdot = 0.5 * qd.dot((Mp - Mm) * qd) / (2 * step);
    EXPECT_NEAR(qd.dot(h - g), half_Mdot, 1e-6 * (1.0 + std::abs(half_Mdot)));

    // Gravity torques are the gradient of the potential energy.
    for (int j = 0; j < n; ++j) {
      Eigen::VectorXd qp = q, qm = q;
      qp[j] += step;
      qm[j] -= step;
      const double dV =
          (potential_energy(*model, ws, qp) - potential_energy(*model, ws, qm)) / (2 * step);
      EXPECT_NEAR(g[j], dV, 1e-6 * (1.0 + g.norm())) << model->joint(j).name;
    }

    // An external wrench at a frame enters as -J^T w, in RNEA and ABA alike.
    const int frame = static_cast<int>(model->frames().size()) - 1;
    const FrameWrench w{frame, test::random_vector(rng, 6, 20.0)};
    const Eigen::VectorXd tau_w = rnea(*model, ws, q, qd, qdd, std::span(&w, 1));
    const Matrix6X J = frame_jacobian(*model, ws, frame, ReferenceFrame::kLocalWorldAligned);
    EXPECT_LT((tau_w - (tau - J.transpose() * w.wrench)).norm(), 1e-9 * (1.0 + tau.norm()));
    const Eigen::VectorXd qdd_w = aba(*model, ws, q, qd, tau_w, std::span(&w, 1));
    EXPECT_LT((qdd_w - qdd).norm(), 1e-9 * (1.0 + qdd.norm()));
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, Invariants, ::testing::ValuesIn(test::robot_urdfs()));

TEST(Dynamics, TwoLinkArmClosedForm) {
  const auto model = build_model_from_urdf_string(kTwoLink, "two_link");
  Workspace ws(*model);
  const double m1 = 2, m2 = 1, l1 = 1, lc2 = 0.5, gz = 9.81;
  std::mt19937 rng(3);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Vector2d q = test::random_vector(rng, 2, 3.0);
    const Eigen::Vector2d qd = test::random_vector(rng, 2, 2.0);
    const Eigen::Vector2d qdd = test::random_vector(rng, 2, 2.0);
    // Rotation about +y turns +x towards -z: the height of a point at x along the link is
    // -x sin(angle).
    const double c2 = std::cos(q[1]);
    Eigen::Matrix2d M;
    M(0, 0) = m1 * l1 * l1 + m2 * (l1 * l1 + lc2 * lc2 + 2 * l1 * lc2 * c2);
    M(0, 1) = M(1, 0) = m2 * (lc2 * lc2 + l1 * lc2 * c2);
    M(1, 1) = m2 * lc2 * lc2;
    const double hc = -m2 * l1 * lc2 * std::sin(q[1]);
    Eigen::Vector2d C(hc * (2 * qd[0] * qd[1] + qd[1] * qd[1]), -hc * qd[0] * qd[0]);
    Eigen::Vector2d g(
        -(m1 * l1 + m2 * l1) * gz * std::cos(q[0]) - m2 * lc2 * gz * std::cos(q[0] + q[1]),
        -m2 * lc2 * gz * std::cos(q[0] + q[1]));
    EXPECT_LT((crba(*model, ws, q) - M).norm(), 1e-12);
    EXPECT_LT((rnea(*model, ws, q, qd, qdd) - (M * qdd + C + g)).norm(), 1e-12);
  }
}

}  // namespace
}  // namespace tandem::dynamics
