// The Replanner without a transport: a goal is reached only at rest, and a goal sent while the
// robots move is planned from where they will be on the plan in force when its solve is done.
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <vector>

#include "tandem/planner/multistart.hpp"
#include "tandem/planner/plan_message.hpp"
#include "tandem/planner/replanner.hpp"
#include "tandem/planner/scenario.hpp"
#include "test_problems.hpp"

namespace tandem::planner {
namespace {

struct Recorder : ReplannerSink {
  std::vector<tandem::trajectory_t> plans;
  std::vector<tandem::planner_status_t> statuses;
  void publish(const tandem::trajectory_t& plan) override { plans.push_back(plan); }
  void publish(const tandem::planner_status_t& status) override { statuses.push_back(status); }
  bool said(int8_t state) const {
    for (const auto& s : statuses)
      if (s.state == state) return true;
    return false;
  }
};

// Robot A at knot k of a published plan (positions and velocities as planned), at its time.
tandem::robot_state_t on_plan(const description::RobotDescription& robot,
                              const tandem::trajectory_t& plan, int k,
                              double extra_velocity = 0.0) {
  const tandem::robot_trajectory_t& r = plan.robots.front();
  tandem::robot_state_t s = test::home_state(robot, 0);
  s.utime =
      plan.start_utime + static_cast<int64_t>(std::llround(r.t[static_cast<size_t>(k)] * 1e6));
  for (int j = 0; j < r.num_joints; ++j) {
    s.q[static_cast<size_t>(j)] = r.q[static_cast<size_t>(k)][static_cast<size_t>(j)];
    s.qd[static_cast<size_t>(j)] =
        r.qd[static_cast<size_t>(k)][static_cast<size_t>(j)] + extra_velocity;
  }
  return s;
}

class ReplannerRobotA : public ::testing::Test {
 protected:
  void SetUp() override {
    scenario = load_scenario(std::string(TANDEM_SOURCE_DIR) +
                             "/config/scenarios/robot_a_point_to_point.yaml");
    settings.ocp = replanning(scenario.settings);
    replanner = std::make_unique<Replanner>(
        std::vector<const description::RobotDescription*>{&robot}, settings, sink);
    // The planner's clock is the robot's (states arrive as they are measured): a state that
    // comes seconds after the one before is not a clock that jumped.
    replanner->set_clock([this] { return now; });
    arrive(test::home_state(robot, 1'000'000));
    replanner->on_goal(goal_message(scenario.problem, 1, 1'000'000));
    replanner->update();
    ASSERT_EQ(sink.plans.size(), 1u);
  }
  void arrive(const tandem::robot_state_t& state) {
    now = state.utime;
    replanner->on_state(state, now);
  }
  const description::RobotDescription robot = test::robot("robot_a");
  int64_t now = 0;  ///< us, the planner's clock
  Scenario scenario;
  ReplannerSettings settings;
  Recorder sink;
  std::unique_ptr<Replanner> replanner;
};

TEST_F(ReplannerRobotA, ReachesTheGoalOnlyAtRest) {
  const tandem::trajectory_t plan = sink.plans.front();
  const int last = plan.robots.front().num_knots - 1;
  // At the targets after the plan's end, but the joints still move at 1 cm/s or 0.01 rad/s.
  tandem::robot_state_t moving = on_plan(robot, plan, last, 0.01);
  moving.utime += 100'000;
  arrive(moving);
  replanner->update();
  EXPECT_FALSE(sink.said(tandem::planner_status_t::REACHED));
  EXPECT_EQ(replanner->state(), int8_t{tandem::planner_status_t::EXECUTING});
  tandem::robot_state_t resting = on_plan(robot, plan, last);
  resting.utime = moving.utime + 50'000;
  arrive(resting);
  replanner->update();
  EXPECT_TRUE(sink.said(tandem::planner_status_t::REACHED));
}

TEST_F(ReplannerRobotA, AGoalSentInMotionStartsOnThePlanInForce) {
  const tandem::trajectory_t plan = sink.plans.front();
  const int k = plan.robots.front().num_knots / 3;
  const tandem::robot_state_t mid = on_plan(robot, plan, k);
  arrive(mid);
  OcpProblem back = scenario.problem;
  back.robots[0].targets = {{robot.tcp_frames[0], test::reach_from_home(robot, {0, 0, 0}, 0.0)}};
  replanner->on_goal(goal_message(back, 2, mid.utime));
  // A solve that ran out of its budget is tried again with twice the budget at the next update
  // (a loaded machine).
  for (int attempt = 0; attempt < settings.map_replan_attempts && sink.plans.size() < 2; ++attempt)
    replanner->update();
  ASSERT_GE(sink.plans.size(), 2u);
  const tandem::trajectory_t& next = sink.plans.back();
  EXPECT_EQ(next.goal_id, 2);
  // It starts on a knot of the plan in force after the state it was planned at, from that
  // knot's state (the robots track within the bands: nothing to add; the knot's time on the
  // wire is in microseconds).
  ASSERT_GT(next.start_utime, mid.utime);
  const tandem::robot_trajectory_t& old = plan.robots.front();
  const double t = 1e-6 * static_cast<double>(next.start_utime - plan.start_utime);
  int knot = -1;
  for (int i = 0; i < old.num_knots; ++i)
    if (std::abs(old.t[static_cast<size_t>(i)] - t) < 1e-6) knot = i;
  ASSERT_GE(knot, k + 1) << "t = " << t;
  for (int j = 0; j < old.num_joints; ++j) {
    EXPECT_NEAR(next.robots.front().q[0][static_cast<size_t>(j)],
                old.q[static_cast<size_t>(knot)][static_cast<size_t>(j)], 1e-6);
    EXPECT_NEAR(next.robots.front().qd[0][static_cast<size_t>(j)],
                old.qd[static_cast<size_t>(knot)][static_cast<size_t>(j)], 1e-6);
  }
}

// A new goal's cold search keeps the shortest verified plan of its guesses: the robots' states,
// their homes, then multistart_seeds' random ones of the goal's id, the guesses solve_multistart
// makes with that seed.
TEST(ReplannerSearch, KeepsTheShortestPlanOfItsGuesses) {
  const Scenario scenario = load_scenario(std::string(TANDEM_SOURCE_DIR) +
                                          "/config/scenarios/robot_a_point_to_point.yaml");
  const description::RobotDescription robot = test::robot("robot_a");
  ReplannerSettings settings;
  settings.ocp = replanning(scenario.settings);
  settings.cold_search_time = settings.cold_time_limit;  // every guess, however loaded the machine
  constexpr int64_t kGoal = 1;
  OcpProblem problem = scenario.problem;
  problem.robots[0].q0 = *robot.home;
  problem.robots[0].qd0.setZero();
  MultiStartOptions m;
  m.starts = settings.cold_starts;
  m.seed = static_cast<unsigned>(kGoal);
  m.tolerances = VerificationTolerances{};
  const MultiStartResult best = solve_multistart(problem, settings.ocp, m);
  ASSERT_GE(best.best_start, 2) << "a random guess beats the states' and the homes'";

  Recorder sink;
  Replanner replanner({&robot}, settings, sink);
  replanner.on_state(test::home_state(robot, 1'000'000));
  replanner.on_goal(goal_message(problem, kGoal, 1'000'000));
  const auto began = std::chrono::steady_clock::now();
  replanner.update();
  const double took =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  ASSERT_EQ(sink.plans.size(), 1u);
  // Published when the search is done, the plan starts after all of it (the robots' clock ran
  // on meanwhile), whichever guess it came from, less what publishing took (15 ms under ASan).
  EXPECT_GE(sink.plans.front().start_utime, 1'000'000 + static_cast<int64_t>((took - 0.05) * 1e6));
  const double t_opt = sink.plans.front().robots.front().t.back();
  EXPECT_NEAR(t_opt, best.best.t_opt, 1e-3 * t_opt);
  EXPECT_LT(t_opt, best.starts[0].t_opt);
}

}  // namespace
}  // namespace tandem::planner
