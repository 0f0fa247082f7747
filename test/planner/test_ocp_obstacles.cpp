// Solves with obstacle maps: the spheres keep the margin from the occupied voxels at every knot,
// and verification against the octree (10x the grid) finds at most a corner cut between knots.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include "tandem/planner/obstacle_map.hpp"
#include "tandem/planner/verification.hpp"
#include "test_problems.hpp"

namespace tandem::planner {
namespace {

void box(octomap::OcTree& tree, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  for (double x = lo.x() + 0.025; x < hi.x(); x += 0.05)
    for (double y = lo.y() + 0.025; y < hi.y(); y += 0.05)
      for (double z = lo.z() + 0.025; z < hi.z(); z += 0.05)
        tree.updateNode(
            octomap::point3d(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)),
            true, true);
}

// Robot A drives 1.5 m forward along a wall on its left (y = 0.7) past a post on its right that
// reaches into its straight path (to y = -0.3; the platform spheres reach 0.44 to the side): the
// platform has to squeeze between them, 0.06 m to spare.
TEST(OcpObstacles, ARobotDrivingPastAWallKeepsTheClearance) {
  const auto robot = test::robot("robot_a");
  octomap::OcTree tree(0.05);
  box(tree, {-1.0, 0.7, 0.0}, {3.5, 0.8, 2.0});
  box(tree, {0.9, -1.0, 0.0}, {1.2, -0.3, 1.6});
  tree.updateInnerOccupancy();
  tree.prune();
  OcpProblem problem{
      {{&robot,
        *robot.home,
        {{robot.tcp_frames[0], test::reach_from_home(robot, {1.5, 0.0, -0.1}, 0.0)}}}},
      {}};
  OcpSettings settings;
  settings.obstacle_margin = 0.03;
  const OcpSolution free = solve_ocp(problem, settings);
  ASSERT_EQ(free.status, OcpStatus::kSolved) << free.message;
  problem.obstacles = make_obstacle_map(tree);
  const OcpSolution s = solve_ocp(problem, settings);
  ASSERT_EQ(s.status, OcpStatus::kSolved) << s.message;
  EXPECT_GT(s.obstacle_rows, 0);
  // The map matters: the motion planned without it drives through the post.
  EXPECT_LT(verify(problem, free).min_obstacle_clearance, 0.0);
  // At the knots the margin holds; between them a sphere may cut a corner of it.
  EXPECT_GT(verify(problem, s, 1).min_obstacle_clearance, settings.obstacle_margin - 1e-6);
  const Verification v = verify(problem, s);
  EXPECT_GT(v.min_obstacle_clearance, settings.obstacle_margin - 2e-3) << v.obstacle_where;
  EXPECT_LT(v.min_obstacle_clearance, settings.obstacle_margin + 0.02) << "the squeeze is active";
  EXPECT_GT(v.min_collision_distance, -1e-4);
  EXPECT_LT(v.max_bound_violation, 1e-3);
  RecordProperty("t_opt_free", std::to_string(free.t_opt));
  RecordProperty("t_opt_with_obstacles", std::to_string(s.t_opt));
}

// A start that the self filter cannot clear (the margin wider than the filter) is bad input,
// named.
TEST(OcpObstacles, AStartWithinTheMarginIsRejected) {
  const auto robot = test::robot("robot_a");
  octomap::OcTree tree(0.05);
  box(tree, {-1.0, 0.52, 0.0}, {1.0, 0.62, 1.0});  // 0.08 m from the platform spheres
  ObstacleMapOptions options;
  options.self_filter = 0.02;
  const OcpProblem problem{
      {{&robot,
        *robot.home,
        {{robot.tcp_frames[0], test::reach_from_home(robot, {0.1, 0.0, 0.0}, 0.0)}}}},
      {},
      make_obstacle_map(tree, options, "the test map")};
  OcpSettings settings;
  settings.obstacle_margin = 0.1;
  const OcpSolution s = solve_ocp(problem, settings);
  EXPECT_EQ(s.status, OcpStatus::kInvalidStart);
  EXPECT_NE(s.message.find("within the obstacle margin"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("the test map"), std::string::npos) << s.message;
}

TEST(OcpObstacles, MultipleShootingRejectsAMap) {
  const auto robot = test::robot("robot_a");
  octomap::OcTree tree(0.05);
  box(tree, {2.0, 2.0, 0.0}, {2.1, 2.1, 1.0});
  OcpProblem problem{{{&robot,
                       *robot.home,
                       {{robot.tcp_frames[0], test::reach_from_home(robot, {0.1, 0, 0}, 0)}}}},
                     {},
                     make_obstacle_map(tree)};
  OcpSettings settings;
  settings.transcription = Transcription::kMultipleShooting;
  const OcpSolution s = solve_ocp(problem, settings);
  EXPECT_EQ(s.status, OcpStatus::kInvalidStart);
  EXPECT_EQ(s.message, "multiple shooting does not check obstacle maps: use collocation");
}

}  // namespace
}  // namespace tandem::planner
