// The planner daemon fed the recorded logs of test/logs (made by tools/record-test-logs) over
// memq://, message by message as lcm-logplayer would send them, each received at its log time
// (the daemon's clock: the replay is deterministic): what it publishes is checked against what
// each log's JSON listing says must happen.
#include <gtest/gtest.h>

#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <set>
#include <sstream>

#include "tandem/messaging/checked_subscriber.hpp"
#include "tandem/planner/daemon.hpp"
#include "tandem/planner/plan_message.hpp"

namespace tandem::planner {
namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// The "status_names" of each event of a log's JSON listing, by event index (a small reader for
// the fixed layout record-test-logs writes: one event object per line).
std::map<int, std::vector<std::string>> expected_names(const std::string& json) {
  std::map<int, std::vector<std::string>> names;
  std::ifstream in(json);
  std::string line;
  while (std::getline(in, line)) {
    const auto at = line.find("\"status_names\"");
    const auto index = line.find("\"index\"");
    if (at == std::string::npos || index == std::string::npos) continue;
    const int i = std::stoi(line.substr(line.find(':', index) + 1));
    const auto open = line.find('[', at), close = line.find(']', at);
    std::string list = line.substr(open + 1, close - open - 1);
    std::stringstream ss(list);
    std::string item;
    while (std::getline(ss, item, ',')) {
      const auto a = item.find('"'), b = item.rfind('"');
      names[i].push_back(item.substr(a + 1, b - a - 1));
    }
  }
  return names;
}

struct Outputs {
  std::vector<tandem::trajectory_t> plans;
  std::vector<tandem::planner_status_t> statuses;
};

struct Replay {
  Outputs out;
  std::map<int, std::vector<std::string>> unexplained;  ///< expected names not in a status
  std::set<int64_t> state_utimes;
};

Replay replay(const std::string& name, const std::vector<std::string>& robots,
              const ReplannerSettings& settings = {}) {
  const std::string dir = std::string(TANDEM_SOURCE_DIR) + "/test/logs/";
  std::vector<std::unique_ptr<description::RobotDescription>> owned;
  std::vector<const description::RobotDescription*> descriptions;
  for (const auto& r : robots) {
    owned.push_back(
        std::make_unique<description::RobotDescription>(description::load_robot_description(
            std::string(TANDEM_SOURCE_DIR) + "/config/robots/" + r + ".yaml")));
    descriptions.push_back(owned.back().get());
  }
  lcm::LCM lcm("memq://");
  PlannerDaemon daemon(lcm, descriptions, settings);
  int64_t log_time = 0;
  daemon.set_clock([&] { return log_time; });
  Replay r;
  messaging::CheckedSubscriber<tandem::trajectory_t> plans(
      lcm, "TANDEM_TRAJECTORY",
      [&](const tandem::trajectory_t& m, const std::string&) { r.out.plans.push_back(m); },
      [](const std::string& e, const std::string&) { ADD_FAILURE() << e; });
  messaging::CheckedSubscriber<tandem::planner_status_t> statuses(
      lcm, "TANDEM_PLANNER_STATUS",
      [&](const tandem::planner_status_t& m, const std::string&) { r.out.statuses.push_back(m); },
      [](const std::string& e, const std::string&) { ADD_FAILURE() << e; });
  messaging::CheckedSubscriber<tandem::robot_state_t> states(
      lcm, "TANDEM_ROBOT_STATE",
      [&](const tandem::robot_state_t& m, const std::string&) { r.state_utimes.insert(m.utime); },
      [](const std::string&, const std::string&) {});
  const auto names = expected_names(dir + name + ".json");
  lcm::LogFile log(dir + name + ".lcm", "r");
  EXPECT_TRUE(log.good()) << name;
  int index = 0;
  for (const lcm::LogEvent* e = log.readNextEvent(); e; e = log.readNextEvent(), ++index) {
    const size_t before = r.out.statuses.size();
    log_time = e->timestamp;
    lcm.publish(e->channel, e->data, static_cast<unsigned>(e->datalen));
    daemon.spin_once(0);
    // What the daemon published in its update, after it had drained its queue.
    while (lcm.handleTimeout(0) > 0) {
    }
    const auto expected = names.find(index);
    if (expected == names.end()) continue;
    for (const auto& word : expected->second) {
      bool found = false;
      for (size_t s = before; s < r.out.statuses.size(); ++s)
        found |= lower(r.out.statuses[s].message).find(lower(word)) != std::string::npos;
      if (!found) r.unexplained[index].push_back(word);
    }
  }
  return r;
}

// Every plan: ids increasing, stamped with the utime of a state it started from, within the
// limits at its knots.
void expect_consistent_plans(const Replay& r, const std::vector<std::string>& robots) {
  int64_t last = 0;
  for (const auto& p : r.out.plans) {
    EXPECT_GT(p.plan_id, last);
    last = p.plan_id;
    // A plan starts after its state: a goal's when it can arrive (its solve time later), a
    // re-solve's at a knot of the plan in force after its deadline.
    EXPECT_GE(p.start_utime, p.state_utime);
    EXPECT_LE(p.start_utime - p.state_utime, 5'100'000);
    EXPECT_TRUE(r.state_utimes.count(p.state_utime)) << p.state_utime;
    EXPECT_EQ(p.num_robots, static_cast<int>(robots.size()));
    for (const auto& entry : p.robots) {
      const auto robot = description::load_robot_description(
          std::string(TANDEM_SOURCE_DIR) + "/config/robots/" + entry.robot_id + ".yaml");
      OcpSolution plan;
      ASSERT_EQ(plan_from_message(entry, *robot.model, plan), "");
      for (Eigen::Index k = 0; k < plan.q[0].rows(); ++k)
        for (int j = 0; j < robot.model->nv(); ++j) {
          const auto& joint = robot.model->joint(j);
          EXPECT_LE(plan.q[0](k, j), joint.upper + 1e-6);
          EXPECT_GE(plan.q[0](k, j), joint.lower - 1e-6);
          EXPECT_LE(std::abs(plan.qd[0](k, j)), joint.velocity_limit + 1e-6);
          EXPECT_LE(std::abs(plan.qdd[0](k, j)), robot.acceleration_limits[j] + 1e-6);
        }
    }
  }
}

TEST(DaemonLogs, AGoalForRobotA) {
  const Replay r = replay("goal_robot_a", {"robot_a"});
  ASSERT_FALSE(r.out.plans.empty());
  EXPECT_EQ(r.out.plans.front().goal_id, 1);
  expect_consistent_plans(r, {"robot_a"});
  EXPECT_TRUE(r.unexplained.empty());
}

TEST(DaemonLogs, APreemptingGoalAndACancel) {
  const Replay r = replay("preempt", {"robot_a"});
  std::set<int64_t> goals;
  for (const auto& p : r.out.plans) goals.insert(p.goal_id);
  EXPECT_TRUE(goals.count(1) && goals.count(2)) << "plans for both goals";
  expect_consistent_plans(r, {"robot_a"});
  bool cancelled = false;
  for (const auto& s : r.out.statuses)
    cancelled |= s.goal_id == 2 && s.message.find("cancelled") != std::string::npos;
  EXPECT_TRUE(cancelled);
  EXPECT_EQ(r.out.statuses.back().state, int8_t{tandem::planner_status_t::IDLE});
}

TEST(DaemonLogs, DroppedStates) {
  const Replay r = replay("dropped_states", {"robot_a"});
  ASSERT_FALSE(r.out.plans.empty());
  expect_consistent_plans(r, {"robot_a"});
}

TEST(DaemonLogs, EveryMalformedMessageGetsAStatusNamingIt) {
  const Replay r = replay("malformed", {"robot_a"});
  for (const auto& [index, words] : r.unexplained)
    for (const auto& w : words)
      ADD_FAILURE() << "event " << index << ": no status names '" << w << "'";
  ASSERT_FALSE(r.out.plans.empty());
  expect_consistent_plans(r, {"robot_a"});
}

TEST(DaemonLogs, TheCooperativePlanFitsOneDatagram) {
  const Replay r = replay("cooperative_panel", {"robot_a", "robot_b"});
  ASSERT_FALSE(r.out.plans.empty());
  expect_consistent_plans(r, {"robot_a", "robot_b"});
  for (const auto& p : r.out.plans) EXPECT_LT(messaging::encode_to_vector(p).size(), 65000u);
}

// A goal the solver cannot finish (here: no time for it) fails with a status saying why, and no
// plan is published.
TEST(DaemonLogs, ASolverFailureIsReportedAndPublishesNothing) {
  ReplannerSettings settings;
  settings.cold_time_limit = 1e-6;
  const Replay r = replay("goal_robot_a", {"robot_a"}, settings);
  EXPECT_TRUE(r.out.plans.empty());
  bool failed = false;
  for (const auto& s : r.out.statuses)
    failed |= s.state == tandem::planner_status_t::FAILED &&
              s.message.find("out of time") != std::string::npos && s.goal_id == 1;
  EXPECT_TRUE(failed);
}

}  // namespace
}  // namespace tandem::planner
