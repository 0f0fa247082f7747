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

namespace tandem::planner {
namespace {

// Joint weights steer a redundant robot: with the platform's steps expensive, a reach is done
// with less platform motion (the guess of the OCP weights joints by 1 / acceleration limit).
TEST(IkWeights, ExpensiveJointsMoveLess) {
  const auto robot = description::load_robot_description(std::string(TANDEM_SOURCE_DIR) +
                                                         "/config/robots/robot_a.yaml");
  const auto& model = *robot.model;
  dynamics::Workspace ws(model);
  dynamics::forward_kinematics(model, ws, *robot.home);
  FrameTarget target{robot.tcp_frames[0],
                     dynamics::frame_placement(model, ws, robot.tcp_frames[0])};
  target.pose.p += Eigen::Vector3d(0.25, 0.15, -0.1);
  IkOptions uniform, weighted;
  weighted.joint_weights = Eigen::VectorXd::Ones(model.nv());
  for (const char* j : {"base_x", "base_y", "base_yaw", "lift"})
    weighted.joint_weights[model.joint_id(j)] = 100.0;
  const IkResult a = solve_ik(model, ws, {target}, *robot.home, uniform);
  const IkResult b = solve_ik(model, ws, {target}, *robot.home, weighted);
  ASSERT_TRUE(a.converged && b.converged);
  auto platform_motion = [&](const Eigen::VectorXd& q) {
    double sum = 0.0;
    for (const char* j : {"base_x", "base_y", "base_yaw", "lift"})
      sum += std::abs(q[model.joint_id(j)] - (*robot.home)[model.joint_id(j)]);
    return sum;
  };
  EXPECT_LT(platform_motion(b.q), 0.5 * platform_motion(a.q));
}

}  // namespace
}  // namespace tandem::planner
