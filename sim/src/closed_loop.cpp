#include "tandem/sim/closed_loop.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <sstream>

#include "tandem/dynamics/error.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "tandem/messaging/checked.hpp"
#include "tandem/planner/daemon.hpp"
#include "tandem/planner/obstacle_filter.hpp"
#include "tandem/planner/plan_message.hpp"

namespace tandem::sim {
namespace {

using Clock = std::chrono::steady_clock;

// Everything on the bus into a log file, stamped with the simulated clock.
struct Recorder {
  lcm::LogFile* log = nullptr;
  const MockRobots* robots = nullptr;
  int64_t start_utime = 0;
  int64_t events = 0;
  static void on_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel,
                         Recorder* self) {
    if (!self->log) return;
    lcm::LogEvent e{};
    e.eventnum = self->events++;
    e.timestamp = self->start_utime + static_cast<int64_t>(self->robots->time() * 1e6);
    e.channel = channel;
    e.datalen = static_cast<int32_t>(rbuf->data_size);
    e.data = rbuf->data;
    self->log->writeEvent(&e);
  }
};

}  // namespace

planner::OcpProblem return_problem(const planner::OcpProblem& problem) {
  planner::OcpProblem back = problem;
  for (auto& r : back.robots) {
    if (r.targets.empty()) continue;
    dynamics::Workspace ws(*r.robot->model);
    dynamics::forward_kinematics(*r.robot->model, ws, r.q0);
    std::vector<planner::FrameTarget> start;
    for (auto t : r.targets)
      if (t.waypoint == 0) {
        t.pose = dynamics::frame_placement(*r.robot->model, ws, t.frame);
        start.push_back(t);
      }
    r.targets = start;
  }
  return back;
}

long resident_kb(int pid) {
  std::ifstream statm(pid > 0 ? "/proc/" + std::to_string(pid) + "/statm" : "/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double last = static_cast<double>(v.size() - 1);
  return v[static_cast<size_t>(std::min(last, std::floor(p * static_cast<double>(v.size()))))];
}

ClosedLoopResult run_closed_loop(const planner::Scenario& scenario,
                                 const ClosedLoopOptions& options) {
  ClosedLoopResult result;
  lcm::LCM lcm("memq://");
  if (!lcm.good()) throw Error("closed loop: cannot open memq://");
  std::unique_ptr<lcm::LogFile> log;
  if (!options.log_file.empty()) {
    log = std::make_unique<lcm::LogFile>(options.log_file, "w");
    if (!log->good()) throw Error("closed loop: cannot write " + options.log_file);
  }
  MockRobots robots(lcm, scenario, options.robots);
  Recorder recorder{log.get(), &robots, options.robots.start_utime};
  lcm.subscribeFunction(".*", &Recorder::on_message, &recorder);

  std::vector<const description::RobotDescription*> descriptions;
  for (const auto& r : scenario.problem.robots) descriptions.push_back(r.robot);
  planner::PlannerDaemon daemon(lcm, descriptions, options.planner);
  MapPublisher maps(lcm, options.obstacles, options.robots.start_utime);
  // Each map published, when, and the first sample under it.
  struct Epoch {
    size_t first;
    double time;
    std::shared_ptr<const octomap::OcTree> map;
  };
  std::vector<Epoch> epochs;
  const auto wall_start = Clock::now();
  Clock::time_point goal_sent{};
  int64_t goal_id = 0;
  bool goal_due = false;
  bool last_outcome = false;  ///< the outcome of the last goal is in
  double planned_at = -1.0;   ///< s of simulated time when the current goal's first plan starts
  messaging::CheckedSubscriber<tandem::trajectory_t> plans(
      lcm, planner::PlannerChannels{}.trajectory,
      [&](const tandem::trajectory_t& msg, const std::string&) {
        if (msg.goal_id == goal_id && planned_at < 0.0)
          planned_at = 1e-6 * static_cast<double>(msg.start_utime - options.robots.start_utime);
        if (result.plans++ == 0)
          result.first_plan_wall = std::chrono::duration<double>(Clock::now() - goal_sent).count();
        result.largest_message = std::max(
            result.largest_message, static_cast<int>(messaging::encode_to_vector(msg).size()));
      },
      [](const std::string&, const std::string&) {});
  messaging::CheckedSubscriber<tandem::planner_status_t> statuses(
      lcm, planner::PlannerChannels{}.status,
      [&](const tandem::planner_status_t& msg, const std::string&) {
        if (!msg.message.empty()) {
          result.statuses.push_back(msg.message);
          result.outcome = msg.message;
        }
        if (result.failure.empty() && (msg.state == tandem::planner_status_t::FAILED ||
                                       msg.state == tandem::planner_status_t::REJECTED))
          result.failure = msg.message;
        const bool failed = msg.state == tandem::planner_status_t::FAILED;
        if (msg.goal_id == goal_id && !last_outcome &&
            (msg.state == tandem::planner_status_t::REACHED || (failed && options.keep_going))) {
          if (failed) {
            ++result.goals_failed;
          } else {
            if (goal_id == 1) result.time_to_goal = robots.time() - options.goal_time;
            ++result.goals_reached;
            result.rss_kb.push_back(resident_kb(0));
          }
          goal_due = goal_id < options.goals;
          last_outcome = !goal_due;
          result.reached =
              last_outcome && result.goals_reached + result.goals_preempted == options.goals;
        }
        if (failed && !options.keep_going) last_outcome = true;
      },
      [](const std::string&, const std::string&) {});

  // The executed motion, sampled every 10 ms: positions and velocities, the states a robot
  // measures (accelerations stay zero, unchecked).
  const double sample = 0.01;
  std::vector<std::vector<Eigen::VectorXd>> q(robots.size()), qd(robots.size());
  bool sent = false, done = false;
  double stop_at = options.timeout;
  const planner::OcpProblem back = return_problem(scenario.problem);
  while (robots.time() < stop_at) {
    if (options.preempt_after >= 0.0 && goal_id < options.goals && planned_at >= 0.0 &&
        !last_outcome && robots.time() >= planned_at + options.preempt_after) {
      ++result.goals_preempted;
      goal_due = true;
    }
    if ((!sent && robots.time() >= options.goal_time) || goal_due) {
      ++goal_id;
      goal_due = false;
      planned_at = -1.0;
      const tandem::goal_t goal = planner::goal_message(
          goal_id % 2 == 1 ? scenario.problem : back, goal_id,
          options.robots.start_utime + static_cast<int64_t>(robots.time() * 1e6));
      const std::vector<std::uint8_t> bytes = messaging::encode_to_vector(goal);
      goal_sent = Clock::now();
      lcm.publish(planner::PlannerChannels{}.goal, bytes.data(),
                  static_cast<unsigned>(bytes.size()));
      sent = true;
    }
    if (options.impulse_time >= 0.0 && std::abs(robots.time() - options.impulse_time) < 0.5e-3)
      robots.add_velocity(options.impulse_robot, options.impulse);
    if (!robots.step()) break;
    if (maps.publish_due(robots.time()))
      epochs.push_back({q.front().size(), robots.time(), maps.last()});
    daemon.spin_once(0);
    const double t = robots.time();
    // A soak run of goal after goal records nothing: its memory figure is the daemon's.
    if ((options.goals == 1 || options.preempt_after >= 0.0) &&
        std::abs(t / sample - std::round(t / sample)) < 1e-6)
      for (size_t r = 0; r < robots.size(); ++r) {
        q[r].push_back(robots.robot(r).q());
        qd[r].push_back(robots.robot(r).qd());
      }
    // A little longer after the outcome, to see the robots come to rest.
    if (sent && !done && last_outcome) {
      done = true;
      stop_at = std::min(stop_at, t + 0.2);
    }
  }
  robots.take_messages();
  result.robot_errors = robots.errors();
  result.cold_times = daemon.replanner().cold_times();
  result.resolve_times = daemon.replanner().resolve_times();
  result.resolve_iterations = daemon.replanner().resolve_iterations();
  result.heartbeats = daemon.heartbeats();
  result.maps_published = maps.published();
  result.map_replans = daemon.replanner().map_replans();
  result.wall_time = std::chrono::duration<double>(Clock::now() - wall_start).count();

  if (q.front().size() < 2) return result;
  result.executed = planner::verify_motion(scenario.problem, sample, q, qd);
  // Each stretch against the map in force then.
  const planner::SelfFilter filter =
      planner::self_filter(scenario.problem, options.planner.maps.self_filter);
  for (size_t e = 0; e < epochs.size(); ++e) {
    const size_t first = epochs[e].first;
    const size_t last = e + 1 < epochs.size() ? epochs[e + 1].first + 1 : q.front().size();
    if (last < first + 2) continue;
    std::ostringstream when;
    when << "the map of t = " << epochs[e].time << " s";
    planner::OcpProblem under = scenario.problem;
    under.obstacles =
        planner::make_obstacle_map(*epochs[e].map, options.planner.maps, when.str(), filter);
    std::vector<std::vector<Eigen::VectorXd>> qs(robots.size()), qds(robots.size());
    for (size_t r = 0; r < robots.size(); ++r) {
      const auto at = [&](size_t k) { return static_cast<std::ptrdiff_t>(k); };
      qs[r].assign(q[r].begin() + at(first), q[r].begin() + at(last));
      qds[r].assign(qd[r].begin() + at(first), qd[r].begin() + at(last));
    }
    const planner::Verification v = planner::verify_motion(under, sample, qs, qds);
    if (v.min_obstacle_clearance < result.obstacle_clearance) {
      result.obstacle_clearance = v.min_obstacle_clearance;
      result.obstacle_where = v.obstacle_where + " after " + when.str();
    }
  }
  return result;
}

}  // namespace tandem::sim
