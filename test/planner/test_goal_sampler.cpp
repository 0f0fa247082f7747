// The goal sampler's goals are reachable by construction: each comes with a configuration within
// the limits, collision-free with the OCP's margins, above the floor, whose TCPs are on the
// targets (and, with grasps, on the grasp); the same seed draws the same goals.
#include <gtest/gtest.h>

#include "tandem/dynamics/error.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "tandem/planner/goal_sampler.hpp"
#include "tandem/planner/ik.hpp"
#include "tandem/planner/scenario.hpp"
#include "tandem/planner/verification.hpp"

namespace tandem::planner {
namespace {

Scenario shipped(const std::string& name) {
  return load_scenario(std::string(TANDEM_SOURCE_DIR) + "/config/scenarios/" + name + ".yaml");
}

// The witness configuration puts every target frame on its pose.
void expect_on_targets(const OcpProblem& problem, const SampledGoal& goal, double tolerance) {
  for (size_t r = 0; r < problem.robots.size(); ++r) {
    const auto& model = *problem.robots[r].robot->model;
    dynamics::Workspace ws(model);
    dynamics::forward_kinematics(model, ws, goal.configuration[r]);
    for (const FrameTarget& t : goal.targets[r]) {
      const dynamics::SE3 T = dynamics::frame_placement(model, ws, t.frame);
      EXPECT_LT((T.p - t.pose.p).norm(), tolerance);
      EXPECT_LT(rotation_error(T.R, t.pose.R).norm(), tolerance);
      EXPECT_EQ(t.waypoint, 0);
    }
  }
}

void expect_clear(const Scenario& s, const SampledGoal& goal) {
  const Verification v = verify_configuration(s.problem, goal.configuration);
  EXPECT_LE(v.max_position_excess, 0.0) << v.position_where;
  EXPECT_GE(v.min_collision_distance, s.settings.collision_margin) << v.collision_where;
  if (s.problem.obstacles) {
    EXPECT_GE(v.min_obstacle_clearance, s.settings.obstacle_margin) << v.obstacle_where;
  }
  EXPECT_LT(v.max_grasp_position_error, 1e-4);
  for (size_t r = 0; r < goal.configuration.size(); ++r) {
    const auto& model = *s.problem.robots[r].robot->model;
    dynamics::Workspace ws(model);
    dynamics::forward_kinematics(model, ws, goal.configuration[r]);
    for (int f : s.problem.robots[r].robot->tcp_frames)
      EXPECT_GE(dynamics::frame_placement(model, ws, f).p.z(), 0.0);
  }
}

TEST(GoalSampler, RobotA) {
  const Scenario s = shipped("robot_a_point_to_point");
  GoalSamplerOptions options;
  options.seed = 7;
  GoalSampler sampler(s.problem, s.settings, options);
  GoalSampler again(s.problem, s.settings, options);
  options.seed = 8;
  GoalSampler other(s.problem, s.settings, options);
  const Eigen::VectorXd& home = *s.robots[0]->home;
  const auto& model = *s.robots[0]->model;
  for (int g = 0; g < 20; ++g) {
    const SampledGoal goal = sampler.next();
    ASSERT_EQ(goal.targets.size(), 1u);
    ASSERT_EQ(goal.targets[0].size(), 1u);  // robot A's one TCP
    expect_on_targets(s.problem, goal, 1e-9);
    expect_clear(s, goal);
    // The platform within the box around the start, every revolute within a turn of it.
    const Eigen::VectorXd& q = goal.configuration[0];
    for (int j = 0; j < model.nq(); ++j)
      EXPECT_LE(std::abs(q[j] - home[j]),
                model.joint(j).type == dynamics::JointType::kPrismatic ? 1.0 : M_PI + 1e-12);
    EXPECT_EQ(again.next().configuration[0], q);
    EXPECT_NE(other.next().configuration[0], q);
  }
  EXPECT_GT(sampler.rejections().collision, 0);  // q drawn at random collides often
}

// Panel poses within +-0.25 m and 30 degrees of the scenario's target; robot A holds the first
// TCP (its target), robot B follows on the grasp.
TEST(GoalSampler, CooperativePanel) {
  const Scenario s = shipped("cooperative_panel");
  GoalSampler sampler(s.problem, s.settings, {});
  const FrameTarget& centre = s.problem.robots[0].targets[0];
  for (int g = 0; g < 5; ++g) {
    const SampledGoal goal = sampler.next();
    ASSERT_EQ(goal.targets[0].size(), 1u);
    EXPECT_TRUE(goal.targets[1].empty());
    const FrameTarget& t = goal.targets[0][0];
    EXPECT_EQ(t.frame, centre.frame);
    EXPECT_LE((t.pose.p - centre.pose.p).lpNorm<Eigen::Infinity>(), 0.25);
    EXPECT_LE(rotation_error(t.pose.R, centre.pose.R).norm(), 30.0 * M_PI / 180.0 + 1e-9);
    expect_on_targets(s.problem, goal, 1e-6);
    expect_clear(s, goal);
    EXPECT_GE(goal.draws, 1);
  }
}

TEST(GoalSampler, ObstacleMap) {
  const Scenario s = shipped("robot_a_point_to_point_room");
  GoalSampler sampler(s.problem, s.settings, {});
  for (int g = 0; g < 5; ++g) expect_clear(s, sampler.next());
}

// A goal problem: the starts, the targets, the guess from the start.
TEST(GoalSampler, WithGoalAndBadInput) {
  const Scenario s = shipped("robot_a_point_to_point");
  GoalSampler sampler(s.problem, s.settings, {});
  const SampledGoal goal = sampler.next();
  OcpProblem seeded = s.problem;
  seeded.robots[0].guess_seed = *s.robots[0]->home;
  const OcpProblem p = with_goal(seeded, {goal.configuration[0]}, goal);
  EXPECT_EQ(p.robots[0].q0, goal.configuration[0]);
  EXPECT_EQ(p.robots[0].targets.size(), 1u);
  EXPECT_EQ(p.robots[0].guess_seed.size(), 0);
  EXPECT_EQ(with_goal(s.problem, {Eigen::VectorXd()}, goal).robots[0].q0, s.problem.robots[0].q0);
  EXPECT_THROW(with_goal(s.problem, {}, goal), Error);
  GoalSamplerOptions bad;
  bad.ik_seeds = 0;
  EXPECT_THROW(GoalSampler(s.problem, s.settings, bad), Error);
  bad = {};
  bad.platform_box = 0.0;
  EXPECT_THROW(GoalSampler(s.problem, s.settings, bad), Error);
  // Nothing reachable: a floor 10 m up, every TCP below it.
  bad = {};
  bad.floor = 10.0;
  bad.max_draws = 5;
  GoalSampler none(s.problem, s.settings, bad);
  EXPECT_THROW(none.next(), Error);
}

}  // namespace
}  // namespace tandem::planner
