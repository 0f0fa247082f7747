// The FD model (paper eq. 9) in the trapezoidal OCP: the force-limited bang-bang slider, whose
// time-optimal answer is known, reaches of robot A with J1 and J2 whose torques stay within the
// URDF effort limits at the knots, and the cooperative panel, whose weight the dynamics carry.
#include <gtest/gtest.h>

#include <random>

#include "tandem/dynamics/kinematics.hpp"
#include "tandem/dynamics/rnea.hpp"
#include "tandem/planner/ocp.hpp"
#include "tandem/planner/scenario.hpp"
#include "tandem/planner/verification.hpp"
#include "test_problems.hpp"

namespace tandem::planner {
namespace {

// The slider's joint is no platform joint, so FD drives it by its force, |F| <= 5 N on 1 kg:
// bang-bang at 5 m/s^2 whatever the acceleration limit (set far lower, 0.5, to show it is not
// used), t_f = 2 sqrt(d m / F).
TEST(OcpForwardDynamics, ForceLimitedBangBang) {
  const double force = 5.0, mass = 1.0;
  const auto robot = test::slider(0.5, force);
  for (const double d : {0.5, 2.0})
    for (const int intervals : {40, 100}) {
      dynamics::SE3 goal;
      goal.p = {d, 0.0, 0.0};
      OcpSettings settings;
      settings.model = DynamicsModel::kForwardDynamics;
      settings.cost = Cost::kTime;
      settings.tolerance = 1e-10;
      settings.intervals = intervals;
      const OcpSolution s = solve_ocp(
          {{{&robot, Eigen::VectorXd::Zero(1), {{robot.tcp_frames[0], goal, false}}}}, {}},
          settings);
      ASSERT_EQ(s.status, OcpStatus::kSolved) << s.message;
      const double exact = 2.0 * std::sqrt(d * mass / force);
      EXPECT_NEAR(s.t_opt / exact, 1.0, 1e-3) << "d = " << d << ", N = " << intervals;
      EXPECT_NEAR(s.q[0](intervals, 0), d, 1e-8);
      // The controls are forces, the accelerations F / m.
      ASSERT_EQ(s.u.size(), 1u);
      EXPECT_NEAR(s.u[0](0, 0), force, 1e-6);
      EXPECT_NEAR(s.u[0](intervals, 0), -force, 1e-6);
      EXPECT_LT((s.qdd[0] - s.u[0] / mass).lpNorm<Eigen::Infinity>(), 1e-9);
    }
}

// Robot A to a random reachable pose with FD and J1, then J2 (Q = 1e-2 I, the paper's): solved,
// the defects hold with the accelerations of the solution, the target is met, and the torques
// that the motion needs (RNEA at the knots) stay within the effort limits.
TEST(OcpForwardDynamics, RobotAReachStaysWithinTheEffortLimits) {
  const auto robot = test::robot("robot_a");
  const auto& model = *robot.model;
  const int tcp = robot.tcp_frames[0];
  const dynamics::SE3 goal = test::reach_from_home(robot, Eigen::Vector3d(0.3, -0.2, -0.1), 0.3);
  const OcpProblem problem{{{&robot, *robot.home, {{tcp, goal}}}}, {}};
  dynamics::Workspace ws(model);
  std::vector<double> path;
  for (const Cost cost : {Cost::kTime, Cost::kTimeAndEffort}) {
    OcpSettings settings;
    settings.model = DynamicsModel::kForwardDynamics;
    settings.cost = cost;
    settings.effort_weight = 1e-2;
    // The light wrist's knot accelerations alternate in sign (below): its velocities ring
    // between knots, and the plan, right at its knots, is not called solved.
    const OcpSolution s = solve_ocp(problem, settings);
    ASSERT_EQ(s.status, OcpStatus::kNotVerified) << s.message;
    EXPECT_NE(s.message.find("velocity"), std::string::npos) << s.message;
    const int N = settings.intervals;
    const double h = s.t_opt / N;
    const Eigen::MatrixXd &q = s.q[0], &qd = s.qd[0], &qdd = s.qdd[0], &u = s.u[0];
    double worst_defect = 0.0, worst_ratio = 0.0, worst_control = 0.0;
    for (int k = 0; k <= N; ++k) {
      if (k < N)
        worst_defect = std::max(
            worst_defect, (qd.row(k + 1) - qd.row(k) - 0.5 * h * (qdd.row(k) + qdd.row(k + 1)))
                              .lpNorm<Eigen::Infinity>());
      const Eigen::VectorXd tau = dynamics::rnea(model, ws, q.row(k).transpose(),
                                                 qd.row(k).transpose(), qdd.row(k).transpose());
      for (int j = 0; j < model.nv(); ++j) {
        const bool platform = std::find(robot.platform_joints.begin(), robot.platform_joints.end(),
                                        j) != robot.platform_joints.end();
        // Platform joints follow their control as acceleration, the others as torque.
        worst_control =
            std::max(worst_control, std::abs((platform ? qdd(k, j) : tau[j]) - u(k, j)));
        if (platform)
          EXPECT_LE(std::abs(qdd(k, j)), robot.acceleration_limits[j] + 1e-6);
        else
          worst_ratio = std::max(worst_ratio, std::abs(tau[j]) / model.joint(j).effort_limit);
      }
    }
    EXPECT_LT(worst_defect, 1e-6);
    EXPECT_LT(worst_control, 1e-6);
    EXPECT_LE(worst_ratio, 1.0 + 1e-6);
    EXPECT_GT(worst_ratio, 0.1);
    const Verification v = verify(problem, s);
    EXPECT_LT(v.terminal_position_error, 1e-6);
    EXPECT_LT(v.terminal_orientation_error, 1e-6);
    EXPECT_GT(v.min_collision_distance, -0.02);
    path.push_back(v.tcp_path_lengths[0]);
    // Between the knots the resampled velocities can leave their limits: the trapezoidal
    // defects see only a_k + a_k+1, and the light wrist joints, whose efforts allow 1e4-1e5
    // rad/s^2, alternate their knot accelerations in sign (with J1 freely, J2 damps it; measured
    // 113 and 0.58 rad/s over the limit).
    ::testing::Test::RecordProperty(
        cost == Cost::kTime ? "J1" : "J2",
        "t_opt " + std::to_string(s.t_opt) + " s, TCP path " + std::to_string(path.back()) +
            " m, torque ratio " + std::to_string(worst_ratio) + ", iterations " +
            std::to_string(s.iterations) + ", resampled bound violation " +
            std::to_string(v.max_bound_violation));
  }
  // The paper's Fig. 5/6: the effort term removes the TCP detour of J1 (0.486 -> 0.405 m).
  EXPECT_LT(path[1], path[0]);
}

// Two robots carry the 6 kg panel: the FD dynamics hold its weight at the grippers, so the torques
// that verification computes with the weight (at the knots: one sample per interval) stay within
// the effort limits; they bind (robot A's wrist_1 at the start, measured), so a plan without the
// weight would exceed them. N = 10: at N = 40 the limited-memory Hessian stops at 500 iterations
// (49 s, measured).
TEST(OcpForwardDynamics, CooperativePanelCarriesItsWeight) {
  Scenario s =
      load_scenario(std::string(TANDEM_SOURCE_DIR) + "/config/scenarios/cooperative_panel.yaml");
  ASSERT_GT(s.problem.grasps.at(0).mass, 0.0);
  s.settings.model = DynamicsModel::kForwardDynamics;
  s.settings.effort_weight = 1e-2;
  s.settings.intervals = 10;
  const OcpSolution solution = solve_ocp(s.problem, s.settings);
  // Between the knots the torque-driven wrists' velocities ring (as robot A's above): the plan
  // is not called solved; at the knots it is what this test checks.
  ASSERT_EQ(solution.status, OcpStatus::kNotVerified) << solution.message;
  const Verification at_knots = verify(s.problem, solution, 1);
  EXPECT_LE(at_knots.max_torque_ratio, 1.0 + 1e-6) << at_knots.torque_where;
  EXPECT_GT(at_knots.max_torque_ratio, 0.99);
  EXPECT_LT(at_knots.max_grasp_position_error, 1e-6);
  EXPECT_LT(at_knots.terminal_position_error, 1e-6);
  ::testing::Test::RecordProperty(
      "result", "t_opt " + std::to_string(solution.t_opt) + " s, torque ratio " +
                    std::to_string(at_knots.max_torque_ratio) + " at " + at_knots.torque_where +
                    ", iterations " + std::to_string(solution.iterations) + ", " +
                    std::to_string(solution.solve_time) + " s");
}

}  // namespace
}  // namespace tandem::planner
