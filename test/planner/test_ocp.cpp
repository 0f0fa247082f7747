// The INT + trapezoidal OCP: a problem with a known time-optimal answer (bang-bang), a reach of
// robot A verified against the constraints, and bad problems reported before Ipopt runs.
#include <gtest/gtest.h>

#include <random>

#include "tandem/description/robot.hpp"
#include "tandem/dynamics/collision.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "tandem/dynamics/urdf.hpp"
#include "tandem/planner/ocp.hpp"
#include "tandem/planner/pose_error.hpp"
#include "tandem/planner/scenario.hpp"
#include "tandem/planner/verification.hpp"
#include "test_problems.hpp"

namespace tandem::planner {
namespace {

// The slider rest to rest over d in minimum time (J1, tol 1e-10), with N intervals.
OcpSolution slide(const description::RobotDescription& slider, double d, int intervals,
                  Transcription transcription = Transcription::kTrapezoidal) {
  dynamics::SE3 goal;
  goal.p = {d, 0.0, 0.0};
  OcpSettings settings;
  settings.cost = Cost::kTime;
  settings.tolerance = 1e-10;
  settings.intervals = intervals;
  settings.transcription = transcription;
  // Hermite-Simpson's acceleration quadratic, bounded at knots and midpoints, bulges 12 % past
  // the limit between them on a bang-bang (ocp.hpp): verification allows it here.
  if (transcription == Transcription::kHermiteSimpson) settings.acceptance.rate = 0.15;
  const OcpSolution s = solve_ocp(
      {{{&slider, Eigen::VectorXd::Zero(1), {{slider.tcp_frames[0], goal, false}}}}, {}}, settings);
  EXPECT_EQ(s.status, OcpStatus::kSolved) << s.message;
  return s;
}

TEST(Ocp, BangBangRestToRest) {
  const auto robot = test::slider(2.0);
  auto solve = [&](double d, int intervals) {
    const OcpSolution s = slide(robot, d, intervals);
    EXPECT_NEAR(s.q[0](intervals, 0), d, 1e-8);
    return s.t_opt;
  };
  for (const double d : {0.5, 2.0}) {
    const double exact = 2.0 * std::sqrt(d / 2.0);
    // Trapezoidal collocation interpolates u linearly across the switch, which costs
    // t_f / N^2 (measured); N = 200 brings it below 1e-4, and the error falls as 1 / N^2.
    EXPECT_NEAR(solve(d, 200), exact, 1e-4) << "d = " << d;
    const double e50 = solve(d, 50) - exact, e100 = solve(d, 100) - exact;
    EXPECT_GT(e50, 0.0);
    EXPECT_NEAR(e50 / e100, 4.0, 0.2);
  }
}

// Hermite-Simpson on the same problem: its quadratic control cannot switch inside an interval
// either, but the error is smaller than trapezoidal's at the same N, and the interpolant that
// verification resamples meets every knot (the defects are its exact integral).
TEST(Ocp, HermiteSimpsonBangBangAndItsInterpolant) {
  const auto robot = test::slider(2.0);
  const double d = 2.0, exact = 2.0 * std::sqrt(d / 2.0);
  auto solve = [&](Transcription transcription, int intervals) {
    return slide(robot, d, intervals, transcription);
  };
  const OcpSolution hs = solve(Transcription::kHermiteSimpson, 50);
  const double trapezoidal = solve(Transcription::kTrapezoidal, 50).t_opt;
  EXPECT_NEAR(hs.t_opt, exact, 1e-3);
  EXPECT_LT(std::abs(hs.t_opt - exact), std::abs(trapezoidal - exact));
  ASSERT_EQ(hs.qdd_mid.size(), 1u);
  Eigen::VectorXd q, qd, qdd;
  for (Eigen::Index k = 1; k < hs.times.size(); ++k) {
    // Just before each knot, the interpolant arrives at the knot's values.
    interpolate(hs, 0, hs.times[k] - 1e-12, q, qd, qdd);
    EXPECT_NEAR(q[0], hs.q[0](k, 0), 1e-9) << k;
    EXPECT_NEAR(qd[0], hs.qd[0](k, 0), 1e-9) << k;
  }
}

// Waypoints are passed in turn, each phase with its own free duration: through x = 1 on the way
// to x = 2 the slider keeps its speed (one bang-bang over 2 m), while going to x = 1 and back to
// x = 0.5 it must stop at the turn (two bang-bangs, over 1 m and 0.5 m).
TEST(Ocp, WaypointsArePassedInTurn) {
  const auto robot = test::slider(2.0);
  auto solve = [&](double first, double second) {
    dynamics::SE3 a, b;
    a.p = {first, 0.0, 0.0};
    b.p = {second, 0.0, 0.0};
    OcpSettings settings;
    settings.cost = Cost::kTime;
    settings.tolerance = 1e-10;
    settings.intervals = 100;
    const int tcp = robot.tcp_frames[0];
    const OcpSolution s = solve_ocp(
        {{{&robot, Eigen::VectorXd::Zero(1), {{tcp, a, false, 0}, {tcp, b, false, 1}}}}, {}},
        settings);
    EXPECT_EQ(s.status, OcpStatus::kSolved) << s.message;
    EXPECT_EQ(s.phase_durations.size(), 2);
    EXPECT_EQ(s.times.size(), 2 * settings.intervals + 1);
    EXPECT_NEAR(s.q[0](settings.intervals, 0), first, 1e-8);
    EXPECT_NEAR(s.q[0](2 * settings.intervals, 0), second, 1e-8);
    return s.t_opt;
  };
  // Trapezoidal error t_f / N^2 per phase (see BangBangRestToRest): 1e-3 covers it.
  EXPECT_NEAR(solve(1.0, 2.0), 2.0 * std::sqrt(2.0 / 2.0), 1e-3);
  EXPECT_NEAR(solve(1.0, 0.5), 2.0 * std::sqrt(1.0 / 2.0) + 2.0 * std::sqrt(0.5 / 2.0), 1e-3);
}

// A cart moving in the plane must pass a pillar that stands on the straight line to its goal.
TEST(Ocp, SelfCollisionSpheresAreAvoided) {
  const auto robot = test::planar_cart_and_pillar();
  dynamics::SE3 goal;
  goal.p = {2.0, 0.0, 0.0};
  OcpSettings settings;
  settings.cost = Cost::kTime;
  // The straight-line initial guess passes through the pillar, a little off its centre (on the
  // centre the distance gradient has no sideways component to start from).
  const OcpRobot problem{&robot, Eigen::Vector2d(0.0, 0.0), {{robot.tcp_frames[0], goal, false}}};
  const OcpSolution s = solve_ocp({{problem}, {}}, settings);
  ASSERT_EQ(s.status, OcpStatus::kSolved) << s.message;
  double closest = 1e9;
  for (int k = 0; k <= settings.intervals; ++k) {
    const Eigen::Vector2d c = s.q[0].row(k).transpose();
    closest = std::min(closest, (c - Eigen::Vector2d(1.0, -0.05)).norm() - 0.5);
  }
  EXPECT_GT(closest, -1e-6);
  // The time-optimal path touches the pillar; the tangency lies between knots, so the closest
  // knot is a few millimetres off (t_opt is flat there: 1.6 mm against 1.0 mm moved it 2e-6).
  EXPECT_LT(closest, 5e-3);
  EXPECT_GT(s.t_opt, 2.0 * std::sqrt(2.0 / 2.0) + 1e-3);  // slower than the straight line
  EXPECT_NEAR(s.q[0](settings.intervals, 0), 2.0, 1e-6);
  // Screening (the default) answers the full problem: with every pair at every knot in the NLP
  // the optimum is the same.
  settings.screening_distance = 1e9;
  const OcpSolution all = solve_ocp({{problem}, {}}, settings);
  ASSERT_EQ(all.status, OcpStatus::kSolved) << all.message;
  EXPECT_EQ(all.collision_rows, settings.intervals);
  EXPECT_LT(s.collision_rows, all.collision_rows);
  EXPECT_NEAR(all.t_opt, s.t_opt, 1e-6);
}

// Two carts swap places along nearly the same line: their inter-robot spheres must pass.
TEST(Ocp, InterRobotSpheresAreAvoided) {
  const auto one = test::planar_cart("one"), two = test::planar_cart("two");
  dynamics::SE3 goal_one, goal_two;
  goal_one.p = {2.0, 0.0, 0.0};
  goal_two.p = {0.0, 0.05, 0.0};
  OcpSettings settings;
  settings.cost = Cost::kTime;
  const OcpProblem problem{
      {{&one, Eigen::Vector2d(0.0, 0.0), {{one.tcp_frames[0], goal_one, false}}},
       {&two, Eigen::Vector2d(2.0, 0.05), {{two.tcp_frames[0], goal_two, false}}}},
      {}};
  const OcpSolution s = solve_ocp(problem, settings);
  ASSERT_EQ(s.status, OcpStatus::kSolved) << s.message;
  EXPECT_GT(s.collision_rows, 0);
  double closest = 1e9;
  for (int k = 0; k <= settings.intervals; ++k)
    closest = std::min(closest, (s.q[0].row(k) - s.q[1].row(k)).norm() - 0.4);
  EXPECT_GT(closest, -1e-6);
  EXPECT_GT(s.t_opt, 2.0 * std::sqrt(2.0 / 2.0) + 1e-3);  // slower than driving straight
  EXPECT_NEAR(s.q[0](settings.intervals, 0), 2.0, 1e-6);
  EXPECT_NEAR(s.q[1](settings.intervals, 0), 0.0, 1e-6);
  // Verification sees the inter-robot pairs too, between the knots.
  const Verification v = verify(problem, s);
  EXPECT_LE(v.min_collision_distance, closest + 1e-9);  // the knots are among the samples
  EXPECT_GT(v.min_collision_distance, -0.05);
  EXPECT_NE(v.collision_where.find("one hull/two hull"), std::string::npos) << v.collision_where;
  // The exact Hessian with its coupling blocks and the quasi-Newton one agree.
  settings.exact_hessian = false;
  const OcpSolution lbfgs = solve_ocp(problem, settings);
  ASSERT_EQ(lbfgs.status, OcpStatus::kSolved) << lbfgs.message;
  EXPECT_NEAR(lbfgs.t_opt, s.t_opt, 1e-4);
}

TEST(Ocp, RobotAReachIsFeasibleAndMeetsItsTargets) {
  const auto robot = test::robot("robot_a");
  const auto& model = *robot.model;
  dynamics::Workspace ws(model);
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  Eigen::VectorXd q_target = *robot.home;
  for (int j = 0; j < model.nq(); ++j) q_target[j] += u(rng);
  q_target = q_target.cwiseMax(model.lower_limits()).cwiseMin(model.upper_limits());
  dynamics::forward_kinematics(model, ws, q_target);
  const int tcp = robot.tcp_frames[0];
  const dynamics::SE3 goal = dynamics::frame_placement(model, ws, tcp);

  OcpSettings settings;
  const OcpSolution s = solve_ocp({{{&robot, *robot.home, {{tcp, goal}}}}, {}}, settings);
  ASSERT_EQ(s.status, OcpStatus::kSolved) << s.message;
  EXPECT_GT(s.t_opt, 0.1);
  const int N = settings.intervals;
  const double h = s.t_opt / N;
  const Eigen::MatrixXd &q = s.q[0], &qd = s.qd[0], &qdd = s.qdd[0];
  double worst_defect = 0.0, worst_bound = 0.0;
  for (int k = 0; k <= N; ++k) {
    if (k < N) {
      worst_defect =
          std::max(worst_defect, (q.row(k + 1) - q.row(k) - 0.5 * h * (qd.row(k) + qd.row(k + 1)))
                                     .lpNorm<Eigen::Infinity>());
      worst_defect = std::max(worst_defect,
                              (qd.row(k + 1) - qd.row(k) - 0.5 * h * (qdd.row(k) + qdd.row(k + 1)))
                                  .lpNorm<Eigen::Infinity>());
    }
    for (int j = 0; j < model.nv(); ++j) {
      const auto& joint = model.joint(j);
      worst_bound = std::max({worst_bound, joint.lower - q(k, j), q(k, j) - joint.upper,
                              std::abs(qd(k, j)) - joint.velocity_limit,
                              std::abs(qdd(k, j)) - robot.acceleration_limits[j]});
    }
  }
  EXPECT_LT(worst_defect, 1e-6);
  EXPECT_LT(worst_bound, 1e-6);
  EXPECT_LT((q.row(0).transpose() - *robot.home).norm(), 1e-12);
  EXPECT_LT(qd.row(N).norm(), 1e-12);
  dynamics::forward_kinematics(model, ws, q.row(N).transpose());
  PoseError e;
  pose_error(model, ws, tcp, goal, e);
  EXPECT_LT(e.value.head<6>().norm(), 1e-6);
  // No self-collision pair closer than the margin at any knot, screened into the NLP or not.
  Eigen::VectorXd gradient(model.nv());
  double closest = 1e9;
  for (int k = 0; k <= N; ++k) {
    dynamics::forward_kinematics(model, ws, q.row(k).transpose());
    for (const auto& [ga, gb] : robot.collision.self_pairs) {
      const auto& A = robot.collision.self_groups[static_cast<size_t>(ga)];
      const auto& B = robot.collision.self_groups[static_cast<size_t>(gb)];
      for (int sa = 0; sa < static_cast<int>(A.spheres.size()); ++sa)
        for (int sb = 0; sb < static_cast<int>(B.spheres.size()); ++sb)
          closest =
              std::min(closest, dynamics::sphere_distance(model, ws, {&A, sa}, {&B, sb}, gradient));
    }
  }
  EXPECT_GT(closest, settings.collision_margin - 1e-6);
}

TEST(Ocp, ExactHessianAndQuasiNewtonAgree) {
  const auto robot = test::robot("robot_a");
  const int tcp = robot.tcp_frames[0];
  const dynamics::SE3 goal = test::reach_from_home(robot, Eigen::Vector3d(0.3, -0.2, -0.1), 0.3);
  OcpSettings settings;
  settings.tolerance = 1e-8;
  settings.exact_hessian = true;
  const OcpSolution exact = solve_ocp({{{&robot, *robot.home, {{tcp, goal}}}}, {}}, settings);
  settings.exact_hessian = false;
  const OcpSolution lbfgs = solve_ocp({{{&robot, *robot.home, {{tcp, goal}}}}, {}}, settings);
  ASSERT_EQ(exact.status, OcpStatus::kSolved) << exact.message;
  ASSERT_EQ(lbfgs.status, OcpStatus::kSolved) << lbfgs.message;
  EXPECT_NEAR(exact.t_opt, lbfgs.t_opt, 1e-5);
}

// Tandem's LDL^T and MUMPS factorize the same KKT matrices: the same iterates, so the same
// iterations and optimum, on one robot and on the cooperative pair (its grasps and inter-robot
// pairs make the matrices that fill in most).
TEST(Ocp, TheLinearSolversAgree) {
  for (const char* name : {"robot_a_point_to_point", "cooperative_panel"}) {
    const Scenario scenario =
        load_scenario(std::string(TANDEM_SOURCE_DIR) + "/config/scenarios/" + name + ".yaml");
    OcpSettings settings = scenario.settings;
    settings.linear_solver = LinearSolver::kLdlt;
    const OcpSolution ldlt = solve_ocp(scenario.problem, settings);
    settings.linear_solver = LinearSolver::kMumps;
    const OcpSolution mumps = solve_ocp(scenario.problem, settings);
    ASSERT_EQ(ldlt.status, OcpStatus::kSolved) << name << ": " << ldlt.message;
    ASSERT_EQ(mumps.status, OcpStatus::kSolved) << name << ": " << mumps.message;
    EXPECT_NEAR(ldlt.t_opt, mumps.t_opt, 1e-5 * mumps.t_opt) << name;
    EXPECT_LE(std::abs(ldlt.iterations - mumps.iterations), 3) << name;
  }
}

TEST(Ocp, UnreachableAndInvalidStartAreReportedBeforeSolving) {
  const auto robot = test::robot("robot_a");
  dynamics::SE3 far;
  far.p = {0.0, 0.0, 4.0};
  const OcpSolution unreachable =
      solve_ocp({{{&robot, *robot.home, {{robot.tcp_frames[0], far}}}}, {}});
  EXPECT_EQ(unreachable.status, OcpStatus::kUnreachable);
  EXPECT_NE(unreachable.message.find("out of reach"), std::string::npos) << unreachable.message;

  Eigen::VectorXd bad = *robot.home;
  bad[robot.model->joint_id("lift")] = 0.9;  // beyond the 0.6 m stroke
  const OcpSolution invalid = solve_ocp({{{&robot, bad, {{robot.tcp_frames[0], far}}}}, {}});
  EXPECT_EQ(invalid.status, OcpStatus::kInvalidStart);
  EXPECT_NE(invalid.message.find("joint 'lift'"), std::string::npos) << invalid.message;
}

}  // namespace
}  // namespace tandem::planner

namespace tandem::planner {
namespace {

TEST(Ocp, HermiteSimpsonWithFdIsRefusedWithAReason) {
  const auto robot = test::robot("robot_a");
  OcpSettings settings;
  settings.transcription = Transcription::kHermiteSimpson;
  settings.model = DynamicsModel::kForwardDynamics;
  const dynamics::SE3 goal = test::reach_from_home(robot, Eigen::Vector3d(0.1, 0.0, 0.0), 0.0);
  const OcpSolution s =
      solve_ocp({{{&robot, *robot.home, {{robot.tcp_frames[0], goal}}}}, {}}, settings);
  EXPECT_EQ(s.status, OcpStatus::kInvalidStart);
  EXPECT_NE(s.message.find("INT model only"), std::string::npos) << s.message;
}

}  // namespace
}  // namespace tandem::planner
