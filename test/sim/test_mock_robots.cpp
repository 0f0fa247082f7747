// The scenario's robots over LCM (memq): a plan sent as trajectory_t is tracked to its target,
// states leave at the configured rate on the simulated clock, identical with the same seed, and
// every unusable message is refused with a reason while the robots keep holding.
#include <gtest/gtest.h>

#include <algorithm>

#include "tandem/dynamics/kinematics.hpp"
#include "tandem/messaging/checked.hpp"
#include "tandem/planner/plan_message.hpp"
#include "tandem/sim/mock_robots.hpp"

namespace tandem::sim {
namespace {

planner::Scenario scenario(const std::string& name) {
  return planner::load_scenario(std::string(TANDEM_SOURCE_DIR) + "/config/scenarios/" + name +
                                ".yaml");
}

// The plan of every robot of `s` as the planner sends it, the joints of each in reverse order
// (the simulator matches them by name).
tandem::trajectory_t message(const planner::Scenario& s, const planner::OcpSolution& plan,
                             int64_t start_utime) {
  tandem::trajectory_t msg = planner::trajectory_message(s.problem, plan, 7, 1, 0, start_utime);
  for (auto& r : msg.robots) {
    std::reverse(r.joint_names.begin(), r.joint_names.end());
    for (auto* rows : {&r.q, &r.qd, &r.qdd, &r.tau})
      for (auto& row : *rows) std::reverse(row.begin(), row.end());
  }
  return msg;
}

void publish(lcm::LCM& lcm, const tandem::trajectory_t& msg) {
  const std::vector<std::uint8_t> bytes = messaging::encode_to_vector(msg);
  lcm.publish("TANDEM_TRAJECTORY", bytes.data(), static_cast<unsigned>(bytes.size()));
}

// Every robot_state_t published on `lcm`.
struct StateLog {
  explicit StateLog(lcm::LCM& lcm)
      : subscriber(
            lcm, "TANDEM_ROBOT_STATE",
            [this](const tandem::robot_state_t& m, const std::string&) { states.push_back(m); },
            [this](const std::string& e, const std::string&) { errors.push_back(e); }) {}
  std::vector<tandem::robot_state_t> states;
  std::vector<std::string> errors;
  messaging::CheckedSubscriber<tandem::robot_state_t> subscriber;
};

TEST(MockRobots, TrackAPlanSentOverLcmToItsTarget) {
  const planner::Scenario s = scenario("robot_a_point_to_point");
  const planner::OcpSolution plan = planner::solve_ocp(s.problem, s.settings);
  ASSERT_EQ(plan.status, planner::OcpStatus::kSolved) << plan.message;
  lcm::LCM lcm("memq://");
  StateLog log(lcm);
  MockRobotsSettings settings;
  settings.start_utime = 1'000'000;
  MockRobots robots(lcm, s, settings);
  publish(lcm, message(s, plan, 1'100'000));  // starts 0.1 s into the simulation
  while (robots.time() < plan.t_opt + 0.6) ASSERT_TRUE(robots.step());
  while (lcm.handleTimeout(0) > 0) {
  }
  EXPECT_EQ(robots.plans_received(), 1);
  EXPECT_TRUE(robots.errors().empty()) << robots.errors().front();
  ASSERT_FALSE(log.states.empty());
  // 200 Hz on the simulated clock, utime from start_utime.
  EXPECT_NEAR(static_cast<double>(log.states.size()), 200.0 * robots.time(), 2.0);
  EXPECT_EQ(log.states[1].utime - log.states[0].utime, 5000);
  EXPECT_EQ(log.states[0].utime, 1'000'000 + 5000);
  const auto& model = *s.problem.robots[0].robot->model;
  const auto& target = s.problem.robots[0].targets[0];
  dynamics::Workspace ws(model);
  const tandem::robot_state_t& last = log.states.back();
  ASSERT_EQ(last.num_joints, model.nv());
  dynamics::forward_kinematics(model, ws,
                               Eigen::Map<const Eigen::VectorXd>(last.q.data(), model.nv()));
  EXPECT_LT((dynamics::frame_placement(model, ws, target.frame).p - target.pose.p).norm(), 1e-3);
}

TEST(MockRobots, RefuseBadPlansWithAReasonAndKeepHolding) {
  const planner::Scenario s = scenario("robot_a_point_to_point");
  const planner::OcpSolution plan = planner::solve_ocp(s.problem, s.settings);
  ASSERT_EQ(plan.status, planner::OcpStatus::kSolved);
  lcm::LCM lcm("memq://");
  MockRobots robots(lcm, s, {});
  tandem::trajectory_t unknown = message(s, plan, 0);
  unknown.robots[0].robot_id = "robot_z";
  publish(lcm, unknown);
  tandem::trajectory_t renamed = message(s, plan, 0);
  renamed.robots[0].joint_names[0] = "knee";
  publish(lcm, renamed);
  tandem::trajectory_t nan = message(s, plan, 0);
  nan.robots[0].q[3][2] = std::nan("");
  publish(lcm, nan);
  const std::uint8_t garbage[] = {1, 2, 3};
  lcm.publish("TANDEM_TRAJECTORY", garbage, 3);
  for (int i = 0; i < 300; ++i) ASSERT_TRUE(robots.step());
  EXPECT_EQ(robots.plans_received(), 0);
  ASSERT_EQ(robots.errors().size(), 4u);
  EXPECT_NE(robots.errors()[0].find("no robot 'robot_z'"), std::string::npos) << robots.errors()[0];
  EXPECT_NE(robots.errors()[1].find("joint 'knee' is unknown"), std::string::npos)
      << robots.errors()[1];
  EXPECT_NE(robots.errors()[2].find("non-finite"), std::string::npos) << robots.errors()[2];
  EXPECT_NE(robots.errors()[3].find("TANDEM_TRAJECTORY"), std::string::npos) << robots.errors()[3];
  EXPECT_LT((robots.robot(0).q() - s.problem.robots[0].q0).norm(), 1e-6);
}

// Noise, drops and latency on the way out; the same seed gives the same stream.
TEST(MockRobots, FaultsAreSeededAndDeterministic) {
  const planner::Scenario s = scenario("two_robots_meet");
  auto run = [&](unsigned seed) {
    lcm::LCM lcm("memq://");
    StateLog log(lcm);
    MockRobotsSettings settings;
    settings.seed = seed;
    settings.position_noise = 1e-3;
    settings.drop_probability = 0.5;
    settings.latency = 0.05;
    MockRobots robots(lcm, s, settings);
    for (int i = 0; i < 1000; ++i) robots.step();
    while (lcm.handleTimeout(0) > 0) {
    }
    return log.states;
  };
  const auto a = run(3), b = run(3), c = run(4);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].utime, b[i].utime);
    EXPECT_EQ(a[i].q, b[i].q);
  }
  EXPECT_NE(a.front().q, c.front().q);
  // 2 robots x 200 Hz x 1 s, half dropped, the last 50 ms still on their way.
  EXPECT_GT(a.size(), 150u);
  EXPECT_LT(a.size(), 230u);
  EXPECT_GE(a.front().utime, 0);
}

}  // namespace
}  // namespace tandem::sim
