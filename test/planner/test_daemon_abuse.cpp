// The planner daemon against hostile and careless input on memq://: oversized fields, forged and
// jumping clocks, refused states, floods, goals and maps that ask for unbounded work, signed
// goals. Every case ends with the daemon alive and planning; none publishes a plan from a state
// it refused. spin_once with a test clock where the time model is checked (deterministic), run()
// where threads are (the flood, maps built on the worker, the stop flag).
#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <functional>
#include <lcm/lcm-cpp.hpp>
#include <limits>
#include <mutex>
#include <random>
#include <set>
#include <thread>

#include "expect_error.hpp"
#include "tandem/messaging/auth.hpp"
#include "tandem/messaging/checked_subscriber.hpp"
#include "tandem/planner/daemon.hpp"
#include "tandem/planner/plan_message.hpp"
#include "tandem/planner/verification.hpp"
#include "test_problems.hpp"

namespace tandem::planner {
namespace {

using Status = tandem::planner_status_t;
using Clock = std::chrono::steady_clock;

long resident_kb() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

// A goal for robot A: its TCP 0.3 m forward, 0.2 m to the side, 0.1 m down from home.
tandem::goal_t reach_goal(const description::RobotDescription& robot, int64_t goal_id,
                          int waypoints = 1) {
  OcpProblem problem{{{&robot, *robot.home, {}}}, {}};
  for (int w = 0; w < waypoints; ++w) {
    const double s = w % 2 == 0 ? 1.0 : 0.5;
    problem.robots[0].targets.push_back(
        {robot.tcp_frames[0],
         test::reach_from_home(robot, Eigen::Vector3d(0.3 * s, -0.2 * s, -0.1), 0.0), true, w});
  }
  return goal_message(problem, goal_id, 1);
}

// A daemon on memq:// driven by spin_once, whose clock (us) the test sets; what it publishes.
struct Bus {
  description::RobotDescription robot = test::robot("robot_a");
  lcm::LCM lcm{"memq://"};
  int64_t clock = 7'000'000'000;  ///< us, the planner's clock
  std::unique_ptr<PlannerDaemon> daemon;
  std::vector<Status> statuses;
  std::vector<tandem::trajectory_t> plans;
  std::set<int64_t> genuine;  ///< utimes of the states that are the robot's
  messaging::CheckedSubscriber<Status> status_sub{
      lcm, PlannerChannels{}.status,
      [this](const Status& m, const std::string&) { statuses.push_back(m); },
      [](const std::string& e, const std::string&) { ADD_FAILURE() << e; }};
  messaging::CheckedSubscriber<tandem::trajectory_t> plan_sub{
      lcm, PlannerChannels{}.trajectory,
      [this](const tandem::trajectory_t& m, const std::string&) { plans.push_back(m); },
      [](const std::string& e, const std::string&) { ADD_FAILURE() << e; }};

  explicit Bus(ReplannerSettings settings = {}, bool with_clock = true, AuthSettings auth = {}) {
    daemon = std::make_unique<PlannerDaemon>(
        lcm, std::vector<const description::RobotDescription*>{&robot}, settings, PlannerChannels{},
        std::move(auth));
    if (with_clock) daemon->set_clock([this] { return clock; });
  }
  void send_bytes(const std::string& channel, const std::vector<std::uint8_t>& bytes) {
    lcm.publish(channel, bytes.data(), static_cast<unsigned>(bytes.size()));
    daemon->spin_once(0);
    while (lcm.handleTimeout(0) > 0) {
    }
  }
  template <typename T>
  void send(const std::string& channel, const T& msg, int max_bytes = messaging::kMaxMessageBytes) {
    send_bytes(channel, messaging::encode_to_vector(msg, max_bytes));
  }
  // Robot A at home at robot time `utime`, received now.
  void state(int64_t utime, bool mark_genuine = true) {
    if (mark_genuine) genuine.insert(utime);
    send(PlannerChannels{}.state, test::home_state(robot, utime));
  }
  // The robot's states every 5 ms of both clocks from robot time `from` on, `n` of them.
  int64_t states(int64_t from, int n) {
    for (int i = 0; i < n; ++i) {
      state(from + 5000 * i);
      clock += 5000;
    }
    return from + 5000 * n;
  }
  bool said(const std::string& fragment, size_t from = 0) const {
    for (size_t i = from; i < statuses.size(); ++i)
      if (statuses[i].message.find(fragment) != std::string::npos) return true;
    return false;
  }
  std::string all(size_t from = 0) const {
    std::string out;
    for (size_t i = from; i < statuses.size(); ++i)
      if (!statuses[i].message.empty()) out += statuses[i].message + "\n";
    return out.substr(0, 20000);
  }
  void expect_plans_from_genuine_states() const {
    for (const auto& p : plans)
      EXPECT_TRUE(genuine.count(p.state_utime))
          << "plan " << p.plan_id << " from utime " << p.state_utime;
  }
};

// A daemon in run() on memq://, its threads started at construction and stopped by finish()
// (or the destructor); what it publishes, under a lock (its receiving thread delivers it). The
// robots' clock is 5 s plus the wall time since the start.
struct Running {
  description::RobotDescription robot = test::robot("robot_a");
  lcm::LCM lcm{"memq://"};
  PlannerDaemon daemon;
  std::mutex mutex;
  std::vector<Status> statuses;
  std::vector<tandem::trajectory_t> plans;
  messaging::CheckedSubscriber<Status> status_sub{lcm, PlannerChannels{}.status,
                                                  [this](const Status& m, const std::string&) {
                                                    const std::lock_guard<std::mutex> lock(mutex);
                                                    statuses.push_back(m);
                                                  },
                                                  [](const std::string&, const std::string&) {}};
  messaging::CheckedSubscriber<tandem::trajectory_t> plan_sub{
      lcm, PlannerChannels{}.trajectory,
      [this](const tandem::trajectory_t& m, const std::string&) {
        const std::lock_guard<std::mutex> lock(mutex);
        plans.push_back(m);
      },
      [](const std::string&, const std::string&) {}};
  std::atomic<bool> stop{false};
  const Clock::time_point t0 = Clock::now();
  std::thread loop;

  explicit Running(const ReplannerSettings& settings = {})
      : daemon(lcm, {&robot}, settings), loop([this] { daemon.run(stop); }) {}
  ~Running() { finish(); }
  void finish() {
    if (!loop.joinable()) return;
    stop = true;
    loop.join();
    while (lcm.handleTimeout(0) > 0) {  // what it published last
    }
  }
  void publish(const std::string& channel, const std::vector<std::uint8_t>& bytes) {
    lcm.publish(channel, bytes.data(), static_cast<unsigned>(bytes.size()));
  }
  template <typename T>
  void send(const std::string& channel, const T& msg) {
    publish(channel, messaging::encode_to_vector(msg));
  }
  double elapsed() const { return std::chrono::duration<double>(Clock::now() - t0).count(); }
  int64_t utime_now() const { return 5'000'000 + std::llround(elapsed() * 1e6); }
  size_t plan_count() {
    const std::lock_guard<std::mutex> lock(mutex);
    return plans.size();
  }
  bool said(const std::string& fragment) {
    const std::lock_guard<std::mutex> lock(mutex);
    for (const auto& m : statuses)
      if (m.message.find(fragment) != std::string::npos) return true;
    return false;
  }
  /// Statuses whose message begins with `prefix`.
  size_t count(const std::string& prefix) {
    const std::lock_guard<std::mutex> lock(mutex);
    size_t n = 0;
    for (const auto& m : statuses) n += m.message.rfind(prefix, 0) == 0;
    return n;
  }
};

// ---- oversized fields ----

// Every string field of every input message oversized: 1 MiB (refused by the string limit,
// naming the field), ~16 MiB (by the message size limit) and, with the limits lifted, ~16 MiB
// quoted by the replanner's statuses as a bounded prefix. Either way every status is small, and
// the daemon plans a good goal afterwards (a refusal quoting the whole field used to exceed the
// encoder's limit and end the process).
TEST(DaemonAbuse, OversizedStringFieldsGetBoundedStatusesAndTheDaemonPlansOn) {
  struct Case {
    std::size_t bytes;
    bool lifted;
    std::string refusal;
  };
  for (const Case& c : {Case{1u << 20, false, "is a string of 1048576 bytes, more than the limit"},
                        Case{(16u << 20) - (64u << 10), false, "exceeds the limit of 4194304"},
                        Case{(16u << 20) - (64u << 10), true, "...' (16711680 bytes)"}}) {
    const bool lifted = c.lifted;
    const std::string huge(c.bytes, 'x');
    SCOPED_TRACE(std::to_string(c.bytes) + (lifted ? " bytes, limits lifted" : " bytes"));
    ReplannerSettings settings;
    if (lifted) {
      settings.limits.max_string_bytes = 32 << 20;
      settings.limits.max_message_bytes = 32 << 20;
    }
    Bus bus(settings);
    int64_t t = bus.states(1'000'000, 4);
    std::vector<std::pair<std::string, std::function<void()>>> cases;
    cases.emplace_back("robot_state_t.robot_id", [&] {
      tandem::robot_state_t s = test::home_state(bus.robot, t);
      s.robot_id = huge;
      bus.send(PlannerChannels{}.state, s);
    });
    cases.emplace_back("robot_state_t.joint_names", [&] {
      tandem::robot_state_t s = test::home_state(bus.robot, t);
      s.joint_names[2] = huge;
      bus.send(PlannerChannels{}.state, s);
    });
    cases.emplace_back("goal_t robot_id", [&] {
      tandem::goal_t g = reach_goal(bus.robot, 11);
      g.robots[0].robot_id = huge;
      bus.send(PlannerChannels{}.goal, g);
    });
    cases.emplace_back("goal_t pose frame", [&] {
      tandem::goal_t g = reach_goal(bus.robot, 12);
      g.robots[0].waypoints[0].poses[0].frame = huge;
      bus.send(PlannerChannels{}.goal, g);
    });
    for (const bool id : {true, false})
      cases.emplace_back(id ? "grasp_t robot_ids" : "grasp_t tcp_frames", [&, id] {
        tandem::goal_t g = reach_goal(bus.robot, 13);
        tandem::grasp_t grasp{};
        grasp.num_holders = 2;
        grasp.robot_ids = {"robot_a", id ? huge : "robot_a"};
        grasp.tcp_frames = {bus.robot.model->frame(bus.robot.tcp_frames[0]).name,
                            id ? "tool0_a" : huge};
        g.grasps.push_back(grasp);
        g.num_grasps = 1;
        bus.send(PlannerChannels{}.goal, g);
      });
    for (const bool frame : {true, false})
      cases.emplace_back(frame ? "octomap_t.frame" : "octomap_t.id", [&, frame] {
        octomap::OcTree tree(0.05);
        tree.updateNode(octomap::point3d(3.0f, 3.0f, 1.0f), true);
        tandem::octomap_t m = octomap_message(tree, true, t);
        (frame ? m.frame : m.id) = huge;
        bus.send(PlannerChannels{}.octomap, m);
      });
    for (const auto& [what, send] : cases) {
      SCOPED_TRACE(what);
      const size_t before = bus.statuses.size();
      send();
      t = bus.states(t, 2);
      bool refused = false;
      for (size_t i = before; i < bus.statuses.size(); ++i) {
        EXPECT_LT(bus.statuses[i].message.size(), 5000u);
        refused |= bus.statuses[i].message.find(c.refusal) != std::string::npos;
      }
      EXPECT_TRUE(refused) << bus.all(before);
    }
    bus.send(PlannerChannels{}.goal, reach_goal(bus.robot, 20));
    EXPECT_EQ(bus.plans.size(), 1u) << bus.all();
    bus.expect_plans_from_genuine_states();
  }
}

// ---- forged and jumping clocks ----

// One forged state ahead of the robot's clock (seconds, an hour, INT64_MAX, and behind: a
// negative utime) is refused; the genuine states after it are taken, and the goal that follows is
// planned from them. With a clock (receipts) and without (the robots' clock alone).
TEST(DaemonAbuse, AForgedStateDoesNotLockOutGenuineOnes) {
  const std::vector<int64_t> forged = {3'000'000, 3'600'000'000,
                                       std::numeric_limits<int64_t>::max(), -1,
                                       std::numeric_limits<int64_t>::min()};
  for (const bool with_clock : {true, false})
    for (const int64_t ahead : forged) {
      SCOPED_TRACE(std::string(with_clock ? "clock" : "no clock") + ", forged " +
                   std::to_string(ahead));
      Bus bus({}, with_clock);
      int64_t t = bus.states(1'000'000, 10);
      tandem::robot_state_t f = test::home_state(bus.robot, 0);
      f.utime =
          ahead < 0 ? ahead : (ahead > std::numeric_limits<int64_t>::max() - t ? ahead : t + ahead);
      f.q[0] += 0.01;  // where the robot is not
      const size_t before = bus.statuses.size();
      bus.send(PlannerChannels{}.state, f);
      EXPECT_TRUE(bus.said("from the future", before) || bus.said("outside [0, 2^53)", before))
          << bus.all(before);
      t = bus.states(t, 10);
      const size_t after = bus.statuses.size();
      bus.send(PlannerChannels{}.goal, reach_goal(bus.robot, 3));
      ASSERT_GE(bus.plans.size(), 1u) << bus.all();
      EXPECT_FALSE(bus.said("stale", after)) << bus.all(after);
      bus.expect_plans_from_genuine_states();
    }
}

// The same over run(), the daemon's threads and the steady clock: states at 200 Hz from a thread,
// forged ones (an hour ahead, INT64_MAX) among them, then a goal.
TEST(DaemonAbuse, AForgedStateDoesNotLockOutGenuineOnesInRun) {
  Running r;
  std::set<int64_t> genuine;
  bool goal_sent = false;
  while (r.elapsed() < 20.0 && r.plan_count() == 0) {
    const int64_t u = r.utime_now();
    genuine.insert(u);
    r.send(PlannerChannels{}.state, test::home_state(r.robot, u));
    if (r.elapsed() > 0.2 && r.elapsed() < 0.25) {
      for (const int64_t forged : {u + 3'600'000'000, std::numeric_limits<int64_t>::max()}) {
        tandem::robot_state_t f = test::home_state(r.robot, forged);
        f.q[0] += 0.01;
        r.send(PlannerChannels{}.state, f);
      }
    }
    if (r.elapsed() > 0.4 && !goal_sent) {
      r.send(PlannerChannels{}.goal, reach_goal(r.robot, 5));
      goal_sent = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  r.finish();
  ASSERT_FALSE(r.plans.empty());
  for (const auto& p : r.plans) EXPECT_TRUE(genuine.count(p.state_utime)) << p.state_utime;
}

// Every state of the robot refused (NaN, beyond a limit, over speed, a NaN or excessive effort,
// measured long before it arrived) while a goal arrives: nothing is planned, the status says why,
// and the first good state lets the goal be planned. While a plan runs, such states stop its
// re-solves.
TEST(DaemonAbuse, NoPlanFromARobotWhoseNewestStateWasRefused) {
  const description::RobotDescription robot = test::robot("robot_a");
  const std::string lift = robot.model->joint(0).name;
  const std::vector<std::pair<std::string, std::function<void(tandem::robot_state_t&)>>> bad = {
      {"not finite", [](tandem::robot_state_t& s) { s.q[3] = std::nan(""); }},
      {"beyond its limits",
       [&](tandem::robot_state_t& s) { s.q[3] = robot.model->joint(3).upper + 0.5; }},
      {"velocity",
       [&](tandem::robot_state_t& s) { s.qd[0] = 2.0 * robot.model->joint(0).velocity_limit; }},
      {"not finite",
       [](tandem::robot_state_t& s) { s.tau[1] = std::numeric_limits<double>::infinity(); }},
      {"effort",
       [&](tandem::robot_state_t& s) { s.tau[4] = 3.0 * robot.model->joint(4).effort_limit; }},
      // A clock that stopped 2 s ago: never a new clock (it does not advance).
      {"before it arrived", [](tandem::robot_state_t& s) { s.utime = 100'000; }}};
  for (const auto& [why, spoil] : bad) {
    SCOPED_TRACE(why);
    Bus bus;
    int64_t t = bus.states(1'000'000, 10);
    auto bad_states = [&](int n) {
      for (int i = 0; i < n; ++i, t += 5000, bus.clock += 5000) {
        tandem::robot_state_t s = test::home_state(bus.robot, t);
        spoil(s);
        bus.send(PlannerChannels{}.state, s);
      }
    };
    bad_states(3);
    const size_t before = bus.statuses.size();
    bus.send(PlannerChannels{}.goal, reach_goal(bus.robot, 1));
    bad_states(40);
    EXPECT_TRUE(bus.plans.empty());
    EXPECT_TRUE(bus.said("waiting: the newest state of robot 'robot_a' was refused", before))
        << bus.all(before);
    EXPECT_TRUE(bus.said(why, before)) << bus.all(before);
    t = bus.states(t, 1);
    ASSERT_EQ(bus.plans.size(), 1u) << bus.all(before);
    // Executing: the re-solves stop while the states are refused.
    t = bus.states(t, 30);
    const size_t plans = bus.plans.size(), during = bus.statuses.size();
    bad_states(30);
    EXPECT_EQ(bus.plans.size(), plans);
    EXPECT_TRUE(bus.said("no re-solve: the newest state of robot 'robot_a' was refused", during))
        << bus.all(during);
    bus.expect_plans_from_genuine_states();
  }
}

// States that stop arriving make the robot stale by the planner's clock (the robots' clock
// stands still without states): a goal then waits.
TEST(DaemonAbuse, ARobotSilentByThePlannersClockIsStale) {
  Bus bus;
  bus.states(1'000'000, 10);
  bus.clock += 2'000'000;
  bus.send(PlannerChannels{}.goal, reach_goal(bus.robot, 1));
  EXPECT_TRUE(bus.plans.empty());
  EXPECT_TRUE(bus.said("waiting: the newest state of robot 'robot_a' arrived 2")) << bus.all();
}

// A robot whose clock jumps back (a restart) or ahead and stays there: its states are refused
// until clock_jump_states consistent ones in a row make its clock again. Back, the goal it was
// executing fails (its plan is of the old clock); ahead (the same clock, later: a simulator that
// fell behind, a clock set forward), it goes on. The next goal is planned from the new clock.
TEST(DaemonAbuse, ARobotsNewClockIsTakenAfterConsistentStates) {
  for (const bool with_clock : {true, false})
    for (const int64_t jump : {-4'000'000LL, 3'600'000'000LL}) {
      SCOPED_TRACE(std::string(with_clock ? "clock" : "no clock") + ", jump " +
                   std::to_string(jump));
      Bus bus({}, with_clock);
      int64_t t = bus.states(5'000'000, 10);
      bus.send(PlannerChannels{}.goal, reach_goal(bus.robot, 1));
      ASSERT_EQ(bus.plans.size(), 1u) << bus.all();
      t = bus.states(t, 10);
      const size_t before = bus.statuses.size();
      const size_t plans = bus.plans.size();
      t = bus.states(t + jump, 9);
      EXPECT_EQ(bus.plans.size(), plans);
      EXPECT_TRUE(bus.said("9 of 10 consistent states", before)) << bus.all(before);
      EXPECT_FALSE(bus.said("its clock", before));
      t = bus.states(t, 1);
      EXPECT_TRUE(bus.said(
          jump < 0 ? "its clock jumped back by 3.9" : "its clock taken again (3600", before))
          << bus.all(before);
      bool failed = false;
      for (size_t i = before; i < bus.statuses.size(); ++i)
        failed |= bus.statuses[i].state == Status::FAILED && bus.statuses[i].goal_id == 1 &&
                  bus.statuses[i].message.find("abandoned") != std::string::npos;
      EXPECT_EQ(failed, jump < 0) << bus.all(before);
      t = bus.states(t, 5);
      const size_t before_goal = bus.plans.size();
      bus.send(PlannerChannels{}.goal, reach_goal(bus.robot, 2));
      ASSERT_EQ(bus.plans.size(), before_goal + 1) << bus.all(before);
      EXPECT_GE(bus.plans.back().state_utime, 5'000'000 + jump);
      bus.expect_plans_from_genuine_states();
    }
}

// States that arrive late by more than state_timeout (a backlog) and keep getting later are
// refused and the robot is stale meanwhile, with no new clock: their offsets disagree.
TEST(DaemonAbuse, ABacklogOfLateStatesIsStaleNotANewClock) {
  Bus bus;
  int64_t t = bus.states(1'000'000, 10);
  const size_t before = bus.statuses.size();
  // 40 states sent 5 ms apart, arriving 10 ms apart from 0.6 s late on.
  bus.clock += 600'000;
  for (int i = 0; i < 40; ++i, t += 5000, bus.clock += 10'000 + 5000) bus.state(t);
  bus.send(PlannerChannels{}.goal, reach_goal(bus.robot, 1));
  EXPECT_TRUE(bus.plans.empty());
  EXPECT_TRUE(bus.said("before it arrived", before)) << bus.all(before);
  EXPECT_FALSE(bus.said("its clock", before)) << bus.all(before);
}

// ---- bounded work ----

// A goal of 1500 waypoints (100 kB) is refused before any work on it; one within the limits but
// whose setup exceeds cold_time_limit fails as out of time (the budget covers the setup).
TEST(DaemonAbuse, AGoalOfManyWaypointsIsRefusedAtOnce) {
  Bus bus;
  bus.states(1'000'000, 10);
  const tandem::goal_t big = reach_goal(bus.robot, 1, 1500);
  EXPECT_GT(messaging::encode_to_vector(big).size(), 100'000u);
  const auto start = Clock::now();
  bus.send(PlannerChannels{}.goal, big);
  const double ms = 1e3 * std::chrono::duration<double>(Clock::now() - start).count();
  std::printf("a goal of 1500 waypoints refused in %.3f ms (decoding it included)\n", ms);
  ASSERT_FALSE(bus.statuses.empty());
  EXPECT_EQ(bus.statuses.back().state, int8_t{Status::REJECTED});
  EXPECT_NE(bus.statuses.back().message.find("1500 waypoints, more than limits.max_waypoints (32)"),
            std::string::npos)
      << bus.all();

  ReplannerSettings tight;
  tight.cold_time_limit = 1e-4;
  Bus slow(tight);
  slow.states(1'000'000, 10);
  slow.send(PlannerChannels{}.goal, reach_goal(slow.robot, 2, 30));
  EXPECT_TRUE(slow.plans.empty());
  EXPECT_TRUE(slow.said("out of time: the setup")) << slow.all();
}

// A flood of 10k messages a second for 2 s into run(): garbage, states of an unknown robot, NaN
// states, goals for an unknown robot, garbage maps, with the robot's states at 200 Hz among
// them. The refusals come out rate-limited with counts, the resident memory stays flat, and a
// goal sent after the flood is planned.
TEST(DaemonAbuse, AFloodIsNotAFloodOut) {
  Running r;
  std::mt19937 rng(21);
  const std::vector<std::uint8_t> garbage = [&] {
    std::vector<std::uint8_t> g(64);
    for (auto& b : g) b = static_cast<std::uint8_t>(rng());
    return g;
  }();
  tandem::robot_state_t stranger = test::home_state(r.robot, 0);
  stranger.robot_id = "robot_z";
  tandem::goal_t nobody = reach_goal(r.robot, 99);
  nobody.robots[0].robot_id = "robot_z";
  const long rss_before = resident_kb();
  long rss_peak = rss_before;
  int sent = 0;
  int64_t next_state = r.utime_now();
  while (r.elapsed() < 2.0) {
    const auto batch = Clock::now();
    for (int i = 0; i < 100; ++i, ++sent) {
      const int64_t u = r.utime_now();
      switch (sent % 5) {
        case 0:
          r.publish(PlannerChannels{}.state, garbage);
          break;
        case 1:
          stranger.utime = u;
          r.send(PlannerChannels{}.state, stranger);
          break;
        case 2: {
          tandem::robot_state_t s = test::home_state(r.robot, u);
          s.q[2] = std::nan("");
          r.send(PlannerChannels{}.state, s);
          break;
        }
        case 3:
          r.send(PlannerChannels{}.goal, nobody);
          break;
        default:
          r.publish(PlannerChannels{}.octomap, garbage);
      }
      if (u >= next_state) {
        r.send(PlannerChannels{}.state, test::home_state(r.robot, u));
        next_state += 5000;
      }
    }
    rss_peak = std::max(rss_peak, resident_kb());
    std::this_thread::sleep_until(batch + std::chrono::milliseconds(10));  // 10k a second
  }
  const double flood_seconds = r.elapsed();
  size_t flood_statuses = 0;
  {
    const std::lock_guard<std::mutex> lock(r.mutex);
    flood_statuses = r.statuses.size();
  }
  // After the flood: states, and a goal planned from them.
  for (int i = 0; i < 400 && r.plan_count() == 0; ++i) {
    r.send(PlannerChannels{}.state, test::home_state(r.robot, r.utime_now()));
    if (i == 10) r.send(PlannerChannels{}.goal, reach_goal(r.robot, 7));
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  r.finish();
  std::printf(
      "flood: %d messages in %.2f s, %zu statuses out; RSS %ld kB before, peak %ld kB (+%ld)\n",
      sent, flood_seconds, flood_statuses, rss_before, rss_peak, rss_peak - rss_before);
  // 5 kinds (the state channel, the unknown robot, robot A's states, goals, the map channel) at
  // 10 a second, their counts, the periodic ones: a few hundred, not 20000.
  EXPECT_LT(flood_statuses, 400u);
  bool counted = false;
  for (const auto& s : r.statuses) counted |= s.message.find("more like it") != std::string::npos;
  EXPECT_TRUE(counted);
  EXPECT_LT(rss_peak - rss_before, 64 * 1024);
  EXPECT_GT(r.plans.size(), 0u);
}

// octomap_t of writeBinary tree data (per inner node two bytes of two bits per child, the low
// bit first: 11 inner, 10 occupied leaf) of `nodes` nodes, at 5 cm.
tandem::octomap_t binary_map(const std::string& data, std::size_t nodes, int64_t utime) {
  const std::string bytes = "# Octomap OcTree binary file\nid OcTree\nsize " +
                            std::to_string(nodes) + "\nres 0.05\ndata\n" + data;
  tandem::octomap_t m{};
  m.utime = utime;
  m.frame = "world";
  m.resolution = 0.05;
  m.id = "OcTree";
  m.binary = 1;
  m.data.assign(bytes.begin(), bytes.end());
  m.num_bytes = static_cast<int32_t>(m.data.size());
  return m;
}

// One occupied leaf `depth` levels below the root: 8^(16 - depth) voxels from 76 bytes (a map
// bomb at depth 8: 16.7 M voxels), a cube above the floor 1.6 km from the robots (the root's
// child 4: x and y below the origin, z above; then child 0).
tandem::octomap_t bomb(int depth, int64_t utime) {
  std::string data("\x00\x03", 2);
  for (int d = 1; d < depth - 1; ++d) data += std::string("\x03\x00", 2);
  data += std::string("\x02\x00", 2);
  return binary_map(data, static_cast<std::size_t>(depth) + 1, utime);
}

// octomap_t of single voxels in a checkerboard (no two share a face: none merge, the slowest map
// to build per voxel) filling a cube of 2^m voxels a side, far from the robots: 8^m / 2 voxels.
tandem::octomap_t specks(int m, int64_t utime) {
  std::string data("\x00\x03", 2);  // the root: child 4
  std::size_t nodes = 1;
  for (int d = 1; d < 16 - m; ++d, ++nodes) data += std::string("\x03\x00", 2);
  // Below, every child an inner node; at depth 15 the four even children occupied leaves.
  std::function<void(int)> full = [&](int d) {
    ++nodes;
    if (d == 15) {
      data += std::string("\x82\x28", 2);
      nodes += 4;
      return;
    }
    data += std::string("\xff\xff", 2);
    for (int i = 0; i < 8; ++i) full(d + 1);
  };
  full(16 - m);
  return binary_map(data, nodes, utime);
}

// The 76-byte map of 16.7 M voxels is refused by the voxel limit before it is expanded; a map
// within it that is slow to build (2^20 single voxels) is built on the worker while the loop keeps
// re-solving the plan in force (run()).
TEST(DaemonAbuse, AMapBombIsRefusedAndBigMapsBuildBesideTheLoop) {
  {
    Bus bus;
    bus.states(1'000'000, 10);
    const tandem::octomap_t m = bomb(8, 1'000'000);
    EXPECT_LE(messaging::encode_to_vector(m).size(), 200u);
    const long rss = resident_kb();
    const auto start = Clock::now();
    bus.send(PlannerChannels{}.octomap, m);
    bus.states(1'050'000, 2);
    std::printf("the 16.7M-voxel map refused in %.1f ms, RSS +%ld kB\n",
                1e3 * std::chrono::duration<double>(Clock::now() - start).count(),
                resident_kb() - rss);
    EXPECT_TRUE(bus.said("more than 1048576 occupied voxels")) << bus.all();
    EXPECT_EQ(bus.daemon->replanner().maps(), 0);
  }
  ReplannerSettings settings;
  settings.ocp.intervals = 20;  // five waypoints in a datagram
  Running r(settings);
  // The robot follows the newest plan, so that re-solves succeed.
  auto state_at = [&](int64_t u) {
    tandem::robot_state_t s = test::home_state(r.robot, u);
    const std::lock_guard<std::mutex> lock(r.mutex);
    if (r.plans.empty() || u < r.plans.back().start_utime) return s;
    OcpSolution plan;
    EXPECT_EQ(plan_from_message(r.plans.back().robots[0], *r.robot.model, plan), "");
    Eigen::VectorXd q, qd, qdd;
    const double t = 1e-6 * static_cast<double>(u - r.plans.back().start_utime);
    interpolate(plan, 0, std::min(t, plan.t_opt), q, qd, qdd);
    for (int j = 0; j < r.robot.model->nv(); ++j) {
      s.q[static_cast<size_t>(j)] = q[j];
      s.qd[static_cast<size_t>(j)] = qd[j];
    }
    return s;
  };
  // A goal of five waypoints, whose plan runs for seconds; once it runs, a slow map: 2^20 single
  // voxels (the limit), far from the robot. The loop goes on meanwhile: re-solved plans, or on a
  // machine too loaded for the re-solve's deadline, re-solves that keep the plan in force.
  bool goal_sent = false, map_sent = false;
  size_t plans_at_map = 0, plans_at_build = 0;
  const long rss_before = resident_kb();
  long rss_peak = rss_before;
  while (r.elapsed() < 30.0) {
    const int64_t u = r.utime_now();
    r.send(PlannerChannels{}.state, state_at(u));
    if (r.elapsed() > 0.1 && !goal_sent) {
      r.send(PlannerChannels{}.goal, reach_goal(r.robot, 1, 5));
      goal_sent = true;
    }
    if (!map_sent && r.plan_count() >= 3) {
      plans_at_map = r.plan_count() + r.count("re-solve");
      r.send(PlannerChannels{}.octomap, specks(7, u));
      map_sent = true;
    }
    rss_peak = std::max(rss_peak, resident_kb());
    if (map_sent && (r.said("map: ") || r.said("map refused"))) {
      plans_at_build = r.plan_count() + r.count("re-solve");
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  r.finish();
  std::printf("a map of 2^20 single voxels built beside %zu re-solves; RSS peak +%ld kB\n",
              plans_at_build - plans_at_map, rss_peak - rss_before);
  for (const auto& m : r.statuses)
    if (m.message.rfind("map", 0) == 0) std::printf("  %s\n", m.message.c_str());
  ASSERT_TRUE(map_sent);
  EXPECT_TRUE(r.said("map: ")) << "map not built";
  EXPECT_GT(plans_at_build, plans_at_map);
}

// ---- stopping ----

// A stop flag set during a long cold solve stops it at Ipopt's next iteration: run() returns
// and the status says the solve was stopped.
TEST(DaemonAbuse, TheStopFlagEndsALongColdSolve) {
  ReplannerSettings settings;
  settings.cold_time_limit = 60.0;
  settings.ocp.intervals = 400;  // six waypoints: a cold solve of 6.6 s, 0.2 s an iteration
  Running r(settings);
  r.send(PlannerChannels{}.state, test::home_state(r.robot, 1'000'000));
  r.send(PlannerChannels{}.goal, reach_goal(r.robot, 1, 6));
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  const auto stopped = Clock::now();
  r.finish();
  std::printf("run() returned %.3f s after the stop flag (the solve had run %.1f s)\n",
              std::chrono::duration<double>(Clock::now() - stopped).count(), r.elapsed());
  EXPECT_TRUE(r.plans.empty());
  EXPECT_TRUE(r.said("stopped (the planner is stopping)"));
}

// ---- signed goals ----

TEST(DaemonAbuse, WithAKeyOnlyFreshSignedGoalsAreTaken) {
  const std::vector<std::uint8_t> key(32, 0x5a), other(32, 0xa5);
  AuthSettings auth;
  auth.key = key;
  Bus bus({}, true, auth);
  bus.states(1'000'000, 10);
  auto now = [] {
    return std::chrono::duration_cast<std::chrono::microseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
  };
  auto last = [&] { return bus.statuses.back(); };
  // Unsigned: refused, the goal REJECTED.
  bus.send(PlannerChannels{}.goal, reach_goal(bus.robot, 1));
  EXPECT_EQ(last().state, int8_t{Status::REJECTED});
  EXPECT_EQ(last().goal_id, 1);
  EXPECT_NE(last().message.find("not signed"), std::string::npos) << last().message;
  // Signed with another key, or its bytes changed after signing.
  bus.send(PlannerChannels{}.goal, messaging::sign_goal(reach_goal(bus.robot, 2), now(), other));
  EXPECT_NE(last().message.find("not the MAC of this goal"), std::string::npos) << last().message;
  tandem::signed_goal_t changed = messaging::sign_goal(reach_goal(bus.robot, 3), now(), key);
  changed.goal[changed.goal.size() - 20] ^= 1;
  bus.send(PlannerChannels{}.goal, changed);
  EXPECT_NE(last().message.find("not the MAC of this goal"), std::string::npos) << last().message;
  // Signed a minute ago: outside the window.
  bus.send(PlannerChannels{}.goal,
           messaging::sign_goal(reach_goal(bus.robot, 4), now() - 60'000'000, key));
  EXPECT_NE(last().message.find("more than auth.window"), std::string::npos) << last().message;
  EXPECT_TRUE(bus.plans.empty());
  // Signed now: planned. Sent again (a replay): refused.
  const tandem::signed_goal_t good = messaging::sign_goal(reach_goal(bus.robot, 5), now(), key);
  bus.send(PlannerChannels{}.goal, good);
  ASSERT_EQ(bus.plans.size(), 1u) << bus.all();
  EXPECT_EQ(bus.plans[0].goal_id, 5);
  bus.send(PlannerChannels{}.goal, good);
  EXPECT_NE(last().message.find("a replay?"), std::string::npos) << last().message;
  // A signed cancel is taken.
  tandem::goal_t cancel{};
  cancel.goal_id = 5;
  cancel.command = tandem::goal_t::CANCEL;
  bus.send(PlannerChannels{}.goal, messaging::sign_goal(cancel, now(), key));
  EXPECT_TRUE(bus.said("goal 5 cancelled")) << bus.all();
  // Without a key a signed goal is refused too (it asks for a check this planner cannot make).
  Bus open;
  open.states(1'000'000, 10);
  open.send(PlannerChannels{}.goal, messaging::sign_goal(reach_goal(open.robot, 6), now(), key));
  EXPECT_TRUE(open.said("this planner has no key")) << open.all();
  EXPECT_TRUE(open.plans.empty());
}

// The planner YAML's limits, time model, rate limit and key file, each checked.
TEST(DaemonAbuse, ThePlannerYamlSetsTheLimitsAndTheKey) {
  const std::string dir = ::testing::TempDir();
  const std::string file = dir + "planner_limits.yaml", key = dir + "planner.key";
  auto write = [&](const std::string& text) {
    std::ofstream(file) << "robots: [" << TANDEM_SOURCE_DIR << "/config/robots/robot_a.yaml]\n"
                        << text;
  };
  auto write_key = [&](const std::string& text, mode_t mode) {
    std::ofstream(key) << text;
    ASSERT_EQ(::chmod(key.c_str(), mode), 0);
  };
  write_key(std::string(64, 'a') + "\n", 0600);
  write(
      "replan: {future_tolerance: 0.1, clock_jump_states: 4, effort_slack: 0.2, "
      "refusals_per_second: 3}\n"
      "limits: {max_message_bytes: 100000, max_string_bytes: 32, max_waypoints: 5, max_poses: 2, "
      "max_grasps: 1, max_holders: 3, max_queued_bytes: 2000000}\n"
      "auth: {key_file: planner.key, window: 5}\n");
  const PlannerConfig c = load_planner_config(file);
  EXPECT_EQ(c.replan.future_tolerance, 0.1);
  EXPECT_EQ(c.replan.clock_jump_states, 4);
  EXPECT_EQ(c.replan.effort_slack, 0.2);
  EXPECT_EQ(c.replan.refusals_per_second, 3);
  const InputLimits& l = c.replan.limits;
  EXPECT_EQ(l.max_message_bytes, 100000);
  EXPECT_EQ(l.max_string_bytes, 32);
  EXPECT_EQ(l.max_waypoints, 5);
  EXPECT_EQ(l.max_poses, 2);
  EXPECT_EQ(l.max_grasps, 1);
  EXPECT_EQ(l.max_holders, 3);
  EXPECT_EQ(l.max_queued_bytes, 2'000'000u);
  EXPECT_EQ(c.auth.key, std::vector<std::uint8_t>(32, 0xaa));
  EXPECT_EQ(c.auth.window, 5.0);
  // Without auth: no key, goals need no signature.
  write("");
  EXPECT_TRUE(load_planner_config(file).auth.key.empty());
  write("limits: {max_waypoints: 0}\n");
  testing::expect_error([&] { load_planner_config(file); }, {"max_waypoints"});
  write("limits: {max_waypionts: 3}\n");
  testing::expect_error([&] { load_planner_config(file); }, {"max_waypionts"});
  write("auth: {key_file: planner.key}\n");
  write_key(std::string(64, 'a'), 0644);
  testing::expect_error([&] { load_planner_config(file); }, {"planner.key", "chmod 600"});
  write_key("abc", 0600);
  testing::expect_error([&] { load_planner_config(file); }, {"planner.key", "odd number"});
  write_key("00112233", 0600);
  testing::expect_error([&] { load_planner_config(file); }, {"planner.key", "at least 16"});
  write_key("not a key at all", 0600);
  testing::expect_error([&] { load_planner_config(file); }, {"planner.key", "hex digits"});
  write("auth: {key_file: .}\n");
  testing::expect_error([&] { load_planner_config(file); }, {"not a regular file"});
}

// ---- small ones ----

// Only an all-zero quaternion means "any orientation"; a tiny one (norm 1e-200, whose squared
// norm underflows) or a denormal one is refused as not unit.
TEST(DaemonAbuse, ATinyQuaternionIsNotPositionOnly) {
  for (const double w : {1e-200, 5e-324, 1e-160, -0.0}) {
    SCOPED_TRACE(w);
    Bus bus;
    bus.states(1'000'000, 10);
    tandem::goal_t g = reach_goal(bus.robot, 1);
    auto& o = g.robots[0].waypoints[0].poses[0].orientation;
    o[0] = w;
    o[1] = o[2] = o[3] = 0.0;
    bus.send(PlannerChannels{}.goal, g);
    if (w == 0.0) {
      EXPECT_EQ(bus.plans.size(), 1u) << bus.all();
    } else {
      EXPECT_TRUE(bus.plans.empty());
      EXPECT_TRUE(bus.said("is not a unit quaternion")) << bus.all();
    }
  }
}

}  // namespace
}  // namespace tandem::planner
