// Hot paths allocate nothing once the workspace exists: every global operator new in this test
// binary is counted, and the algorithms must not move the count.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "tandem/dynamics/aba.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "tandem/dynamics/rnea.hpp"
#include "test_util.hpp"

// GCC sees the replaced operator new inlined next to free() and warns; the pairing is ours.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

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
    const long before = g_allocations.load();
    forward_kinematics(*model, ws, q);
    frame_placement(*model, ws, 0);
    for (auto rf :
         {ReferenceFrame::kWorld, ReferenceFrame::kLocal, ReferenceFrame::kLocalWorldAligned})
      frame_jacobian(*model, ws, w.frame, rf);
    point_jacobian(*model, ws, w.frame, Eigen::Vector3d::Ones(), Jp);
    rnea(*model, ws, q, qd, qdd, std::span(&w, 1));
    aba(*model, ws, q, qd, ws.tau, std::span(&w, 1));
    crba(*model, ws, q);
    gravity_torques(*model, ws, q);
    nonlinear_effects(*model, ws, q, qd);
    EXPECT_EQ(g_allocations.load() - before, 0) << urdf;
  }
}

TEST(NoAllocation, CounterWorks) {
  const long before = g_allocations.load();
  auto* v = new std::vector<int>(10);
  delete v;
  EXPECT_GE(g_allocations.load() - before, 2);
}

}  // namespace
}  // namespace tandem::dynamics
