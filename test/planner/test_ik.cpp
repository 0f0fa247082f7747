// Inverse kinematics: poses reached by forward kinematics of random configurations are found
// again (not necessarily the same q: the robots are redundant), poses out of reach are reported.
#include <gtest/gtest.h>

#include <random>

#include "tandem/description/robot.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "tandem/planner/ik.hpp"

namespace tandem::planner {
namespace {

const std::string kRobots = std::string(TANDEM_SOURCE_DIR) + "/config/robots/";

class Ik : public ::testing::TestWithParam<std::string> {};

TEST_P(Ik, ReachesPosesOfRandomConfigurations) {
  const auto robot = description::load_robot_description(kRobots + GetParam());
  const auto& model = *robot.model;
  dynamics::Workspace ws(model);
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int converged = 0;
  const int trials = 20;
  for (int trial = 0; trial < trials; ++trial) {
    // A configuration near home, moved by up to 1 rad (or 0.5 m on the base).
    Eigen::VectorXd q = *robot.home;
    for (int j = 0; j < model.nq(); ++j) q[j] += u(rng);
    q = q.cwiseMax(model.lower_limits()).cwiseMin(model.upper_limits());
    dynamics::forward_kinematics(model, ws, q);
    std::vector<FrameTarget> targets;
    for (int f : robot.tcp_frames) targets.push_back({f, dynamics::frame_placement(model, ws, f)});
    const IkResult r = solve_ik(model, ws, targets, *robot.home);
    if (!r.converged) continue;
    ++converged;
    dynamics::forward_kinematics(model, ws, r.q);
    for (const auto& t : targets) {
      const dynamics::SE3 T = dynamics::frame_placement(model, ws, t.frame);
      EXPECT_LT((T.p - t.pose.p).norm(), 1e-6);
      EXPECT_LT(rotation_error(T.R, t.pose.R).norm(), 1e-6);
    }
    EXPECT_TRUE((r.q.array() >= model.lower_limits().array()).all());
    EXPECT_TRUE((r.q.array() <= model.upper_limits().array()).all());
  }
  EXPECT_GE(converged, trials * 9 / 10);
}

TEST_P(Ik, ReportsUnreachablePose) {
  const auto robot = description::load_robot_description(kRobots + GetParam());
  const auto& model = *robot.model;
  dynamics::Workspace ws(model);
  std::vector<FrameTarget> targets;
  for (int f : robot.tcp_frames) {
    dynamics::SE3 T;
    T.p = {0.0, 0.0, 5.0};  // 5 m above the floor: no arm here reaches it
    targets.push_back({f, T});
  }
  const IkResult r = solve_ik(model, ws, targets, *robot.home);
  EXPECT_FALSE(r.converged);
  EXPECT_GT(r.position_error, 2.0);
}

INSTANTIATE_TEST_SUITE_P(Robots, Ik, ::testing::Values("robot_a.yaml", "robot_b.yaml"));

}  // namespace
}  // namespace tandem::planner
