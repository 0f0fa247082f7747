// Hot paths allocate nothing once the workspace exists: every global operator new in this test
// binary is counted (allocation_probe), and the algorithms must not move the count.
#include <gtest/gtest.h>

#include "allocation_probe.hpp"
#include "tandem/dynamics/aba.hpp"
#include "tandem/dynamics/aba_derivatives.hpp"
#include "tandem/dynamics/collision.hpp"
#include "tandem/dynamics/energy.hpp"
#include "tandem/dynamics/hybrid_dynamics.hpp"
#include "tandem/dynamics/hybrid_dynamics_derivatives.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "tandem/dynamics/rnea.hpp"
#include "tandem/dynamics/rnea_derivatives.hpp"
#include "test_util.hpp"

namespace tandem::dynamics {
namespace {

TEST(NoAllocation, Algorithms) {
  for (const auto& urdf : test::robot_urdfs()) {
    const auto model = build_model_from_urdf_file(urdf);
    Workspace ws(*model);
    std::mt19937 rng(5);
    const Eigen::VectorXd q = test::random_q(*model, rng);
    const Eigen::VectorXd qd = test::random_vector(rng, model->nv(), 1.0);
    const Eigen::VectorXd qdd = test::random_vector(rng, model->nv(), 1.0);
    Eigen::Matrix3Xd Jp(3, model->nv());
    const FrameWrench w{model->frame_id(model->frames().back().name), Vector6::Ones()};
    const SphereGroup ga{"a", w.frame, {{{0.1, 0, 0}, 0.1}}}, gb{"b", 1, {{{0, 0.2, 0}, 0.1}}};
    Eigen::VectorXd grad(model->nv());
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(model->nv(), model->nv());
    Matrix6X dJ(6, model->nv());
    const HybridSplit split(*model, {0, 1, 2});
    const long before = tandem::testing::allocation_count();
    forward_kinematics(*model, ws, q);
    frame_placement(*model, ws, 0);
    for (auto rf :
         {ReferenceFrame::kWorld, ReferenceFrame::kLocal, ReferenceFrame::kLocalWorldAligned})
      frame_jacobian(*model, ws, w.frame, rf);
    point_jacobian(*model, ws, w.frame, Eigen::Vector3d::Ones(), Jp);
    frame_jacobian_derivative(*model, ws, w.frame, 0, dJ);
    frame_jacobian(*model, ws, q, w.frame, ReferenceFrame::kLocal);
    add_point_hessian(*model, ws, w.frame, Eigen::Vector3d::Ones(), Eigen::Vector3d::Ones(), H);
    sphere_distance(*model, ws, {&ga, 0}, {&gb, 0}, grad);
    add_sphere_distance_hessian(*model, ws, {&ga, 0}, {&gb, 0}, 1.0, H);
    frame_jacobian_time_variation(*model, ws, q, qd, w.frame);
    rnea(*model, ws, q, qd, qdd, std::span(&w, 1));
    aba(*model, ws, q, qd, ws.tau, std::span(&w, 1));
    crba(*model, ws, q);
    gravity_torques(*model, ws, q);
    nonlinear_effects(*model, ws, q, qd);
    rnea_derivatives(*model, ws, q, qd, qdd, std::span(&w, 1));
    aba_derivatives(*model, ws, q, qd, qdd, std::span(&w, 1));
    hybrid_dynamics(*model, ws, split, q, qd, qdd, std::span(&w, 1));
    hybrid_dynamics_derivatives(*model, ws, split, q, qd, qdd, std::span(&w, 1));
    hybrid_inverse_dynamics(*model, ws, split, q, qd, qdd, std::span(&w, 1));
    kinetic_energy(*model, ws, q, qd);
    potential_energy(*model, ws, q);
    EXPECT_EQ(tandem::testing::allocation_count() - before, 0) << urdf;
  }
}

TEST(NoAllocation, CounterWorks) {
  // A direct call: unlike a new-expression, the compiler may not elide it.
  const long before = tandem::testing::allocation_count();
  void* p = ::operator new(64);
  ::operator delete(p);
  EXPECT_EQ(tandem::testing::allocation_count() - before, 1);
}

}  // namespace
}  // namespace tandem::dynamics
