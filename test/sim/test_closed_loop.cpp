// The daemon and the mock robots in lockstep over memq:// (what tandem demo runs): goals are
// reached on the executed motion, within every limit and without collision, through noise,
// dropped states and a disturbance.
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

TEST(ClosedLoop, TheCooperativePanel) {
  const auto s = scenario("cooperative_panel");
  const ClosedLoopResult r = run_closed_loop(s, options_for(s));
  // Its re-solves take 2-5 iterations of 20-40 ms: in a sanitizer build none may finish in
  // time, and the first plan is carried out alone.
  expect_executed_well(r, 1);
  EXPECT_LE(r.executed.max_grasp_position_error, 1e-3);
  EXPECT_LE(r.executed.max_grasp_orientation_error, 1e-2);
  EXPECT_LT(r.largest_message, 65000) << "one UDP datagram";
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

}  // namespace
}  // namespace tandem::sim
