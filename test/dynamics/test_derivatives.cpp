// RNEA and ABA derivatives against central finite differences, with and without a world-fixed
// external wrench (a payload's weight) at a frame.
#include <gtest/gtest.h>

#include "tandem/dynamics/aba.hpp"
#include "tandem/dynamics/aba_derivatives.hpp"
#include "tandem/dynamics/rnea.hpp"
#include "tandem/dynamics/rnea_derivatives.hpp"
#include "test_util.hpp"

namespace tandem::dynamics {
namespace {

using test::expect_close;
using test::finite_differences;

class Derivatives : public ::testing::TestWithParam<std::tuple<std::string, bool>> {};

TEST_P(Derivatives, MatchFiniteDifferences) {
  const auto& [urdf, with_wrench] = GetParam();
  const auto model = build_model_from_urdf_file(urdf);
  Workspace ws(*model), fd(*model);
  std::mt19937 rng(13);
  std::vector<FrameWrench> wrenches;
  if (with_wrench) {
    // Half of a 10 kg panel's weight at the last frame, plus an arbitrary moment.
    wrenches.push_back({static_cast<int>(model->frames().size()) - 1, Vector6::Zero()});
    wrenches[0].wrench << 0, 0, -49.05, 1.0, -2.0, 0.5;
  }
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q = test::random_q(*model, rng);
    const Eigen::VectorXd qd = test::random_vector(rng, model->nv(), 1.5);
    const Eigen::VectorXd qdd = test::random_vector(rng, model->nv(), 3.0);
    const Eigen::VectorXd tau = test::random_vector(rng, model->nv(), 20.0);

    rnea_derivatives(*model, ws, q, qd, qdd, wrenches);
    EXPECT_LT((ws.tau - rnea(*model, fd, q, qd, qdd, wrenches)).norm(),
              1e-10 * (1 + ws.tau.norm()));
    EXPECT_LT((ws.M - crba(*model, fd, q)).norm(), 1e-10 * ws.M.norm());
    expect_close(
        ws.dtau_dq,
        finite_differences(q,
                           [&](const Eigen::VectorXd& x) {
                             return Eigen::VectorXd(rnea(*model, fd, x, qd, qdd, wrenches));
                           }),
        "dtau/dq");
    expect_close(ws.dtau_dqd,
                 finite_differences(qd,
                                    [&](const Eigen::VectorXd& x) {
                                      return Eigen::VectorXd(rnea(*model, fd, q, x, qdd, wrenches));
                                    }),
                 "dtau/dqd");

    aba_derivatives(*model, ws, q, qd, tau, wrenches);
    EXPECT_LT((ws.qdd - aba(*model, fd, q, qd, tau, wrenches)).norm(), 1e-10 * (1 + ws.qdd.norm()));
    expect_close(ws.dqdd_dq,
                 finite_differences(q,
                                    [&](const Eigen::VectorXd& x) {
                                      return Eigen::VectorXd(aba(*model, fd, x, qd, tau, wrenches));
                                    }),
                 "dqdd/dq");
    expect_close(ws.dqdd_dqd,
                 finite_differences(qd,
                                    [&](const Eigen::VectorXd& x) {
                                      return Eigen::VectorXd(aba(*model, fd, q, x, tau, wrenches));
                                    }),
                 "dqdd/dqd");
    expect_close(ws.Minv,
                 finite_differences(tau,
                                    [&](const Eigen::VectorXd& x) {
                                      return Eigen::VectorXd(aba(*model, fd, q, qd, x, wrenches));
                                    }),
                 "dqdd/dtau");
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, Derivatives,
                         ::testing::Combine(::testing::ValuesIn(test::robot_urdfs()),
                                            ::testing::Bool()));

}  // namespace
}  // namespace tandem::dynamics
