// The daemon and the mock robots in lockstep over memq:// (what tandem demo runs): goals are
// reached on the executed motion, within every limit and without collision, through noise,
// dropped states and a disturbance, and around a box that appears on the path.
#include <gtest/gtest.h>

#include <algorithm>

#include "tandem/sim/closed_loop.hpp"

namespace tandem::sim {
namespace {

planner::Scenario scenario(const std::string& name) {
  return planner::load_scenario(std::string(TANDEM_SOURCE_DIR) + "/config/scenarios/" + name +
                                ".yaml");
}

ClosedLoopOptions options_for(const planner::Scenario& s) {
  ClosedLoopOptions o;
  o.planner.ocp = planner::replanning(s.settings);
  // Deadlines of a sanitizer build: the loop is lockstep, so they change no state, only which
  // re-solves finish.
  o.planner.deadline_fraction = 4.0;
  return o;
}

void expect_executed_well(const ClosedLoopResult& r, int min_plans = 2) {
  EXPECT_TRUE(r.reached) << r.outcome;
  EXPECT_GE(r.plans, min_plans) << "re-solves were published";
  EXPECT_LE(r.executed.terminal_position_error, 1e-3);
  EXPECT_LE(r.executed.terminal_orientation_error, 1e-2);
  EXPECT_LE(r.executed.max_bound_violation, 1e-6) << r.executed.bound_where;
  EXPECT_GE(r.executed.min_collision_distance, -1e-3) << r.executed.collision_where;
  EXPECT_TRUE(r.robot_errors.empty()) << r.robot_errors.front();
}

TEST(ClosedLoop, RobotAReachesItsGoal) {
  const auto s = scenario("robot_a_point_to_point");
  const ClosedLoopResult r = run_closed_loop(s, options_for(s));
  expect_executed_well(r);
  EXPECT_LT(r.largest_message, 65000);
}

TEST(ClosedLoop, ThroughNoiseDroppedStatesAndADisturbance) {
  const auto s = scenario("robot_a_point_to_point");
  ClosedLoopOptions o = options_for(s);
  o.robots.position_noise = 1e-5;
  o.robots.velocity_noise = 1e-4;
  o.robots.drop_probability = 0.1;
  o.impulse_time = 0.4;  // mid-motion, the arm is knocked
  o.impulse_robot = 0;
  o.impulse = Eigen::VectorXd::Zero(10);
  o.impulse.tail(6).setConstant(0.1);
  const ClosedLoopResult r = run_closed_loop(s, o);
  expect_executed_well(r);
}

double mean(const std::vector<int>& v) {
  double sum = 0.0;
  for (const int x : v) sum += x;
  return v.empty() ? 0.0 : sum / static_cast<double>(v.size());
}

// Tracking errors within the bands are the controller's: re-solves start on the plan and take
// no iteration. Fed back whole (bands 0), the same goal is reached by re-solves that work.
TEST(ClosedLoop, TrackingErrorsWithinTheBandsAreTheControllers) {
  const auto s = scenario("robot_a_point_to_point");
  const ClosedLoopResult banded = run_closed_loop(s, options_for(s));
  expect_executed_well(banded);
  ASSERT_GE(banded.resolve_iterations.size(), 2u);
  EXPECT_EQ(mean(banded.resolve_iterations), 0.0);
  ClosedLoopOptions o = options_for(s);
  o.planner.position_band = o.planner.velocity_band = 0.0;
  const ClosedLoopResult whole = run_closed_loop(s, o);
  expect_executed_well(whole);
  EXPECT_GT(mean(whole.resolve_iterations), 0.5);
}

// A goal the robots are at rest on is reached without a solve (its OCP, of zero motion, would
// chase t_f -> 0 for seconds).
TEST(ClosedLoop, AGoalAlreadyReachedIsReachedAtOnce) {
  auto s = scenario("cooperative_panel");
  s.problem = return_problem(s.problem);
  const ClosedLoopResult r = run_closed_loop(s, options_for(s));
  EXPECT_TRUE(r.reached) << r.outcome;
  EXPECT_TRUE(r.cold_times.empty());
  EXPECT_EQ(r.plans, 0);
  EXPECT_NE(r.outcome.find("at rest"), std::string::npos) << r.outcome;
}

TEST(ClosedLoop, TheCooperativePanel) {
  const auto s = scenario("cooperative_panel");
  const ClosedLoopResult r = run_closed_loop(s, options_for(s));
  // On the plan (errors within the bands) its re-solves take no iteration and are published.
  expect_executed_well(r, 3);
  EXPECT_LE(mean(r.resolve_iterations), 0.5);
  EXPECT_LE(r.executed.max_grasp_position_error, 1e-3);
  EXPECT_LE(r.executed.max_grasp_orientation_error, 1e-2);
  EXPECT_LT(r.largest_message, 65000) << "one UDP datagram";
}

// A goal sent while the robots carry the panel (the way back, 0.4 s into the first plan): it is
// planned from where the robots will be on the plan in force when it is solved, and reached at
// rest, within the limits, without collision and on the grasp throughout.
TEST(ClosedLoop, ACooperativeGoalSentWhileTheRobotsMove) {
  const auto s = scenario("cooperative_panel");
  ClosedLoopOptions o = options_for(s);
  o.goals = 2;
  o.preempt_after = 0.4;
  const ClosedLoopResult r = run_closed_loop(s, o);
  EXPECT_TRUE(r.reached) << r.outcome;
  EXPECT_EQ(r.goals_preempted, 1);
  EXPECT_EQ(r.goals_reached, 1);
  EXPECT_TRUE(r.failure.empty()) << r.failure;
  EXPECT_LE(r.executed.max_bound_violation, 1e-6) << r.executed.bound_where;
  EXPECT_GE(r.executed.min_collision_distance, -1e-3) << r.executed.collision_where;
  EXPECT_LE(r.executed.max_grasp_position_error, 1e-3);
  EXPECT_LE(r.executed.max_grasp_orientation_error, 1e-2);
  EXPECT_TRUE(r.robot_errors.empty()) << r.robot_errors.front();
  const auto reached = std::find_if(r.statuses.begin(), r.statuses.end(), [](const auto& m) {
    return m.find("goal 2 reached") != std::string::npos;
  });
  ASSERT_NE(reached, r.statuses.end());
}

TEST(ClosedLoop, GoalAfterGoalWithoutGrowingMemory) {
  const auto s = scenario("robot_a_point_to_point");
  ClosedLoopOptions o = options_for(s);
  o.goals = 10;
  o.timeout = 100.0;
  const ClosedLoopResult r = run_closed_loop(s, o);
  ASSERT_EQ(r.goals_reached, 10) << r.outcome;
  // The allocator's footprint wanders by a few MB from goal to goal (NLPs of changing size);
  // a leak of a MB a goal would lift the second half above the first.
  const long first = *std::max_element(r.rss_kb.begin() + 1, r.rss_kb.begin() + 5);
  const long second = *std::max_element(r.rss_kb.begin() + 5, r.rss_kb.end());
  EXPECT_LE(second, first + 4096) << "kB";
}

// A box appears on robot A's path just after its first plan: the daemon replans around it, the
// executed motion keeps the obstacle margin from it (less the 2 mm that corners cut between
// knots), and the goal is reached. The same box on a channel the daemon does not hear shows
// that the first plan runs through it.
TEST(ClosedLoop, ReplansAroundABoxThatAppearsOnItsPath) {
  const auto s = scenario("robot_a_long_reach");
  ClosedLoopOptions o = options_for(s);
  // The replan's plan starts its budget (2x the last cold solve) after the map: on a loaded
  // machine the solves slow down and it would start too near the box; at most 0.45 s.
  o.planner.cold_time_limit = 0.45;
  MovingBox box;
  box.center = {1.15, -0.2, 1.4};
  box.size = Eigen::Vector3d::Constant(0.1);
  box.appear = 0.12;  // s; the goal is sent at 0.1 s and its plan published then
  o.obstacles.box = box;
  o.obstacles.rate = 0.0;
  const ClosedLoopResult r = run_closed_loop(s, o);
  expect_executed_well(r);
  EXPECT_EQ(r.maps_published, 2) << "the empty map at the start, the box";
  EXPECT_GE(r.map_replans, 1);
  std::string statuses;
  for (const auto& m : r.statuses) statuses += "\n  " + m;
  EXPECT_GE(r.obstacle_clearance, s.settings.obstacle_margin - 0.002)
      << r.obstacle_where << "; the daemon said:" << statuses;

  o.obstacles.channel = "NOT_THE_DAEMONS";
  const ClosedLoopResult blind = run_closed_loop(s, o);
  EXPECT_EQ(blind.map_replans, 0);
  EXPECT_LT(blind.obstacle_clearance, 0.0) << "the box is on the path";
}

}  // namespace
}  // namespace tandem::sim
