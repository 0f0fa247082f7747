// The hybrid (FD) model of eq. 9: exact derivatives against central finite differences, the
// defining invariants (arm rows of RNEA give the arm efforts, the platform follows its
// accelerations), the limits of an empty platform (ABA) and a full one (identity), and argument
// checks.
#include <gtest/gtest.h>

#include <filesystem>

#include "expect_error.hpp"
#include "tandem/dynamics/aba.hpp"
#include "tandem/dynamics/aba_derivatives.hpp"
#include "tandem/dynamics/hybrid_dynamics.hpp"
#include "tandem/dynamics/hybrid_dynamics_derivatives.hpp"
#include "tandem/dynamics/rnea.hpp"
#include "test_util.hpp"

namespace tandem::dynamics {
namespace {

std::vector<std::string> all_urdfs() {
  std::vector<std::string> urdfs = test::robot_urdfs();
  for (const auto& urdf : test::data_urdfs()) urdfs.push_back(urdf);
  return urdfs;
}

// The first three joints are the platform of the project's robots; every third joint from the
// second checks that platform joints need not come first or be adjacent.
enum class Selection { kFirstThree, kEveryThird };

HybridSplit make_split(const Model& model, Selection selection) {
  std::vector<int> platform;
  if (selection == Selection::kFirstThree) {
    platform = {0, 1, 2};
  } else {
    for (int i = 1; i < model.nv(); i += 3) platform.push_back(i);
  }
  return HybridSplit(model, platform);
}

// A random control: accelerations on the platform, efforts on the arm.
Eigen::VectorXd random_control(const HybridSplit& split, std::mt19937& rng) {
  Eigen::VectorXd u = test::random_vector(rng, split.nv(), 20.0);
  for (const int p : split.platform()) u[p] /= 10.0;
  return u;
}

class Hybrid : public ::testing::TestWithParam<std::tuple<std::string, Selection, bool>> {
 protected:
  void SetUp() override {
    const auto& [urdf, selection, with_wrench] = GetParam();
    model_ = build_model_from_urdf_file(urdf);
    split_ = std::make_unique<HybridSplit>(make_split(*model_, selection));
    if (with_wrench) {
      // Half of a 10 kg panel's weight at the last frame, plus an arbitrary moment.
      wrenches_.push_back({static_cast<int>(model_->frames().size()) - 1, Vector6::Zero()});
      wrenches_[0].wrench << 0, 0, -49.05, 1.0, -2.0, 0.5;
    }
  }
  std::shared_ptr<const Model> model_;
  std::unique_ptr<HybridSplit> split_;
  std::vector<FrameWrench> wrenches_;
};

TEST_P(Hybrid, DerivativesMatchFiniteDifferences) {
  const Model& model = *model_;
  const HybridSplit& split = *split_;
  Workspace ws(model), fd(model);
  std::mt19937 rng(17);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q = test::random_q(model, rng);
    const Eigen::VectorXd qd = test::random_vector(rng, model.nv(), 1.5);
    const Eigen::VectorXd u = random_control(split, rng);
    hybrid_dynamics_derivatives(model, ws, split, q, qd, u, wrenches_);
    const Eigen::VectorXd qdd = hybrid_dynamics(model, fd, split, q, qd, u, wrenches_);
    EXPECT_LT((ws.qdd - qdd).norm(), 1e-10 * (1 + qdd.norm()));
    auto of_q = [&](const Eigen::VectorXd& x) {
      return Eigen::VectorXd(hybrid_dynamics(model, fd, split, x, qd, u, wrenches_));
    };
    auto of_qd = [&](const Eigen::VectorXd& x) {
      return Eigen::VectorXd(hybrid_dynamics(model, fd, split, q, x, u, wrenches_));
    };
    auto of_u = [&](const Eigen::VectorXd& x) {
      return Eigen::VectorXd(hybrid_dynamics(model, fd, split, q, qd, x, wrenches_));
    };
    test::expect_close(ws.dqdd_dq, test::finite_differences(q, of_q), "dqdd/dq");
    test::expect_close(ws.dqdd_dqd, test::finite_differences(qd, of_qd), "dqdd/dqd");
    test::expect_close(ws.dqdd_du, test::finite_differences(u, of_u), "dqdd/du");
  }
}

TEST_P(Hybrid, ArmRowsOfRneaAreTheEffortsAndThePlatformFollowsItsAccelerations) {
  const Model& model = *model_;
  const HybridSplit& split = *split_;
  Workspace ws(model);
  std::mt19937 rng(19);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = test::random_q(model, rng);
    const Eigen::VectorXd qd = test::random_vector(rng, model.nv(), 1.5);
    const Eigen::VectorXd u = random_control(split, rng);
    const Eigen::VectorXd qdd = hybrid_dynamics(model, ws, split, q, qd, u, wrenches_);
    const Eigen::VectorXd tau = rnea(model, ws, q, qd, qdd, wrenches_);
    for (const int p : split.platform()) EXPECT_EQ(qdd[p], u[p]) << model.joint(p).name;
    for (const int a : split.arm())
      EXPECT_NEAR(tau[a], u[a], 1e-9 * (1 + u.norm())) << model.joint(a).name;
    // The inverse maps the accelerations back to the controls.
    const Eigen::VectorXd back = hybrid_inverse_dynamics(model, ws, split, q, qd, qdd, wrenches_);
    EXPECT_LT((back - u).norm(), 1e-9 * (1 + u.norm()));
  }
}

// Names like robot_a_FirstThree_Wrench.
std::string case_name(const ::testing::TestParamInfo<Hybrid::ParamType>& param) {
  const auto& [urdf, selection, with_wrench] = param.param;
  return std::filesystem::path(urdf).stem().string() +
         (selection == Selection::kFirstThree ? "_FirstThree" : "_EveryThird") +
         (with_wrench ? "_Wrench" : "");
}

INSTANTIATE_TEST_SUITE_P(Robots, Hybrid,
                         ::testing::Combine(::testing::ValuesIn(all_urdfs()),
                                            ::testing::Values(Selection::kFirstThree,
                                                              Selection::kEveryThird),
                                            ::testing::Bool()),
                         case_name);

TEST(HybridLimits, EmptyPlatformIsAba) {
  for (const auto& urdf : all_urdfs()) {
    const auto model = build_model_from_urdf_file(urdf);
    const HybridSplit split(*model, {});
    Workspace ws(*model), ref(*model);
    std::mt19937 rng(23);
    const Eigen::VectorXd q = test::random_q(*model, rng);
    const Eigen::VectorXd qd = test::random_vector(rng, model->nv(), 1.5);
    const Eigen::VectorXd tau = test::random_vector(rng, model->nv(), 20.0);
    const Eigen::VectorXd qdd = aba(*model, ref, q, qd, tau);
    EXPECT_LT((hybrid_dynamics(*model, ws, split, q, qd, tau) - qdd).norm(),
              1e-10 * (1 + qdd.norm()));
    hybrid_dynamics_derivatives(*model, ws, split, q, qd, tau);
    aba_derivatives(*model, ref, q, qd, tau);
    const double scale = 1 + ref.dqdd_dq.norm();
    EXPECT_LT((ws.dqdd_dq - ref.dqdd_dq).norm(), 1e-10 * scale) << urdf;
    EXPECT_LT((ws.dqdd_dqd - ref.dqdd_dqd).norm(), 1e-10 * scale) << urdf;
    EXPECT_LT((ws.dqdd_du - ref.Minv).norm(), 1e-10 * ref.Minv.norm()) << urdf;
  }
}

TEST(HybridLimits, FullPlatformIsTheIdentity) {
  for (const auto& urdf : all_urdfs()) {
    const auto model = build_model_from_urdf_file(urdf);
    std::vector<int> all(static_cast<size_t>(model->nv()));
    for (int i = 0; i < model->nv(); ++i) all[static_cast<size_t>(i)] = i;
    const HybridSplit split(*model, all);
    EXPECT_TRUE(split.arm().empty());
    Workspace ws(*model);
    std::mt19937 rng(29);
    const Eigen::VectorXd q = test::random_q(*model, rng);
    const Eigen::VectorXd qd = test::random_vector(rng, model->nv(), 1.5);
    const Eigen::VectorXd u = test::random_vector(rng, model->nv(), 2.0);
    EXPECT_EQ(hybrid_dynamics(*model, ws, split, q, qd, u), u);
    hybrid_dynamics_derivatives(*model, ws, split, q, qd, u);
    EXPECT_EQ(ws.qdd, u);
    EXPECT_TRUE(ws.dqdd_dq.isZero(0.0));
    EXPECT_TRUE(ws.dqdd_dqd.isZero(0.0));
    EXPECT_TRUE(ws.dqdd_du.isIdentity(0.0));
    EXPECT_EQ(hybrid_inverse_dynamics(*model, ws, split, q, qd, u), u);
  }
}

TEST(HybridSplit, FromNamesSortsPlatformAndArm) {
  const auto model = build_model_from_urdf_file(test::robot_urdfs()[0]);
  const auto split = HybridSplit::from_names(*model, {"base_yaw", "base_x", "base_y"});
  EXPECT_EQ(split.platform(), (std::vector<int>{0, 1, 2}));
  ASSERT_EQ(split.arm().size(), static_cast<size_t>(model->nv() - 3));
  EXPECT_EQ(split.arm().front(), 3);
  EXPECT_TRUE(split.is_platform(2));
  EXPECT_FALSE(split.is_platform(3));
}

TEST(HybridSplit, BadArgumentsThrow) {
  const auto model = build_model_from_urdf_file(test::robot_urdfs()[0]);
  const auto other = build_model_from_urdf_file(test::data_urdfs()[0]);
  const int n = model->nv();
  tandem::testing::expect_error(
      [&] {
        HybridSplit(*model, {0, n});
      },
      {"platform joint index " + std::to_string(n), "out of range", "robot_a"});
  tandem::testing::expect_error([&] { HybridSplit(*model, {1, 1}); }, {"'base_y' given twice"});
  tandem::testing::expect_error(
      [&] {
        HybridSplit::from_names(*model, {"base_x", "wheel"});
      },
      {"no joint 'wheel'"});

  const HybridSplit split(*model, {0, 1, 2});
  Workspace ws(*model);
  const Eigen::VectorXd z = Eigen::VectorXd::Zero(n), short_z = Eigen::VectorXd::Zero(n - 1);
  tandem::testing::expect_error(
      [&] { hybrid_dynamics(*model, ws, split, short_z, z, z); },
      {"hybrid_dynamics: argument 'q' has size " + std::to_string(n - 1)});
  tandem::testing::expect_error([&] { hybrid_dynamics(*model, ws, split, z, short_z, z); },
                                {"hybrid_dynamics: argument 'qd'"});
  tandem::testing::expect_error(
      [&] { hybrid_dynamics_derivatives(*model, ws, split, z, z, short_z); },
      {"hybrid_dynamics_derivatives: argument 'u'"});
  tandem::testing::expect_error([&] { hybrid_inverse_dynamics(*model, ws, split, z, z, short_z); },
                                {"argument 'qdd'"});
  // A split built for another model.
  const HybridSplit foreign(*other, {0});
  tandem::testing::expect_error(
      [&] { hybrid_dynamics(*model, ws, foreign, z, z, z); },
      {"hybrid_dynamics: argument 'split' has size " + std::to_string(other->nv())});
  tandem::testing::expect_error([&] { hybrid_inverse_dynamics(*model, ws, foreign, z, z, z); },
                                {"hybrid_inverse_dynamics: argument 'split'"});
}

}  // namespace
}  // namespace tandem::dynamics
