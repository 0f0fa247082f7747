// Plans on the wire: what trajectory_message writes, plan_from_message reads back for every
// robot; the feed-forward torques carry the grasp's share of the workpiece; bad entries are
// refused with the reason.
#include <gtest/gtest.h>

#include "tandem/dynamics/rnea.hpp"
#include "tandem/planner/plan_message.hpp"
#include "tandem/planner/scenario.hpp"

namespace tandem::planner {
namespace {

Scenario panel() {
  return load_scenario(std::string(TANDEM_SOURCE_DIR) + "/config/scenarios/cooperative_panel.yaml");
}

// A plan without solving: every robot at its start for 3 knots, moving joint 0 a little.
OcpSolution still_plan(const OcpProblem& problem) {
  OcpSolution plan;
  plan.times = Eigen::Vector3d(0.0, 0.5, 1.0);
  plan.t_opt = 1.0;
  for (const auto& r : problem.robots) {
    Eigen::MatrixXd q = r.q0.transpose().replicate(3, 1);
    q(1, 0) += 0.01;
    plan.q.push_back(q);
    plan.qd.push_back(Eigen::MatrixXd::Constant(3, r.q0.size(), 0.02));
    plan.qdd.push_back(Eigen::MatrixXd::Constant(3, r.q0.size(), -0.1));
  }
  return plan;
}

TEST(PlanMessage, RoundTripsEveryRobotWithItsLoad) {
  const Scenario s = panel();
  const OcpSolution plan = still_plan(s.problem);
  const tandem::trajectory_t msg = trajectory_message(s.problem, plan, 5, 9, 111, 222);
  EXPECT_EQ(msg.plan_id, 5);
  EXPECT_EQ(msg.goal_id, 9);
  EXPECT_EQ(msg.state_utime, 111);
  EXPECT_EQ(msg.start_utime, 222);
  ASSERT_EQ(msg.num_robots, 2);
  for (size_t r = 0; r < 2; ++r) {
    const auto& model = *s.problem.robots[r].robot->model;
    OcpSolution back;
    ASSERT_EQ(plan_from_message(msg.robots[r], model, back), "");
    EXPECT_EQ(back.times, plan.times);
    EXPECT_EQ(back.q[0], plan.q[r]);
    EXPECT_EQ(back.qd[0], plan.qd[r]);
    EXPECT_EQ(back.qdd[0], plan.qdd[r]);
    // Half the 6 kg panel hangs at each of the two holders.
    const auto& grasp = s.problem.grasps[0];
    std::vector<dynamics::FrameWrench> load;
    for (const auto& h : grasp.holders)
      if (h.robot == static_cast<int>(r)) {
        dynamics::FrameWrench w;
        w.frame = h.frame;
        w.wrench.head<3>() = 3.0 * model.gravity();
        load.push_back(w);
      }
    dynamics::Workspace ws(model);
    const Eigen::VectorXd tau =
        dynamics::rnea(model, ws, plan.q[r].row(1).transpose(), plan.qd[r].row(1).transpose(),
                       plan.qdd[r].row(1).transpose(), load);
    EXPECT_LT(
        (Eigen::Map<const Eigen::VectorXd>(msg.robots[r].tau[1].data(), model.nv()) - tau).norm(),
        1e-9);
  }
}

TEST(PlanMessage, RefusesEntriesThatDoNotFit) {
  const Scenario s = panel();
  const tandem::trajectory_t msg = trajectory_message(s.problem, still_plan(s.problem), 1, 1, 0, 0);
  const auto& a = *s.problem.robots[0].robot->model;
  OcpSolution back;
  EXPECT_NE(plan_from_message(msg.robots[1], a, back).find("15 joints, expected 10"),
            std::string::npos);
  tandem::robot_trajectory_t renamed = msg.robots[0];
  renamed.joint_names[3] = renamed.joint_names[2];
  EXPECT_NE(plan_from_message(renamed, a, back).find("listed twice"), std::string::npos);
  tandem::robot_trajectory_t ragged = msg.robots[0];
  ragged.q[1].pop_back();
  EXPECT_NE(plan_from_message(ragged, a, back).find("do not match num_joints"), std::string::npos);
}

}  // namespace
}  // namespace tandem::planner
