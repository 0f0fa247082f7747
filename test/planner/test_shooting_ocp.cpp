// Multiple shooting (the paper's SA): the bang-bang rest-to-rest time, which piecewise-constant
// controls represent exactly, and robot A reaches with the INT and FD models, verified.
#include <gtest/gtest.h>

#include "tandem/dynamics/hybrid_dynamics.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "tandem/planner/ocp.hpp"
#include "tandem/planner/pose_error.hpp"
#include "tandem/planner/shooting_integrator.hpp"
#include "tandem/planner/verification.hpp"
#include "test_problems.hpp"

namespace tandem::planner {
namespace {

OcpSettings shooting(DynamicsModel model) {
  OcpSettings settings;
  settings.transcription = Transcription::kMultipleShooting;
  settings.model = model;
  return settings;
}

TEST(ShootingOcp, BangBangRestToRestIsExact) {
  const auto robot = test::slider(2.0);
  for (const double d : {0.5, 2.0}) {
    dynamics::SE3 goal;
    goal.p = {d, 0.0, 0.0};
    OcpSettings settings = shooting(DynamicsModel::kIntegrator);
    settings.cost = Cost::kTime;
    settings.intervals = 10;
    const OcpSolution s = solve_ocp(
        {{{&robot, Eigen::VectorXd::Zero(1), {{robot.tcp_frames[0], goal, false}}}}, {}}, settings);
    ASSERT_EQ(s.status, OcpStatus::kSolved) << s.message;
    // An even N puts the switch on a node: piecewise-constant controls hold bang-bang exactly,
    // at any N (trapezoidal collocation needs N = 200 for 1e-4).
    EXPECT_NEAR(s.t_opt, 2.0 * std::sqrt(d / 2.0), 1e-3) << "d = " << d;
    EXPECT_NEAR(s.q[0](settings.intervals, 0), d, 1e-6);
    EXPECT_NEAR(s.qdd[0](0, 0), 2.0, 1e-3);
    EXPECT_NEAR(s.qdd[0](settings.intervals - 1, 0), -2.0, 1e-3);
  }
}

struct Reach {
  description::RobotDescription robot = test::robot("robot_a");
  int tcp = robot.tcp_frames[0];
  dynamics::SE3 goal = test::reach_from_home(robot, Eigen::Vector3d(0.3, -0.2, -0.1), 0.3);
  OcpProblem problem() const { return {{{&robot, *robot.home, {{tcp, goal}}}}, {}}; }
};

// What every SA solution of a reach must satisfy at its nodes: the start, rest at the end, the
// target, continuity under a tight reference integration of the controls, and the bounds.
void expect_feasible_nodes(const Reach& reach, const OcpSolution& s, const OcpSettings& settings,
                           const Eigen::MatrixXd& controls) {
  const auto& model = *reach.robot.model;
  const int K = settings.intervals, nv = model.nv();
  EXPECT_LT((s.q[0].row(0).transpose() - *reach.robot.home).norm(), 1e-12);
  EXPECT_LT(s.qd[0].row(K).norm(), 1e-12);
  dynamics::Workspace ws(model);
  dynamics::forward_kinematics(model, ws, s.q[0].row(K).transpose());
  PoseError e;
  pose_error(model, ws, reach.tcp, reach.goal, e);
  EXPECT_LT(e.value.head<6>().norm(), 1e-6);
  ShootingSettings tight;
  tight.rtol = 1e-11;
  tight.atol = 1e-13;
  ShootingIntegrator reference =
      settings.model == DynamicsModel::kForwardDynamics
          ? ShootingIntegrator(reach.robot.model,
                               dynamics::HybridSplit(model, reach.robot.platform_joints), tight)
          : ShootingIntegrator(nv, tight);
  double worst = 0.0;
  for (int k = 0; k < K; ++k) {
    Eigen::VectorXd x0(2 * nv), x1(2 * nv);
    x0 << s.q[0].row(k).transpose(), s.qd[0].row(k).transpose();
    x1 << s.q[0].row(k + 1).transpose(), s.qd[0].row(k + 1).transpose();
    ASSERT_EQ(reference.integrate(x0, controls.row(k).transpose(), s.times[k + 1] - s.times[k]),
              ShootingStatus::kSuccess);
    worst = std::max(worst, (reference.x() - x1).lpNorm<Eigen::Infinity>());
  }
  EXPECT_LT(worst, 1e-5);  // Ipopt's tol 1e-6 and CVODES' rtol 1e-8
  for (int k = 0; k <= K; ++k)
    for (int j = 0; j < nv; ++j) {
      const auto& joint = model.joint(j);
      EXPECT_GE(s.q[0](k, j), joint.lower - 1e-6);
      EXPECT_LE(s.q[0](k, j), joint.upper + 1e-6);
      EXPECT_LE(std::abs(s.qd[0](k, j)), joint.velocity_limit + 1e-6);
    }
}

TEST(ShootingOcp, RobotAReachWithInt) {
  const Reach reach;
  const OcpSettings settings = shooting(DynamicsModel::kIntegrator);
  const OcpProblem problem = reach.problem();
  const OcpSolution s = solve_ocp(problem, settings);
  ASSERT_EQ(s.status, OcpStatus::kSolved) << s.message;
  EXPECT_GT(s.t_opt, 0.1);
  expect_feasible_nodes(reach, s, settings, s.qdd[0]);
  // Verification interpolates as trapezoidal collocation does: with the nodes' positions and
  // velocities its cubic Hermite is the exact quadratic of a constant acceleration, so the
  // between-node positions (collisions) are SA's own; velocities and accelerations in between
  // are blends of neighbouring controls, within the bounds when the controls are.
  const Verification v = verify(problem, s);
  EXPECT_LT(v.max_bound_violation, 1e-6) << v.bound_where;
  EXPECT_GT(v.min_collision_distance, -0.01) << v.collision_where;
  EXPECT_LT(v.terminal_position_error, 1e-6);
  EXPECT_LT(v.terminal_orientation_error, 1e-6);
  // The same local optimum as trapezoidal collocation from the same guess, to its O(h^2) error.
  OcpSettings dc;
  const OcpSolution collocation = solve_ocp(problem, dc);
  ASSERT_EQ(collocation.status, OcpStatus::kSolved) << collocation.message;
  EXPECT_NEAR(s.t_opt, collocation.t_opt, 0.05 * collocation.t_opt);
}

TEST(ShootingOcp, RobotAReachWithFd) {
  const Reach reach;
  OcpSettings settings = shooting(DynamicsModel::kForwardDynamics);
  settings.cost = Cost::kTime;
  const OcpProblem problem = reach.problem();
  const OcpSolution s = solve_ocp(problem, settings);
  ASSERT_EQ(s.status, OcpStatus::kSolved) << s.message;
  EXPECT_GT(s.t_opt, 0.1);
  // The controls back from the node accelerations (hybrid_inverse_dynamics inverts them).
  const auto& model = *reach.robot.model;
  const dynamics::HybridSplit split(model, reach.robot.platform_joints);
  dynamics::Workspace ws(model);
  Eigen::MatrixXd controls(settings.intervals, model.nv());
  for (int k = 0; k < settings.intervals; ++k)
    controls.row(k) =
        dynamics::hybrid_inverse_dynamics(model, ws, split, s.q[0].row(k).transpose(),
                                          s.qd[0].row(k).transpose(), s.qdd[0].row(k).transpose())
            .transpose();
  expect_feasible_nodes(reach, s, settings, controls);
  // Torques within the URDF efforts, platform accelerations within the YAML's (FD leaves the
  // arm's accelerations free, so verify's acceleration bound does not apply to them).
  for (int k = 0; k < settings.intervals; ++k)
    for (int j = 0; j < model.nv(); ++j) {
      const double limit =
          split.is_platform(j) ? reach.robot.acceleration_limits[j] : model.joint(j).effort_limit;
      EXPECT_LE(std::abs(controls(k, j)), limit * (1 + 1e-6)) << "joint " << j;
    }
  const Verification v = verify(problem, s);
  EXPECT_GT(v.min_collision_distance, -0.01) << v.collision_where;
  EXPECT_LT(v.terminal_position_error, 1e-6);
  // verify's torque ratio is not checked: FD leaves the platform's efforts free (they come out
  // above the URDF's, e.g. base_x), and the arm's are bounded at the nodes above.
}

TEST(ShootingOcp, TwoRobotsAreRejected) {
  const auto a = test::planar_cart("one"), b = test::planar_cart("two");
  dynamics::SE3 goal;
  goal.p = {1.0, 0.0, 0.0};
  const OcpSolution s =
      solve_ocp({{{&a, Eigen::Vector2d(0.0, 0.0), {{a.tcp_frames[0], goal, false}}},
                  {&b, Eigen::Vector2d(0.0, 1.0), {{b.tcp_frames[0], goal, false}}}},
                 {}},
                shooting(DynamicsModel::kIntegrator));
  EXPECT_EQ(s.status, OcpStatus::kInvalidStart);
  EXPECT_EQ(s.message, "multiple shooting supports one robot");
}

}  // namespace
}  // namespace tandem::planner
