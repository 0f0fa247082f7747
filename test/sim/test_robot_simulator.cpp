// The mock robot: it holds still under gravity, tracks a plan of the planner to its target,
// never applies more than the effort limits, sags under a payload its controller does not know,
// refuses bad plans, takes plans over at their starts, and steps without allocating.
#include <gtest/gtest.h>

#include "allocation_probe.hpp"
#include "tandem/dynamics/error.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "tandem/planner/ocp.hpp"
#include "tandem/planner/verification.hpp"
#include "tandem/sim/robot_simulator.hpp"
#include "test_problems.hpp"

namespace tandem::sim {
namespace {

using planner::test::robot;

TEST(RobotSimulator, HoldsItsStartUnderGravity) {
  const auto a = robot("robot_a");
  RobotSimulator sim(a, *a.home);
  for (int i = 0; i < 1000; ++i) ASSERT_TRUE(sim.step()) << sim.message();
  EXPECT_NEAR(sim.time(), 1.0, 1e-9);
  EXPECT_LT((sim.q() - *a.home).norm(), 1e-6);
  EXPECT_LT(sim.qd().norm(), 1e-5);
  // Gravity is carried: the lift and the shoulder need effort.
  EXPECT_GT(std::abs(sim.tau()[a.model->joint_id("lift")]), 10.0);
}

TEST(RobotSimulator, TracksAPlanToItsTarget) {
  const auto a = robot("robot_a");
  const dynamics::SE3 goal =
      planner::test::reach_from_home(a, Eigen::Vector3d(0.3, -0.2, -0.1), 0.3);
  const planner::OcpSolution plan =
      planner::solve_ocp({{{&a, *a.home, {{a.tcp_frames[0], goal}}}}, {}});
  ASSERT_EQ(plan.status, planner::OcpStatus::kSolved) << plan.message;
  RobotSimulator sim(a, *a.home);
  ASSERT_EQ(sim.set_trajectory(plan, 0, 0.0), "");
  dynamics::Workspace ws(*a.model);
  double worst_tracking = 0.0;
  Eigen::VectorXd q, qd, qdd;
  while (sim.time() < plan.t_opt + 0.5) {
    ASSERT_TRUE(sim.step()) << sim.message();
    for (int j = 0; j < a.model->nv(); ++j)
      EXPECT_LE(std::abs(sim.tau()[j]), a.model->joint(j).effort_limit + 1e-9);
    if (sim.time() < plan.t_opt) {
      planner::interpolate(plan, 0, sim.time(), q, qd, qdd);
      worst_tracking = std::max(worst_tracking, (sim.q() - q).lpNorm<Eigen::Infinity>());
    }
  }
  dynamics::forward_kinematics(*a.model, ws, sim.q());
  const dynamics::SE3 T = dynamics::frame_placement(*a.model, ws, a.tcp_frames[0]);
  EXPECT_LT((T.p - goal.p).norm(), 1e-3);
  EXPECT_LT(planner::rotation_error(T.R, goal.R).norm(), 1e-2);
  // Computed torque follows the plan's own interpolant closely; the residual comes from
  // holding the torque over each millisecond.
  EXPECT_LT(worst_tracking, 1e-3);
  RecordProperty("worst_tracking_error", std::to_string(worst_tracking));
}

TEST(RobotSimulator, SaturatesAtTheEffortLimits) {
  const auto a = robot("robot_a");
  SimulatorSettings settings;
  settings.kp = 1e6;  // a 1 rad step at this gain asks for far more than the limits
  RobotSimulator sim(a, *a.home, settings);
  planner::OcpSolution step_plan;
  step_plan.times = Eigen::Vector2d(0.0, 1.0);
  step_plan.t_opt = 1.0;
  Eigen::MatrixXd q(2, a.model->nv());
  q.row(0) = a.home->transpose();
  q.row(1) = a.home->transpose();
  q(0, a.model->joint_id("elbow")) += 1.0;
  q(1, a.model->joint_id("elbow")) += 1.0;
  step_plan.q = {q};
  step_plan.qd = {Eigen::MatrixXd::Zero(2, a.model->nv())};
  step_plan.qdd = {Eigen::MatrixXd::Zero(2, a.model->nv())};
  ASSERT_EQ(sim.set_trajectory(step_plan, 0, 0.0), "");
  ASSERT_TRUE(sim.step());
  const int elbow = a.model->joint_id("elbow");
  EXPECT_DOUBLE_EQ(std::abs(sim.tau()[elbow]), a.model->joint(elbow).effort_limit);
}

TEST(RobotSimulator, SagsUnderAPayloadItsControllerDoesNotKnow) {
  const auto a = robot("robot_a");
  SimulatorSettings settings;
  settings.payload_mass = 5.0;
  RobotSimulator loaded(a, *a.home, settings), free(a, *a.home);
  for (int i = 0; i < 2000; ++i) ASSERT_TRUE(loaded.step() && free.step());
  dynamics::Workspace ws(*a.model);
  dynamics::forward_kinematics(*a.model, ws, loaded.q());
  const double z_loaded = dynamics::frame_placement(*a.model, ws, a.tcp_frames[0]).p.z();
  dynamics::forward_kinematics(*a.model, ws, free.q());
  const double z_free = dynamics::frame_placement(*a.model, ws, a.tcp_frames[0]).p.z();
  // PD alone holds the extra weight: a steady error of about m g / kp per joint, downwards.
  EXPECT_LT(z_loaded, z_free - 1e-3);
  EXPECT_GT(z_loaded, z_free - 0.2);
}

TEST(RobotSimulator, RefusesBadPlansAndKeepsTheOldOne) {
  const auto a = robot("robot_a");
  RobotSimulator sim(a, *a.home);
  planner::OcpSolution plan;
  EXPECT_NE(sim.set_trajectory(plan, 0, 0.0).find("no robot 0"), std::string::npos);
  plan.times = Eigen::Vector2d(0.0, 1.0);
  plan.q = {Eigen::MatrixXd::Zero(2, 3)};
  plan.qd = plan.q;
  plan.qdd = plan.q;
  EXPECT_NE(sim.set_trajectory(plan, 0, 0.0).find("sizes do not match"), std::string::npos);
  const int nv = a.model->nv();
  plan.q = {Eigen::MatrixXd::Constant(2, nv, std::nan(""))};
  plan.qd = plan.qdd = {Eigen::MatrixXd::Zero(2, nv)};
  EXPECT_NE(sim.set_trajectory(plan, 0, 0.0).find("non-finite"), std::string::npos);
  plan.q = {Eigen::MatrixXd::Zero(2, nv)};
  plan.times = Eigen::Vector2d(1.0, 1.0);
  EXPECT_NE(sim.set_trajectory(plan, 0, 0.0).find("do not increase"), std::string::npos);
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(sim.step());
  EXPECT_LT((sim.q() - *a.home).norm(), 1e-6);  // still holding home
  Eigen::VectorXd bad = *a.home;
  bad[a.model->joint_id("lift")] = 5.0;
  EXPECT_THROW(RobotSimulator(a, bad), tandem::Error);
}

// A plan holding q for 10 s.
planner::OcpSolution holding(const Eigen::VectorXd& q) {
  planner::OcpSolution plan;
  plan.times = Eigen::Vector2d(0.0, 10.0);
  plan.t_opt = 10.0;
  plan.q = {Eigen::MatrixXd(2, q.size())};
  plan.q[0].row(0) = plan.q[0].row(1) = q.transpose();
  plan.qd = plan.qdd = {Eigen::MatrixXd::Zero(2, q.size())};
  return plan;
}

// Plans take over at their starts, several may be pending, and the newest decides from its start
// on: a re-solve made from a pending plan, starting after it, must not drop it.
TEST(RobotSimulator, PlansTakeOverAtTheirStartsAndTheNewestDecides) {
  const auto a = robot("robot_a");
  RobotSimulator sim(a, *a.home);
  const int lift = a.model->joint_id("lift");
  auto at = [&](double lift_offset) {
    Eigen::VectorXd q = *a.home;
    q[lift] += lift_offset;
    return holding(q);
  };
  auto run_to = [&](double t) {
    while (sim.time() < t - 1e-9) ASSERT_TRUE(sim.step()) << sim.message();
  };
  auto lift_now = [&] { return sim.q()[lift] - (*a.home)[lift]; };
  ASSERT_EQ(sim.set_trajectory(at(0.0), 0, 0.0), "");
  ASSERT_EQ(sim.set_trajectory(at(0.01), 0, 0.5), "");
  ASSERT_EQ(sim.set_trajectory(at(0.02), 0, 1.0), "");  // pending behind the one of 0.5 s
  run_to(0.45);
  EXPECT_NEAR(lift_now(), 0.0, 1e-4);
  run_to(0.95);
  EXPECT_NEAR(lift_now(), 0.01, 1e-3) << "the plan of 0.5 s took over and was not dropped";
  run_to(1.45);
  EXPECT_NEAR(lift_now(), 0.02, 1e-3);
  // Newer plans starting before pending ones replace them.
  ASSERT_EQ(sim.set_trajectory(at(0.03), 0, 2.0), "");
  ASSERT_EQ(sim.set_trajectory(at(0.04), 0, 1.6), "");
  run_to(2.5);
  EXPECT_NEAR(lift_now(), 0.04, 1e-3) << "the plan of 2.0 s was dropped by the newer one of 1.6 s";
}

TEST(RobotSimulator, StepsWithoutAllocating) {
  const auto a = robot("robot_a");
  const dynamics::SE3 goal = planner::test::reach_from_home(a, Eigen::Vector3d(0.2, 0.1, 0.0), 0.0);
  const planner::OcpSolution plan =
      planner::solve_ocp({{{&a, *a.home, {{a.tcp_frames[0], goal}}}}, {}});
  ASSERT_EQ(plan.status, planner::OcpStatus::kSolved);
  SimulatorSettings settings;
  settings.payload_mass = 2.0;
  RobotSimulator sim(a, *a.home, settings);
  ASSERT_EQ(sim.set_trajectory(plan, 0, 0.0), "");
  ASSERT_TRUE(sim.step());  // first call: Eigen's temporaries take their sizes
  const long before = testing::allocation_count();
  for (int i = 0; i < 200; ++i) ASSERT_TRUE(sim.step());
  EXPECT_EQ(testing::allocation_count(), before);
}

}  // namespace
}  // namespace tandem::sim
