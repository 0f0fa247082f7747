// OcpSolver: warm re-solves of a moving problem (the receding-horizon use of the OCP).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "tandem/dynamics/kinematics.hpp"
#include "tandem/planner/ocp.hpp"
#include "tandem/planner/replanner.hpp"
#include "tandem/planner/scenario.hpp"
#include "tandem/planner/verification.hpp"
#include "test_problems.hpp"

namespace tandem::planner {
namespace {

Scenario scenario(const std::string& name) {
  return load_scenario(std::string(TANDEM_SOURCE_DIR) + "/config/scenarios/" + name + ".yaml");
}

// Every robot's state on `plan` at time t.
void states_at(const OcpSolution& plan, double t, std::vector<Eigen::VectorXd>& q,
               std::vector<Eigen::VectorXd>& qd) {
  q.resize(plan.q.size());
  qd.resize(plan.q.size());
  Eigen::VectorXd qdd;
  for (size_t r = 0; r < plan.q.size(); ++r) interpolate(plan, r, t, q[r], qd[r], qdd);
}

// Bounds at the knots (between them trapezoidal collocation lets velocities bulge a little:
// verification reports it), collisions on the resampled trajectory and the targets.
void expect_feasible(const OcpProblem& problem, const OcpSolution& s) {
  for (size_t r = 0; r < problem.robots.size(); ++r) {
    const auto& robot = *problem.robots[r].robot;
    for (Eigen::Index k = 0; k < s.q[r].rows(); ++k)
      for (int j = 0; j < robot.model->nv(); ++j) {
        const auto& joint = robot.model->joint(j);
        EXPECT_LE(s.q[r](k, j), joint.upper + 1e-6);
        EXPECT_GE(s.q[r](k, j), joint.lower - 1e-6);
        EXPECT_LE(std::abs(s.qd[r](k, j)), joint.velocity_limit + 1e-6) << joint.name << k;
        EXPECT_LE(std::abs(s.qdd[r](k, j)), robot.acceleration_limits[j] + 1e-6) << joint.name;
      }
  }
  const Verification v = verify(problem, s);
  EXPECT_GE(v.min_collision_distance, -1e-6) << v.collision_where;
  EXPECT_LE(v.terminal_position_error, 1e-5);  // Ipopt's tol
  EXPECT_LE(v.terminal_orientation_error, 1e-5);
}

// Re-solving from a state on the accepted plan, at one of its knots: Bellman's principle says
// the rest of the plan is still optimal, and on the plan's own knots the shifted plan is that
// rest exactly. Cycles of two intervals (about 50 ms), each accepting its solution, as the
// planner daemon does.
TEST(OcpSolver, WarmResolvesFromThePlanFollowItsTailInFewerIterations) {
  const Scenario sc = scenario("robot_a_point_to_point");
  OcpSolver solver(sc.settings);
  const OcpSolution cold = solver.solve(sc.problem);
  ASSERT_EQ(cold.status, OcpStatus::kSolved) << cold.message;
  EXPECT_FALSE(cold.warm);
  solver.accept();
  std::vector<Eigen::VectorXd> q, qd;
  OcpSolution last = cold;
  int warm_iterations = 0;
  const int cycles = 8;
  for (int cycle = 0; cycle < cycles; ++cycle) {
    const double elapsed = last.times[2];
    states_at(last, elapsed, q, qd);
    const OcpSolution warm = solver.resolve(q, qd, elapsed, 0.0);
    ASSERT_EQ(warm.status, OcpStatus::kSolved) << warm.message;
    EXPECT_TRUE(warm.warm);
    EXPECT_EQ(warm.times.size(), last.times.size() - 2) << "the knots ahead, no more";
    // Not quite the tail: the tail's intervals need not equal those passed any more.
    EXPECT_NEAR(warm.t_opt, last.t_opt - elapsed, 1e-3 * cold.t_opt);
    EXPECT_TRUE(warm.q[0].row(0).transpose().isApprox(q[0], 1e-12));
    EXPECT_TRUE(warm.qd[0].row(0).transpose().isApprox(qd[0], 1e-12));
    expect_feasible(solver.problem(), warm);
    solver.accept();
    warm_iterations += warm.iterations;
    last = warm;
  }
  std::printf("robot A: cold solve %d iterations, warm re-solves %.1f on average (%d cycles)\n",
              cold.iterations, static_cast<double>(warm_iterations) / cycles, cycles);
  EXPECT_LE(warm_iterations, 4 * cycles);
  // The same start again (a cycle that missed its deadline is repeated): the same structure, so
  // Ipopt re-solves the same NLP object.
  const double elapsed = last.times[2];
  states_at(last, elapsed, q, qd);
  ASSERT_EQ(solver.resolve(q, qd, elapsed, 0.0).status, OcpStatus::kSolved);
  const OcpSolution again = solver.resolve(q, qd, elapsed, 0.0);
  EXPECT_TRUE(again.reused_nlp);
  EXPECT_EQ(again.status, OcpStatus::kSolved) << again.message;
}

// Robot A's point-to-point solved and accepted.
class AcceptedReach : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(cold.status, OcpStatus::kSolved) << cold.message;
    solver.accept();
  }
  const Scenario sc = scenario("robot_a_point_to_point");
  OcpSolver solver{sc.settings};
  const OcpSolution cold = solver.solve(sc.problem);
};

TEST_F(AcceptedReach, RecoversFromADisturbance) {
  std::vector<Eigen::VectorXd> q, qd;
  states_at(cold, 0.2, q, qd);
  q[0].tail(6).array() += 0.02;  // the arm knocked aside
  qd[0].tail(6).array() -= 0.1;
  const OcpSolution warm = solver.resolve(q, qd, 0.2, 0.0);
  ASSERT_EQ(warm.status, OcpStatus::kSolved) << warm.message;
  EXPECT_TRUE(warm.q[0].row(0).transpose().isApprox(q[0], 1e-12));
  expect_feasible(solver.problem(), warm);
}

TEST(OcpSolver, DropsTheWaypointsPassed) {
  const Scenario sc = scenario("robot_a_waypoints");
  OcpSolver solver(sc.settings);
  const OcpSolution cold = solver.solve(sc.problem);
  ASSERT_EQ(cold.status, OcpStatus::kSolved) << cold.message;
  ASSERT_GE(cold.phase_durations.size(), 2);
  solver.accept();
  const double elapsed = cold.times[20 + 6];  // 6 knots into the second phase (of 20)
  std::vector<Eigen::VectorXd> q, qd;
  states_at(cold, elapsed, q, qd);
  const OcpSolution warm = solver.resolve(q, qd, elapsed, 0.0);
  ASSERT_EQ(warm.status, OcpStatus::kSolved) << warm.message;
  EXPECT_FALSE(warm.reused_nlp) << "a phase fewer: a new NLP";
  EXPECT_EQ(warm.times.size(), cold.times.size() - 26) << "the 20 + 6 knots passed";
  EXPECT_EQ(warm.phase_durations.size(), cold.phase_durations.size() - 1);
  EXPECT_NEAR(warm.t_opt, cold.t_opt - elapsed, 0.01 * cold.t_opt);
  for (const auto& t : solver.problem().robots[0].targets) EXPECT_GE(t.waypoint, 0);
  expect_feasible(solver.problem(), warm);
}

TEST_F(AcceptedReach, StopsAtItsDeadlineAndKeepsTheAcceptedSolution) {
  std::vector<Eigen::VectorXd> q, qd;
  states_at(cold, 0.1, q, qd);
  q[0].tail(6).array() += 0.05;
  const OcpSolution late = solver.resolve(q, qd, 0.1, 1e-7);
  EXPECT_EQ(late.status, OcpStatus::kSolverFailed);
  EXPECT_NE(late.message.find("out of time"), std::string::npos) << late.message;
  // The next cycle still starts from the accepted solution.
  states_at(cold, 0.15, q, qd);
  const OcpSolution next = solver.resolve(q, qd, 0.15, 0.0);
  EXPECT_EQ(next.status, OcpStatus::kSolved) << next.message;
}

// Robot A's platform crosses 3.6 m and turns a quarter: a plan of seconds. On 10 intervals its
// knots keep the limits and spheres while between them the motion does not (up to 0.4 s an
// interval); the solver refines the grid until verification finds nothing, or else does not
// call the plan solved.
OcpProblem long_reach(const description::RobotDescription& robot) {
  return {{{&robot,
            *robot.home,
            {{robot.tcp_frames[0], test::reach_from_home(robot, {3.0, 2.0, 0.0}, M_PI / 2)}}}},
          {}};
}

TEST(OcpSolver, RefinesTheGridOfALongPlanUntilItVerifies) {
  const auto robot = test::robot("robot_a");
  OcpSettings settings;
  settings.intervals = 10;
  const OcpSolution s = solve_ocp(long_reach(robot), settings);
  ASSERT_EQ(s.status, OcpStatus::kSolved) << s.message;
  EXPECT_GE(s.refinements, 1);
  EXPECT_GT(s.t_opt, 3.0);
  // Every interval within max_interval, and the plan verified between its knots.
  const int intervals = static_cast<int>(s.times.size()) - 1;
  EXPECT_GE(intervals, static_cast<int>(std::ceil(s.t_opt / settings.max_interval - 1e-9)));
  EXPECT_EQ(verification_failure(long_reach(robot), settings, verify(long_reach(robot), s),
                                 offline_tolerances()),
            "");
}

// robot_a_waypoints on 4 intervals a phase: between the knots the wrist passes through the
// shoulder. Refined, it verifies; without refinement it is not called solved.
TEST(OcpSolver, RefinesACoarsePlanThatFailsVerificationOrDoesNotCallItSolved) {
  const Scenario coarse = load_scenario(std::string(TANDEM_SOURCE_DIR) +
                                        "/test/data/scenarios/robot_a_waypoints_coarse.yaml");
  ASSERT_EQ(coarse.settings.max_refinements, 0);
  const OcpSolution s = solve_ocp(coarse.problem, coarse.settings);
  EXPECT_EQ(s.status, OcpStatus::kNotVerified);
  EXPECT_EQ(s.message.rfind("verification: ", 0), 0u) << s.message;
  OcpSettings refining = coarse.settings;
  refining.max_refinements = OcpSettings{}.max_refinements;
  const OcpSolution refined = solve_ocp(coarse.problem, refining);
  ASSERT_EQ(refined.status, OcpStatus::kSolved) << refined.message;
  EXPECT_GE(refined.refinements, 1);
  EXPECT_GT(refined.times.size(), s.times.size());
}

// A stall of Tandem's LDL^T goes on with MUMPS from where it stopped: forced here by a window
// of one iteration, the solve ends where MUMPS alone ends.
TEST(OcpSolver, AStallGoesOnWithMumpsToTheSameOptimum) {
  const Scenario sc = scenario("robot_a_point_to_point");
  OcpSettings stalling = sc.settings, mumps = sc.settings;
  stalling.stall_window = 1;
  mumps.linear_solver = LinearSolver::kMumps;
  const OcpSolution a = solve_ocp(sc.problem, stalling);
  const OcpSolution b = solve_ocp(sc.problem, mumps);
  ASSERT_EQ(a.status, OcpStatus::kSolved) << a.message;
  ASSERT_EQ(b.status, OcpStatus::kSolved) << b.message;
  EXPECT_GE(a.stalls, 1);
  EXPECT_EQ(b.stalls, 0);
  EXPECT_NEAR(a.t_opt, b.t_opt, 1e-4 * b.t_opt);  // both within Ipopt's tol of it
}

TEST(OcpSolver, RefusesBadStarts) {
  const Scenario sc = scenario("robot_a_point_to_point");
  OcpSolver solver(sc.settings);
  std::vector<Eigen::VectorXd> q{sc.problem.robots[0].q0}, qd{Eigen::VectorXd::Zero(10)};
  OcpSolution s = solver.resolve(q, qd, 0.1, 0.0);
  EXPECT_EQ(s.status, OcpStatus::kInvalidStart);
  EXPECT_NE(s.message.find("no accepted solution"), std::string::npos) << s.message;
  ASSERT_EQ(solver.solve(sc.problem).status, OcpStatus::kSolved);
  solver.accept();
  qd[0][3] = 1e3;
  s = solver.resolve(q, qd, 0.1, 0.0);
  EXPECT_EQ(s.status, OcpStatus::kInvalidStart);
  EXPECT_NE(s.message.find("start velocity of joint"), std::string::npos) << s.message;
  qd[0][3] = 0.0;
  s = solver.resolve(q, qd, 100.0, 0.0);
  EXPECT_NE(s.message.find("is not within the accepted plan"), std::string::npos) << s.message;
  s = solver.resolve({}, {}, 0.1, 0.0);
  EXPECT_NE(s.message.find("starts for 0 robots"), std::string::npos) << s.message;
  // A cold problem with a start velocity beyond the limits is refused before Ipopt runs.
  OcpProblem moving = sc.problem;
  moving.robots[0].qd0 = Eigen::VectorXd::Constant(10, 1e3);
  s = solve_ocp(moving, sc.settings);
  EXPECT_EQ(s.status, OcpStatus::kInvalidStart);
  EXPECT_NE(s.message.find("start velocity"), std::string::npos) << s.message;
}

// The guess's inverse kinematics starts at guess_seed: from a start wound far from home (where
// robot A had drifted in a soak, goal after goal), a guess seeded at home ends at home and the
// plan near it, while the default guess and plan stay on the drifted side.
TEST(OcpSolver, TheGuessStartsItsInverseKinematicsAtTheSeed) {
  const Scenario sc = scenario("robot_a_point_to_point");
  OcpProblem p = sc.problem;
  OcpRobot& r = p.robots[0];
  const Eigen::VectorXd home = *r.robot->home;
  r.q0.resize(10);
  r.q0 << 0.662016468, 0.496903856, -1.285423321, 0.164527223, -5.833445609, -3.098853678,
      1.085494124, 0.442563227, 4.71238898, 5.447501684;
  dynamics::Workspace ws(*r.robot->model);
  dynamics::forward_kinematics(*r.robot->model, ws, home);
  r.targets = {{r.robot->tcp_frames[0],
                dynamics::frame_placement(*r.robot->model, ws, r.robot->tcp_frames[0])}};
  const OcpSolution drifted = solve_ocp(p, sc.settings);
  r.guess_seed = home;
  const OcpSolution seeded = solve_ocp(p, sc.settings);
  ASSERT_EQ(drifted.status, OcpStatus::kSolved) << drifted.message;
  ASSERT_EQ(seeded.status, OcpStatus::kSolved) << seeded.message;
  const auto from_home = [&](const OcpSolution& s) {
    return (s.q[0].bottomRows<1>().transpose() - home).norm();
  };
  EXPECT_LT(from_home(*seeded.guess), 1e-3);
  EXPECT_GT(from_home(*drifted.guess), 1.0);
  // The plan's end is free in the null space: it unwinds most of the way (2.7 against 10.7).
  EXPECT_LT(from_home(seeded), 0.5 * from_home(drifted));
  expect_feasible(p, seeded);
}

// A start on a position limit (a replanner's robot B after its shoulder drifted there): the
// knots after it keep position_margin inside, so the trajectory between them stays within the
// limit too.
TEST(OcpSolver, KnotsAfterTheStartKeepThePositionMargin) {
  const Scenario sc = scenario("robot_a_point_to_point");
  OcpProblem p = sc.problem;
  const auto& model = *p.robots[0].robot->model;
  const int wrist = model.joint_id("wrist_3");
  p.robots[0].q0[wrist] = model.joint(wrist).upper;
  const OcpSettings settings = replanning(sc.settings);  // 1e-3 inside, 95 % of the limits
  ASSERT_EQ(settings.position_margin, 1e-3);
  const OcpSolution s = solve_ocp(p, settings);
  ASSERT_EQ(s.status, OcpStatus::kSolved) << s.message;
  for (Eigen::Index k = 1; k < s.q[0].rows(); ++k)
    for (int j = 0; j < model.nv(); ++j) {
      EXPECT_LE(s.q[0](k, j), model.joint(j).upper - 1e-3 + 1e-8) << model.joint(j).name << k;
      EXPECT_GE(s.q[0](k, j), model.joint(j).lower + 1e-3 - 1e-8) << model.joint(j).name << k;
    }
  const Verification v = verify(p, s);
  EXPECT_LE(v.max_bound_violation, 1e-6) << v.bound_where;
}

// Measured states are never exactly on the grasp: the offsets taken when the workpiece is
// grasped hold for every re-solve, so the grasp does not drift from plan to plan, and a
// follower's start is moved onto the grasp.
TEST(OcpSolver, KeepsTheGraspOffsetsOfTheFirstSolve) {
  const Scenario sc = scenario("cooperative_panel");
  OcpSolver solver(sc.settings);
  const OcpSolution cold = solver.solve(sc.problem);
  ASSERT_EQ(cold.status, OcpStatus::kSolved) << cold.message;
  solver.accept();
  const std::vector<dynamics::SE3> offsets = solver.problem().grasps[0].offsets;
  ASSERT_EQ(offsets.size(), 1u);
  std::vector<Eigen::VectorXd> q, qd;
  const double elapsed = cold.times[8];
  states_at(cold, elapsed, q, qd);
  q[1][8] += 1e-4;  // a tracking error on robot B's arm: off the grasp by about 0.05 mm
  const OcpSolution warm = solver.resolve(q, qd, elapsed, 0.0);
  ASSERT_EQ(warm.status, OcpStatus::kSolved) << warm.message;
  std::printf("cooperative panel: cold %d iterations %.0f ms, warm %d iterations %.0f ms\n",
              cold.iterations, 1e3 * cold.solve_time, warm.iterations, 1e3 * warm.solve_time);
  EXPECT_TRUE(solver.problem().grasps[0].offsets[0].p.isApprox(offsets[0].p, 1e-15));
  const Verification v = verify(solver.problem(), warm);
  EXPECT_LE(v.max_grasp_position_error, 1e-3);
  EXPECT_LE(v.max_grasp_orientation_error, 1e-3);
}

}  // namespace
}  // namespace tandem::planner
