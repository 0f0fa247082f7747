// PlannerDaemon::run, the deployed loop: a receiving thread queues what arrives, in order and
// stamped with its arrival, while the planning thread solves. Every message must be answered.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <lcm/lcm-cpp.hpp>
#include <mutex>
#include <thread>

#include "tandem/messaging/checked_subscriber.hpp"
#include "tandem/planner/daemon.hpp"
#include "tandem/planner/plan_message.hpp"
#include "test_problems.hpp"

namespace tandem::planner {
namespace {

// States that arrive while a goal is solved: a bad one (NaN), then a good one, then one older
// than that. The good one becomes the newest; the bad and the stale one each get a status
// naming the problem (once, the bad one was overwritten unseen and had none).
TEST(DaemonRun, StatesBehindASolveThatAreNotKeptStillGetTheirStatuses) {
  const description::RobotDescription robot = test::robot("robot_a");
  lcm::LCM lcm("memq://");
  PlannerDaemon daemon(lcm, {&robot}, ReplannerSettings{});
  std::mutex mutex;
  std::vector<std::string> statuses;
  int plans = 0;
  // Called on the daemon's receiving thread, which handles this LCM.
  messaging::CheckedSubscriber<tandem::planner_status_t> status(
      lcm, PlannerChannels{}.status,
      [&](const tandem::planner_status_t& m, const std::string&) {
        const std::lock_guard<std::mutex> lock(mutex);
        if (!m.message.empty()) statuses.push_back(m.message);
      },
      [](const std::string& e, const std::string&) { ADD_FAILURE() << e; });
  messaging::CheckedSubscriber<tandem::trajectory_t> trajectory(
      lcm, PlannerChannels{}.trajectory,
      [&](const tandem::trajectory_t&, const std::string&) {
        const std::lock_guard<std::mutex> lock(mutex);
        ++plans;
      },
      [](const std::string& e, const std::string&) { ADD_FAILURE() << e; });
  auto send = [&](const std::string& channel, const auto& msg) {
    const std::vector<std::uint8_t> bytes = messaging::encode_to_vector(msg);
    lcm.publish(channel, bytes.data(), static_cast<unsigned>(bytes.size()));
  };
  auto seen = [&](const std::string& fragment) {
    const std::lock_guard<std::mutex> lock(mutex);
    for (const std::string& s : statuses)
      if (s.find(fragment) != std::string::npos) return true;
    return false;
  };

  std::atomic<bool> stop{false};
  std::thread loop([&] { daemon.run(stop); });
  send(PlannerChannels{}.state, test::home_state(robot, 1'000'000));
  const OcpProblem problem{
      {{&robot,
        *robot.home,
        {{robot.tcp_frames[0],
          test::reach_from_home(robot, Eigen::Vector3d(0.3, -0.2, -0.1), 0.0)}}}},
      {}};
  send(PlannerChannels{}.goal, goal_message(problem, 1, 1'000'000));
  // The cold solve takes tens of milliseconds: these arrive while it runs (and if the machine
  // is fast enough to have finished, they must be answered all the same).
  std::this_thread::sleep_for(std::chrono::milliseconds(10));
  tandem::robot_state_t bad = test::home_state(robot, 1'010'000);
  bad.q[3] = std::nan("");
  send(PlannerChannels{}.state, bad);
  send(PlannerChannels{}.state, test::home_state(robot, 1'030'000));
  send(PlannerChannels{}.state, test::home_state(robot, 1'020'000));
  const std::string nan = "joint '" + robot.model->joint(3).name + "' not finite";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline &&
         !(seen(nan) && seen("stale: utime 1020000")))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  stop = true;
  loop.join();
  EXPECT_TRUE(seen(nan));
  EXPECT_TRUE(seen("stale: utime 1020000 is before the last state's 1030000"));
  EXPECT_EQ(plans, 1);
}

}  // namespace
}  // namespace tandem::planner
