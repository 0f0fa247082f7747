// tandem-planner and tandem-sim as separate processes over UDP multicast, in a private network
// namespace (run through tools/netns-run, which sets TANDEM_LCM_URL; with --two-hosts the
// simulator runs in a second namespace behind a veth pair, started by $TANDEM_PEER_EXEC). This
// program sends the scenario's goal and watches the bus: both robots reach their targets (1 mm,
// 0.01 rad), no published state is beyond a limit or in collision, the cooperative error stays
// bounded, a heartbeat comes every second, and both processes stop cleanly on SIGTERM.
//
// With --restart-sim, the simulator is killed while the first goal runs and started again (its
// robots back at their starts): the daemon reports the stale states, keeps its heartbeat, and
// reaches a second goal from the new states.
//
// Usage: daemon_processes TANDEM_PLANNER TANDEM_SIM PLANNER.yaml SCENARIO.yaml [--restart-sim]
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tandem/messaging/checked_subscriber.hpp"
#include "tandem/planner/plan_message.hpp"
#include "tandem/planner/scenario.hpp"
#include "tandem/planner/verification.hpp"

extern char** environ;

namespace {

int failures = 0;
void check(bool ok, const std::string& what) {
  std::printf("%s: %s\n", ok ? "ok" : "FAILED", what.c_str());
  failures += ok ? 0 : 1;
}

pid_t spawn(std::vector<std::string> args) {
  // $TANDEM_PEER_EXEC (e.g. "nsenter --net=/proc/PID/ns/net") runs the simulator on the other
  // host of a two-host run.
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawnp(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) {
    std::perror(argv[0]);
    std::exit(1);
  }
  return pid;
}

std::vector<std::string> words(const char* text) {
  std::vector<std::string> w;
  std::istringstream s(text ? text : "");
  for (std::string x; s >> x;) w.push_back(x);
  return w;
}

int stop(pid_t pid) {
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace tandem;
  const bool restart = argc == 6 && std::string(argv[5]) == "--restart-sim";
  if ((argc != 5 && !restart) || !std::getenv("TANDEM_LCM_URL")) {
    std::fprintf(stderr,
                 "usage (through tools/netns-run): %s PLANNER SIM PLANNER.yaml "
                 "SCENARIO.yaml\n",
                 argv[0]);
    return 2;
  }
  const planner::Scenario scenario = planner::load_scenario(argv[4]);
  lcm::LCM lcm(std::getenv("TANDEM_LCM_URL"));
  std::map<std::string, size_t> robot_index;
  for (size_t r = 0; r < scenario.problem.robots.size(); ++r)
    robot_index[scenario.problem.robots[r].robot->name] = r;

  // States by robot, in order; statuses; heartbeats.
  std::vector<std::vector<tandem::robot_state_t>> states(robot_index.size());
  std::vector<tandem::planner_status_t> statuses;
  std::vector<std::chrono::steady_clock::time_point> heartbeats;
  messaging::CheckedSubscriber<tandem::robot_state_t> state_sub(
      lcm, "TANDEM_ROBOT_STATE",
      [&](const tandem::robot_state_t& m, const std::string&) {
        if (robot_index.count(m.robot_id)) states[robot_index[m.robot_id]].push_back(m);
      },
      [](const std::string& e, const std::string&) { check(false, "state decodes: " + e); });
  messaging::CheckedSubscriber<tandem::planner_status_t> status_sub(
      lcm, "TANDEM_PLANNER_STATUS",
      [&](const tandem::planner_status_t& m, const std::string&) {
        statuses.push_back(m);
        if (!m.message.empty()) std::printf("  status: %s\n", m.message.c_str());
      },
      [](const std::string& e, const std::string&) { check(false, "status decodes: " + e); });
  messaging::CheckedSubscriber<tandem::heartbeat_t> heartbeat_sub(
      lcm, "TANDEM_HEARTBEAT",
      [&](const tandem::heartbeat_t&, const std::string&) {
        heartbeats.push_back(std::chrono::steady_clock::now());
      },
      [](const std::string& e, const std::string&) { check(false, "heartbeat decodes: " + e); });
  auto spin_for = [&](double seconds, auto done) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end && !done()) lcm.handleTimeout(20);
  };

  std::vector<std::string> sim_args = words(std::getenv("TANDEM_PEER_EXEC"));
  for (const char* a : {argv[2], argv[4]}) sim_args.push_back(a);
  pid_t sim = spawn(sim_args);
  const pid_t daemon = spawn({argv[1], argv[3]});
  spin_for(30.0, [&] {
    return !heartbeats.empty() && !states.front().empty() && !states.back().empty();
  });
  check(!heartbeats.empty() && !states.front().empty(), "daemon and simulator are up");

  int64_t goal_id = 7;
  int64_t sent = 0;
  auto send_goal = [&] {
    sent = states.front().empty() ? 0 : states.front().back().utime;
    const std::vector<std::uint8_t> goal =
        messaging::encode_to_vector(planner::goal_message(scenario.problem, goal_id, sent));
    lcm.publish("TANDEM_GOAL", goal.data(), static_cast<unsigned>(goal.size()));
  };
  send_goal();
  if (restart) {
    spin_for(0.6, [] { return false; });
    kill(sim, SIGKILL);
    waitpid(sim, nullptr, 0);
    const size_t before = statuses.size();
    spin_for(1.5, [] { return false; });
    bool stale = false;
    for (size_t i = before; i < statuses.size(); ++i)
      stale |= statuses[i].message.find("no robot state received") != std::string::npos;
    check(stale, "the daemon reports that states stopped coming");
    for (auto& r : states) r.clear();
    sim = spawn(sim_args);
    spin_for(30.0, [&] { return !states.front().empty() && !states.back().empty(); });
    check(!states.front().empty(), "the simulator is up again");
    goal_id = 8;
    send_goal();
  }
  auto reached = [&] {
    for (const auto& s : statuses)
      if (s.goal_id == goal_id && (s.state == tandem::planner_status_t::REACHED ||
                                   s.state == tandem::planner_status_t::FAILED))
        return true;
    return false;
  };
  spin_for(60.0, reached);
  bool ok = false;
  for (const auto& s : statuses)
    ok |= s.goal_id == goal_id && s.state == tandem::planner_status_t::REACHED;
  check(ok, "the daemon reports goal " + std::to_string(goal_id) + " reached");
  spin_for(0.3, [] { return false; });  // the states after it

  const int planner_exit = stop(daemon);
  const int sim_exit = stop(sim);
  check(planner_exit == 0,
        "tandem-planner stops cleanly on SIGTERM (exit " + std::to_string(planner_exit) + ")");
  check(sim_exit == 0,
        "tandem-sim stops cleanly on SIGTERM (exit " + std::to_string(sim_exit) + ")");

  // Heartbeats about once a second while it ran.
  double worst_gap = 0.0;
  for (size_t i = 1; i < heartbeats.size(); ++i)
    worst_gap = std::max(worst_gap,
                         std::chrono::duration<double>(heartbeats[i] - heartbeats[i - 1]).count());
  check(heartbeats.size() >= 2 && worst_gap < 1.5, std::to_string(heartbeats.size()) +
                                                       " heartbeats, worst gap " +
                                                       std::to_string(worst_gap) + " s");

  // What the robots did, from the goal on, at the states' common utimes: every limit, sphere
  // pair and grasp of the scenario, and the final TCP poses against its targets.
  std::map<int64_t, std::vector<const tandem::robot_state_t*>> by_time;
  for (size_t r = 0; r < states.size(); ++r)
    for (const auto& s : states[r])
      if (s.utime >= sent) {
        auto& slot = by_time[s.utime];
        slot.resize(states.size(), nullptr);
        slot[r] = &s;
      }
  std::vector<std::vector<Eigen::VectorXd>> q(states.size()), qd(states.size());
  size_t samples = 0;
  for (const auto& [utime, slot] : by_time) {
    bool all = true;
    for (const auto* s : slot) all &= s != nullptr;
    if (!all) continue;
    ++samples;
    for (size_t r = 0; r < slot.size(); ++r) {
      planner::OcpSolution one;
      tandem::robot_trajectory_t entry{};
      entry.robot_id = slot[r]->robot_id;
      entry.num_joints = slot[r]->num_joints;
      entry.joint_names = slot[r]->joint_names;
      entry.num_knots = 1;
      entry.t = {0.0};
      entry.q = {slot[r]->q};
      entry.qd = {slot[r]->qd};
      entry.qdd = {std::vector<double>(slot[r]->q.size(), 0.0)};
      entry.tau = entry.qdd;
      const auto& model = *scenario.problem.robots[r].robot->model;
      if (!planner::plan_from_message(entry, model, one).empty()) return 1;
      q[r].push_back(one.q[0].row(0).transpose());
      qd[r].push_back(one.qd[0].row(0).transpose());
    }
  }
  check(samples > 100, std::to_string(samples) + " common state times after the goal");
  if (samples < 2) return 1;
  // At 200 Hz; a state the network dropped shortens the time axis a little, no more.
  const planner::Verification v = planner::verify_motion(scenario.problem, 0.005, q, qd);
  check(v.terminal_position_error <= 1e-3 && v.terminal_orientation_error <= 1e-2,
        "final TCP poses " + std::to_string(v.terminal_position_error) + " m, " +
            std::to_string(v.terminal_orientation_error) + " rad from the targets");
  check(v.max_bound_violation <= 1e-9,
        "positions and velocities within the limits (" + v.bound_where + ")");
  check(v.min_collision_distance >= -1e-3, "no collision: closest spheres " +
                                               std::to_string(v.min_collision_distance) + " m, " +
                                               v.collision_where);
  check(v.max_grasp_position_error <= 5e-3 && v.max_grasp_orientation_error <= 5e-3,
        "cooperative error " + std::to_string(v.max_grasp_position_error) + " m, " +
            std::to_string(v.max_grasp_orientation_error) + " rad");
  double velocity_excess = -1.0;
  for (size_t r = 0; r < states.size(); ++r) {
    const auto& model = *scenario.problem.robots[r].robot->model;
    for (const auto& s : states[r])
      for (size_t j = 0; j < s.qd.size(); ++j)
        velocity_excess = std::max(
            velocity_excess,
            std::abs(s.qd[j]) - model.joint(model.joint_id(s.joint_names[j])).velocity_limit);
  }
  check(velocity_excess <= 1e-9,
        "velocities within the limits (worst margin " + std::to_string(velocity_excess) + ")");
  std::printf("%d failed\n", failures);
  return failures == 0 ? 0 : 1;
}
