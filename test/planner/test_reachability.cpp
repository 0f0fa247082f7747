// Collision-aware inverse kinematics of a problem's robots: full turns chosen nearest a
// reference, goals that no configuration reaches said as unreachable (out of reach, or only in
// collision), reachable ones not.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tandem/dynamics/kinematics.hpp"
#include "tandem/planner/reachability.hpp"
#include "tandem/planner/scenario.hpp"
#include "test_problems.hpp"

namespace tandem::planner {
namespace {

Scenario scenario(const std::string& name) {
  return load_scenario(std::string(TANDEM_SOURCE_DIR) + "/config/scenarios/" + name + ".yaml");
}

TEST(NearestTurns, MovesFullTurnJointsByWholeTurnsWithinTheLimits) {
  const auto robot = test::robot("robot_a");
  const auto& model = *robot.model;
  const int wrist = model.joint_id("wrist_3");  // [-2 pi, 2 pi]
  const int lift = model.joint_id("lift");      // prismatic
  Eigen::VectorXd q = *robot.home, reference = *robot.home;
  q[wrist] = 5.0;
  reference[wrist] = -1.0;
  q[lift] = 0.5;
  const Eigen::VectorXd turned = nearest_turns(model, q, reference);
  EXPECT_NEAR(turned[wrist], 5.0 - 2.0 * M_PI, 1e-12);
  EXPECT_EQ(turned[lift], 0.5);
  // A turn that would leave the limits is not taken.
  q[wrist] = -6.0;
  reference[wrist] = 6.2;
  EXPECT_NEAR(nearest_turns(model, q, reference)[wrist], -6.0 + 2.0 * M_PI, 1e-12);
  q[wrist] = 0.1;
  reference[wrist] = 6.2;  // 0.1 + 2 pi = 6.38 is beyond 2 pi: stays
  EXPECT_EQ(nearest_turns(model, q, reference)[wrist], 0.1);
}

TEST(Reachability, TheShippedGoalsAreReachable) {
  for (const char* name : {"robot_a_point_to_point", "cooperative_panel", "two_robots_meet",
                           "cooperative_panel_room"}) {
    const Scenario s = scenario(name);
    EXPECT_EQ(unreachable_reason(s.problem, s.settings), "") << name;
  }
}

TEST(Reachability, APanelOutOfReachIsSaidToBe) {
  Scenario s = scenario("cooperative_panel");
  for (FrameTarget& t : s.problem.robots[0].targets) t.pose.p.z() += 1.5;
  const std::string why = unreachable_reason(s.problem, s.settings);
  EXPECT_EQ(why.rfind("unreachable: robot '", 0), 0u) << why;
  EXPECT_NE(why.find("the closest configuration found is"), std::string::npos) << why;
  // solve_ocp says so before Ipopt runs.
  const OcpSolution solved = solve_ocp(s.problem, s.settings);
  EXPECT_EQ(solved.status, OcpStatus::kUnreachable) << solved.message;
}

// In the room, robot A's TCP 5 cm into the wall the panel goes against (inner face y = 0.75 m),
// the tool pointing into it: the arm reaches the pose, but only with its wrist in the wall.
Scenario into_the_wall() {
  Scenario s = scenario("robot_a_point_to_point_room");
  FrameTarget& t = s.problem.robots[0].targets.front();
  t.pose.p = {0.5, 0.80, 1.0};
  t.pose.R = Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return s;
}

TEST(Reachability, AGoalReachedOnlyInCollisionIsUnreachable) {
  const Scenario s = into_the_wall();
  const auto& robot = *s.problem.robots[0].robot;
  dynamics::Workspace ws(*robot.model);
  // Without the map the pose is reached ...
  ASSERT_TRUE(solve_ik(*robot.model, ws, s.problem.robots[0].targets, *robot.home).converged);
  // ... with it it is not.
  const std::string why = unreachable_reason(s.problem, s.settings);
  EXPECT_NE(why.find("unreachable: robot 'robot_a' at waypoint 0: its targets are reached only in "
                     "collision"),
            std::string::npos)
      << why;
}

// A solve that fails on such a goal says why it cannot succeed, not only that Ipopt stopped.
TEST(Reachability, AFailedSolveOfAGoalReachedOnlyInCollisionSaysUnreachable) {
  Scenario s = into_the_wall();
  s.settings.max_iterations = 60;
  const OcpSolution solved = solve_ocp(s.problem, s.settings);
  EXPECT_EQ(solved.status, OcpStatus::kUnreachable) << solved.message;
  EXPECT_EQ(solved.message.rfind("unreachable: ", 0), 0u) << solved.message;
}

// The guess's inverse kinematics keeps the robot's spheres apart where plain inverse
// kinematics lets them overlap, on targets of random collision-free configurations.
TEST(GuessIk, IsCollisionFreeWhereItConverges) {
  const auto robot = test::robot("robot_a");
  const auto& model = *robot.model;
  dynamics::Workspace ws(model);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  int converged = 0, trials = 0;
  while (trials < 20) {
    Eigen::VectorXd q = *robot.home;
    for (int j = 0; j < model.nv(); ++j) q[j] += u(rng);
    q = q.cwiseMax(model.lower_limits()).cwiseMin(model.upper_limits());
    dynamics::forward_kinematics(model, ws, q);
    const std::vector<FrameTarget> targets{
        {robot.tcp_frames[0], dynamics::frame_placement(model, ws, robot.tcp_frames[0])}};
    // The least distance of the robot's self pairs at a configuration: no iteration, only the
    // distances where it starts.
    IkOptions measure;
    measure.collision = &robot.collision;
    measure.max_iterations = 0;
    measure.restarts = 0;
    auto clearance = [&](const Eigen::VectorXd& at) {
      return solve_ik(model, ws, targets, at, measure).clearance;
    };
    if (clearance(q) < 0.0) continue;  // targets of collision-free configurations only
    ++trials;
    const IkResult ik = guess_ik(robot, OcpSettings{}, nullptr, ws, targets, *robot.home, {});
    ASSERT_LT(ik.position_error, 1e-6);
    if (clearance(ik.q) >= 0.0) ++converged;
  }
  EXPECT_GE(converged, 18) << "of 20";
}

}  // namespace
}  // namespace tandem::planner
