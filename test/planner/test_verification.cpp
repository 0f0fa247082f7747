// Verification resamples between the knots: it reproduces the knots, finds the corners that
// spheres cut between knots, and reports torques against the effort limits.
#include <gtest/gtest.h>

#include "tandem/description/robot.hpp"
#include "tandem/dynamics/error.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "tandem/dynamics/rnea.hpp"
#include "tandem/planner/scenario.hpp"
#include "tandem/planner/verification.hpp"
#include "test_problems.hpp"

namespace tandem::planner {
namespace {

TEST(Verification, RobotAReach) {
  const auto robot = test::robot("robot_a");
  const auto& model = *robot.model;
  dynamics::Workspace ws(model);
  const int tcp = robot.tcp_frames[0];
  const dynamics::SE3 goal = test::reach_from_home(robot, Eigen::Vector3d(0.3, -0.2, -0.1), 0.0);
  dynamics::forward_kinematics(model, ws, *robot.home);
  const OcpProblem problem{{{&robot, *robot.home, {{tcp, goal}}}}, {}};
  OcpSettings settings;
  const OcpSolution s = solve_ocp(problem, settings);
  ASSERT_EQ(s.status, OcpStatus::kSolved) << s.message;

  // The interpolant passes through the knots (velocities to the defect tolerance: a knot is
  // reached as the end of the interval before it).
  Eigen::VectorXd q, qd, qdd;
  for (int k = 0; k <= settings.intervals; k += 7) {
    interpolate(s, 0, s.times[k], q, qd, qdd);
    EXPECT_LT((q - s.q[0].row(k).transpose()).norm(), 1e-12);
    EXPECT_LT((qd - s.qd[0].row(k).transpose()).norm(), 1e-8);
    EXPECT_LT((qdd - s.qdd[0].row(k).transpose()).norm(), 1e-12);
  }
  const Verification v = verify(problem, s);
  EXPECT_EQ(v.samples, 10 * settings.intervals + 1);
  EXPECT_LT(v.max_bound_violation, 1e-3) << v.bound_where;
  EXPECT_GT(v.min_collision_distance, 0.0) << v.collision_where;
  EXPECT_GT(v.max_torque_ratio, 0.0);
  EXPECT_LT(v.max_torque_ratio, 1.0) << v.torque_where;
  EXPECT_LT(v.terminal_position_error, 1e-6);
  EXPECT_LT(v.terminal_orientation_error, 1e-6);
  ASSERT_EQ(v.tcp_path_lengths.size(), 1u);
  EXPECT_GT(v.tcp_path_lengths[0], (goal.p - dynamics::frame_placement(model, ws, tcp).p).norm());
  // The daemon's check, the constraints alone: the same figures and places, no torques.
  const Verification c = verify(problem, s, 10, /*torques=*/false);
  EXPECT_EQ(c.max_bound_violation, v.max_bound_violation);
  EXPECT_EQ(c.bound_where, v.bound_where);
  EXPECT_EQ(c.min_collision_distance, v.min_collision_distance);
  EXPECT_EQ(c.collision_where, v.collision_where);
  EXPECT_EQ(c.terminal_position_error, v.terminal_position_error);
  EXPECT_EQ(c.tcp_path_lengths, v.tcp_path_lengths);
  EXPECT_EQ(c.max_torque_ratio, 0.0);
  EXPECT_TRUE(std::isinf(c.max_payload));

  // The payload limit, checked with RNEA's own external wrench: at that mass the worst joint
  // just reaches its effort limit, and 1 % less stays within every limit.
  ASSERT_GT(v.max_payload, 0.0);
  ASSERT_TRUE(std::isfinite(v.max_payload));
  auto worst_ratio = [&](double mass) {
    double worst = 0.0;
    for (int i = 0; i < v.samples; ++i) {
      interpolate(s, 0, s.t_opt * i / (v.samples - 1), q, qd, qdd);
      dynamics::forward_kinematics(model, ws, q);
      dynamics::FrameWrench w{tcp, dynamics::Vector6::Zero()};
      w.wrench.head<3>() = mass * model.gravity();
      const Eigen::VectorXd tau = dynamics::rnea(model, ws, q, qd, qdd, std::span(&w, 1));
      worst = std::max(worst, (tau.array().abs() / model.effort_limits().array()).maxCoeff());
    }
    return worst;
  };
  EXPECT_NEAR(worst_ratio(v.max_payload), 1.0, 1e-9) << v.payload_where;
  EXPECT_LT(worst_ratio(0.99 * v.max_payload), 1.0);
}

}  // namespace
}  // namespace tandem::planner

namespace tandem::planner {
namespace {

// Constraints hold at the knots only; verification must see what happens between them. One
// interval from (0, 0) to (2, 0), at rest at both ends: both knots are clear of the pillar, the
// motion between them goes straight through it.
TEST(Verification, FindsCollisionsBetweenKnots) {
  const auto robot = test::planar_cart_and_pillar();
  dynamics::SE3 goal;
  goal.p = {2.0, 0.0, 0.0};
  OcpSettings settings;
  settings.intervals = 1;
  const OcpProblem problem{
      {{&robot, Eigen::Vector2d(0.0, 0.0), {{robot.tcp_frames[0], goal, false}}}}, {}};
  OcpSolution s;
  s.t_opt = 2.0;
  s.times = Eigen::Vector2d(0.0, 2.0);
  s.q = {(Eigen::Matrix2d() << 0.0, 0.0, 2.0, 0.0).finished()};
  s.qd = {Eigen::Matrix2d::Zero()};
  s.qdd = {Eigen::Matrix2d::Zero()};
  const Verification v = verify(problem, s);
  // Closest at t = 1 s, the cart at (1, 0): 0.05 m from the pillar's centre, radii 0.5.
  EXPECT_NEAR(v.min_collision_distance, 0.05 - 0.5, 1e-12) << v.collision_where;
  EXPECT_NE(v.collision_where.find("pillar/cart at t = 1 s"), std::string::npos)
      << v.collision_where;
  EXPECT_LT(v.terminal_position_error, 1e-12);
  // The verdict says so in words, and that is all it says.
  const auto failures = verification_failures(problem, settings, v, {});
  ASSERT_EQ(failures.size(), 1u);
  EXPECT_EQ(failures[0].check, "collision");
  EXPECT_EQ(verification_failure(problem, settings, v, {}),
            "verification: collision, " + v.collision_where + " at -0.45 m (margin 0 m)");
}

// A plan solved at the robots' own limits (limit_scale 1) lets velocities bulge between the
// knots: within the offline tolerances, beyond the daemon's, whose OCP keeps 5 % away.
TEST(Verification, VerdictOnAReach) {
  const Scenario scenario = load_scenario(std::string(TANDEM_SOURCE_DIR) +
                                          "/config/scenarios/robot_a_point_to_point.yaml");
  const OcpProblem& problem = scenario.problem;
  const OcpSettings& settings = scenario.settings;
  const OcpSolution s = solve_ocp(problem, settings);
  ASSERT_EQ(s.status, OcpStatus::kSolved) << s.message;
  const Verification v = verify(problem, s);
  EXPECT_GT(v.max_rate_excess, 0.0) << v.rate_where;
  EXPECT_EQ(verification_failure(problem, settings, v, offline_tolerances()), "");
  const auto daemon = verification_failures(problem, settings, v, {});
  ASSERT_EQ(daemon.size(), 1u);
  EXPECT_EQ(daemon[0].check, "bounds");
  EXPECT_NE(daemon[0].words.find(v.rate_where + " beyond its limit by "), std::string::npos)
      << daemon[0].words;
  // At 95 % of the limits the knots leave the room: the daemon's tolerances pass it.
  OcpSettings scaled = settings;
  scaled.limit_scale = 0.95;
  const OcpSolution t = solve_ocp(problem, scaled);
  ASSERT_EQ(t.status, OcpStatus::kSolved) << t.message;
  EXPECT_EQ(verification_failure(problem, scaled, verify(problem, t, 10, false), {}), "");
}

// Every criterion, each at its tolerance and just beyond it, in the verdict's order.
TEST(Verification, VerdictCriteria) {
  const auto robot = test::robot("robot_a");
  const OcpProblem problem{{{&robot, *robot.home, {}}}, {}};
  OcpSettings settings;
  settings.model = DynamicsModel::kForwardDynamics;
  settings.collision_margin = 0.01;
  settings.start_overlap = 0.002;
  Verification ok;
  ok.min_collision_distance = 0.008;
  ok.max_position_excess = ok.max_rate_excess = -1.0;
  ok.max_effort_ratio = 1.0;
  ok.max_torque_ratio = 3.0;  // a platform joint's: FD drives those by acceleration
  const VerificationTolerances tol;
  EXPECT_TRUE(verification_failures(problem, settings, ok, tol).empty());
  Verification bad = ok;
  bad.max_position_excess = 2e-6;
  bad.position_where = "robot_a joint lift position at t = 1 s";
  bad.max_rate_excess = 0.5;
  bad.rate_limit = 3.0;
  bad.rate_where = "robot_a joint elbow velocity at t = 3.1 s";
  bad.min_collision_distance = 0.0079;
  bad.min_obstacle_clearance = 0.0;
  bad.max_grasp_position_error = 2e-3;
  bad.terminal_orientation_error = 2e-3;
  bad.max_effort_ratio = 1.01;
  bad.effort_where = "robot_a joint wrist_1 at t = 0.2 s";
  const auto failures = verification_failures(problem, settings, bad, tol);
  std::vector<std::string> checks;
  for (const auto& f : failures) checks.push_back(f.check);
  EXPECT_EQ(checks, (std::vector<std::string>{"bounds", "bounds", "collision", "obstacle", "grasp",
                                              "target", "torque"}));
  EXPECT_EQ(failures[1].words,
            "robot_a joint elbow velocity at t = 3.1 s beyond its limit by 1.5 (50 % of it)");
  EXPECT_EQ(failures[6].words, "robot_a joint wrist_1 at t = 0.2 s at 1.01 times its effort limit");
  // INT leaves torques unconstrained.
  settings.model = DynamicsModel::kIntegrator;
  EXPECT_EQ(verification_failures(problem, settings, bad, tol).size(), 6u);
}

// A configuration checked as a plan at rest: home is clear; q = 0 puts the arm through the
// platform (robot_a.yaml); a wrong size is refused.
TEST(Verification, Configuration) {
  const auto robot = test::robot("robot_a");
  const OcpProblem problem{{{&robot, *robot.home, {}}}, {}};
  const Verification home = verify_configuration(problem, {*robot.home});
  EXPECT_GT(home.min_collision_distance, 0.0) << home.collision_where;
  EXPECT_LE(home.max_position_excess, 0.0);
  const Verification zero =
      verify_configuration(problem, {Eigen::VectorXd::Zero(robot.model->nq())});
  EXPECT_LT(zero.min_collision_distance, 0.0);
  EXPECT_THROW(verify_configuration(problem, {Eigen::VectorXd::Zero(3)}), Error);
  EXPECT_THROW(verify_configuration(problem, {}), Error);
}

}  // namespace
}  // namespace tandem::planner
