#include "tandem/planner/replanner.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <thread>

#include "tandem/dynamics/error.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "tandem/messaging/checked.hpp"
#include "tandem/messaging/quote.hpp"
#include "tandem/planner/multistart.hpp"
#include "tandem/planner/obstacle_filter.hpp"
#include "tandem/planner/plan_message.hpp"
#include "tandem/planner/verification.hpp"

namespace tandem::planner {
namespace {

using Status = tandem::planner_status_t;

using messaging::quote;

// s from a plan's publication to its arrival at the robots, allowed for in its start time.
constexpr double kLatency = 0.01;
// us: utimes beyond are refused (sums of times cannot overflow; a double holds them exactly).
constexpr int64_t kMaxUtime = int64_t{1} << 53;
// s: receipt times of one clock's states scatter this much on a loaded machine.
constexpr double kClockJitter = 0.05;
// A status message longer than this is cut (every field it quotes is bounded already).
constexpr std::size_t kMaxStatusBytes = 4096;

int64_t micros(double seconds) {
  return static_cast<int64_t>(std::llround(seconds * 1e6));
}

std::string str(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// A goal's pose as a target: the quaternion normalised when it is nearly unit, else refused.
std::string load_pose(const tandem::pose_t& pose, const description::RobotDescription& robot,
                      FrameTarget& target) {
  if (!robot.model->has_frame(pose.frame))
    return "robot '" + robot.name + "' has no frame " + quote(pose.frame);
  target.frame = robot.model->frame_id(pose.frame);
  const Eigen::Vector3d p(pose.position[0], pose.position[1], pose.position[2]);
  const Eigen::Quaterniond q(pose.orientation[0], pose.orientation[1], pose.orientation[2],
                             pose.orientation[3]);
  if (!p.allFinite()) return "position of frame '" + pose.frame + "' is not finite";
  if (!q.coeffs().allFinite()) return "orientation of frame '" + pose.frame + "' is not finite";
  target.pose.p = p;
  // pose_t: only the zero quaternion prescribes no orientation; a tiny one (norm 1e-200, whose
  // squared norm underflows to 0) is not a unit quaternion.
  target.orientation = !q.coeffs().isZero(0.0);
  if (!target.orientation) return "";
  const double norm = q.coeffs().stableNorm();
  if (std::abs(norm - 1.0) > 1e-3)
    return "orientation of frame '" + pose.frame + "' is not a unit quaternion (norm " + str(norm) +
           "; all four zero: position only)";
  target.pose.R = q.normalized().toRotationMatrix();
  return "";
}

// Worst position (m) and orientation (rad) error of robot r's targets at waypoint w.
void target_error(const OcpRobot& r, const Eigen::VectorXd& q, int w, double& position,
                  double& orientation) {
  const auto& model = *r.robot->model;
  dynamics::Workspace ws(model);
  dynamics::forward_kinematics(model, ws, q);
  for (const FrameTarget& t : r.targets) {
    if (t.waypoint != w) continue;
    const dynamics::SE3 pose = dynamics::frame_placement(model, ws, t.frame);
    position = std::max(position, (pose.p - t.pose.p).norm());
    if (t.orientation)
      orientation = std::max(orientation, Eigen::AngleAxisd(t.pose.R.transpose() * pose.R).angle());
  }
}

}  // namespace

OcpSettings replanning(OcpSettings s) {
  s.acceptance = VerificationTolerances{};
  s.posture_weight = 1e-2;
  s.limit_scale = 0.95;
  s.position_margin = 1e-3;
  s.start_overlap = 2e-3;
  s.warm_max_iterations = 12;
  return s;
}

Replanner::Replanner(std::vector<const description::RobotDescription*> robots,
                     const ReplannerSettings& settings, ReplannerSink& sink)
    : robots_(std::move(robots)),
      settings_(settings),
      sink_(sink),
      solver_(settings.ocp),
      map_solver_(settings.ocp),
      spare_(settings.ocp),
      spare2_(settings.ocp) {
  if (robots_.empty()) throw Error("replanner: no robot");
  for (size_t i = 0; i < robots_.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (robots_[i]->name == robots_[j]->name)
        throw Error("replanner: two robots are named '" + robots_[i]->name + "'");
  if (!(settings.period > 0.0) || !(settings.deadline_fraction > 0.0) ||
      !(settings.min_horizon >= 0.0) || !(settings.state_timeout > 0.0))
    throw Error("replanner: period, deadline_fraction and state_timeout must be > 0");
  const InputLimits& l = settings.limits;
  if (!(settings.future_tolerance > 0.0) || settings.clock_jump_states < 1 ||
      !(settings.effort_slack >= 0.0) || settings.refusals_per_second < 1 ||
      l.max_message_bytes < 1 || l.max_string_bytes < 1 || l.max_waypoints < 1 || l.max_poses < 1 ||
      l.max_grasps < 0 || l.max_holders < 2)
    throw Error(
        "replanner: future_tolerance, clock_jump_states, refusals_per_second and the limits must "
        "be positive (max_grasps >= 0, max_holders >= 2), effort_slack >= 0");
  states_.resize(robots_.size());
  clocks_.resize(robots_.size());
}

void Replanner::set_stop(const std::atomic<bool>* stop) {
  stop_ = stop;
  solver_.set_stop(stop);
  map_solver_.set_stop(stop);
  spare_.set_stop(stop);
  spare2_.set_stop(stop);
}

std::string Replanner::check_fields(const tandem::robot_state_t& msg, size_t& robot,
                                    Measured& m) const {
  robot = robots_.size();
  for (size_t r = 0; r < robots_.size(); ++r)
    if (robots_[r]->name == msg.robot_id) robot = r;
  if (robot == robots_.size()) return "state of unknown robot " + quote(msg.robot_id);
  const std::string who = "state of robot '" + msg.robot_id + "': ";
  if (msg.utime < 0 || msg.utime >= kMaxUtime)
    return who + "utime " + std::to_string(msg.utime) + " is outside [0, 2^53) us";
  const auto& model = *robots_[robot]->model;
  m.q.resize(model.nv());
  m.qd.resize(model.nv());
  std::vector<bool> seen(static_cast<size_t>(model.nv()), false);
  for (int i = 0; i < msg.num_joints; ++i) {
    const std::string& name = msg.joint_names[static_cast<size_t>(i)];
    int j = -1;
    for (int k = 0; k < model.nv(); ++k)
      if (model.joint(k).name == name) j = k;
    if (j < 0) return who + "unknown joint " + quote(name);
    if (seen[static_cast<size_t>(j)]) return who + "joint '" + name + "' given twice";
    seen[static_cast<size_t>(j)] = true;
    const auto& joint = model.joint(j);
    const double q = msg.q[static_cast<size_t>(i)], qd = msg.qd[static_cast<size_t>(i)];
    const double tau = msg.tau[static_cast<size_t>(i)];
    if (!std::isfinite(q) || !std::isfinite(qd) || !std::isfinite(tau))
      return who + "joint '" + name + "' not finite";
    if (q < joint.lower - settings_.position_slack || q > joint.upper + settings_.position_slack)
      return who + "joint '" + name + "' at " + str(q) + ", beyond its limits [" +
             str(joint.lower) + ", " + str(joint.upper) + "]";
    if (std::abs(qd) > (1.0 + settings_.velocity_slack) * joint.velocity_limit)
      return who + "joint '" + name + "' velocity " + str(qd) + " beyond its limit " +
             str(joint.velocity_limit);
    if (std::abs(tau) > (1.0 + settings_.effort_slack) * joint.effort_limit)
      return who + "joint '" + name + "' effort " + str(tau) + " beyond its limit " +
             str(joint.effort_limit);
    m.q[j] = std::clamp(q, joint.lower, joint.upper);
    m.qd[j] = std::clamp(qd, -joint.velocity_limit, joint.velocity_limit);
  }
  for (int j = 0; j < model.nv(); ++j)
    if (!seen[static_cast<size_t>(j)]) return who + "joint '" + model.joint(j).name + "' missing";
  return "";
}

std::string Replanner::check_time(size_t robot, const tandem::robot_state_t& msg,
                                  std::optional<int64_t> received, bool& disagrees) const {
  disagrees = false;
  const Measured& last = states_[robot];
  if (!last.valid || (received && !clocks_[robot].known)) return "";
  const std::string who = "state of robot '" + msg.robot_id + "': ";
  const std::string at = "utime " + std::to_string(msg.utime);
  disagrees = true;
  if (received) {
    // Against the robot's clock as its accepted states showed it, at this state's receipt.
    const int64_t ahead = msg.utime - (*received + clocks_[robot].offset);
    if (ahead > micros(settings_.future_tolerance))
      return who + "from the future: " + at + " is " + str(1e-6 * static_cast<double>(ahead)) +
             " s ahead of the robot's clock (as its states showed it)";
    if (ahead < -micros(settings_.state_timeout))
      return who + "stale: " + at + ", measured " + str(-1e-6 * static_cast<double>(ahead)) +
             " s before it arrived (by the robot's clock as its states showed it)";
    // Only out of order, within the bounds: refused, and no sign of a new clock.
    disagrees = false;
  } else if (msg.utime - last.utime > micros(settings_.future_tolerance)) {
    return who + "from the future: " + at + " is " +
           str(1e-6 * static_cast<double>(msg.utime - last.utime)) + " s after the last state's " +
           std::to_string(last.utime) + " (more than future_tolerance)";
  }
  if (msg.utime < last.utime)
    return who + "stale: " + at + " is before the last state's " + std::to_string(last.utime);
  disagrees = false;
  return "";
}

bool Replanner::clock_candidate(size_t robot, const tandem::robot_state_t& msg,
                                std::optional<int64_t> received) {
  RobotClock& c = clocks_[robot];
  const int64_t offset = received ? msg.utime - *received : 0;
  // Consistent: later than the one before (a clock that stands still is none), on one clock:
  // with receipts, offsets within kClockJitter of the first one's (a backlog whose delay keeps
  // growing is none); without, each within future_tolerance of the one before.
  const bool consistent =
      c.candidates > 0 && msg.utime > c.candidate_utime &&
      (received ? std::abs(offset - c.candidate_offset) <= micros(kClockJitter)
                : msg.utime - c.candidate_utime <= micros(settings_.future_tolerance));
  if (!consistent) {
    c.candidates = 0;
    c.candidate_offset = offset;
  }
  c.candidate_utime = msg.utime;
  return ++c.candidates >= settings_.clock_jump_states;
}

void Replanner::accept_state(size_t robot, Measured m, std::optional<int64_t> received) {
  RobotClock& c = clocks_[robot];
  if (received) {
    // The largest offset of the accepted states (a receipt delay only lowers it), falling at
    // most 1 ms a second, so a clock slower than the planner's stays known.
    const int64_t offset = m.utime - *received;
    c.offset =
        states_[robot].valid && c.known
            ? std::max(offset, c.offset - std::max<int64_t>(*received - c.offset_at, 0) / 1000)
            : offset;
    c.offset_at = *received;
    c.known = true;
    m.received = *received;
  }
  c.refused.clear();
  c.candidates = 0;
  m.valid = true;
  states_[robot] = std::move(m);
  now_ = std::max(now_, states_[robot].utime);
}

void Replanner::on_state(const tandem::robot_state_t& msg) {
  on_state(msg, clock_ ? std::optional<int64_t>(clock_()) : std::nullopt);
}

void Replanner::on_state(const tandem::robot_state_t& msg, int64_t received) {
  on_state(msg, clock_ ? std::optional<int64_t>(received) : std::nullopt);
}

void Replanner::on_state(const tandem::robot_state_t& msg, std::optional<int64_t> received) {
  size_t robot = 0;
  Measured m;
  const std::string bad = check_fields(msg, robot, m);
  if (robot == robots_.size()) {
    refuse("state of an unknown robot", state_, bad, goal_id_);
    return;
  }
  const std::string kind = "state of " + robots_[robot]->name;
  if (!bad.empty()) {  // its robot's newest state is refused: nothing is planned from it
    clocks_[robot].refused = bad;
    refuse(kind, state_, bad, goal_id_);
    return;
  }
  bool disagrees = false;
  const std::string late = check_time(robot, msg, received, disagrees);
  m.utime = msg.utime;
  if (late.empty()) {
    accept_state(robot, std::move(m), received);
    return;
  }
  if (!disagrees) {  // out of order: the robot's newest state stands
    refuse(kind, state_, late, goal_id_);
    return;
  }
  if (!clock_candidate(robot, msg, received)) {
    clocks_[robot].refused = late;
    refuse(kind, state_,
           late + " (" + std::to_string(clocks_[robot].candidates) + " of " +
               std::to_string(settings_.clock_jump_states) +
               " consistent states in a row make a new clock)",
           goal_id_);
    return;
  }
  // A new clock. Behind the last state: the robot restarted, its states before are of another
  // time, and so is the plan in force. Ahead, or later by the planner's clock: the same clock
  // (a simulator that fell behind real time, a slower network, a clock set forward); the plan in
  // force stays, as its times do.
  const int64_t last = states_[robot].utime;
  const double jump = 1e-6 * static_cast<double>(msg.utime - last);
  const bool back = msg.utime < last;
  states_[robot].valid = false;
  accept_state(robot, std::move(m), received);
  now_ = 0;
  for (const Measured& s : states_)
    if (s.valid) now_ = std::max(now_, s.utime);
  last_cycle_ = std::min(last_cycle_, now_);
  last_status_ = std::min(last_status_, now_);
  const std::string what =
      "robot '" + robots_[robot]->name + "': " +
      (back ? "its clock jumped back by " + str(-jump) + " s (a restart?)"
            : "its clock taken again (" + str(jump) + " s after its last state)") +
      ", after " + std::to_string(settings_.clock_jump_states) + " consistent states";
  // A plan of the old clock is no plan in force: a goal is planned from the states.
  if (back) plan_ = OcpSolution();
  if (back && state_ == Status::EXECUTING) {
    state_ = Status::FAILED;
    map_attempts_ = 0;
    status(state_, what + "; goal " + std::to_string(goal_id_) + " abandoned: plan " +
                       std::to_string(plan_id_) + " is of the old clock (send the goal again)");
  } else {
    report(what);
  }
}

std::string Replanner::check_goal(const tandem::goal_t& msg, OcpProblem& p) const {
  p.robots.clear();
  for (const auto* robot : robots_) p.robots.push_back({robot, {}, {}});
  if (msg.num_robots < 1) return "no robot";
  // The limits first, before any work on the waypoints (inverse kinematics, the NLP).
  const InputLimits& limits = settings_.limits;
  if (static_cast<size_t>(msg.num_robots) > robots_.size())
    return std::to_string(msg.num_robots) + " robots, this planner plans for " +
           std::to_string(robots_.size());
  if (msg.num_grasps > limits.max_grasps)
    return std::to_string(msg.num_grasps) + " grasps, more than limits.max_grasps (" +
           std::to_string(limits.max_grasps) + ")";
  for (const auto& g : msg.robots) {
    const std::string who = "robot " + quote(g.robot_id) + ": ";
    if (g.num_waypoints > limits.max_waypoints)
      return who + std::to_string(g.num_waypoints) +
             " waypoints, more than limits.max_waypoints (" + std::to_string(limits.max_waypoints) +
             ")";
    for (size_t w = 0; w < g.waypoints.size(); ++w)
      if (g.waypoints[w].num_poses > limits.max_poses)
        return who + "waypoint " + std::to_string(w) + " has " +
               std::to_string(g.waypoints[w].num_poses) + " poses, more than limits.max_poses (" +
               std::to_string(limits.max_poses) + ")";
  }
  for (const auto& g : msg.grasps)
    if (g.num_holders > limits.max_holders)
      return "a grasp of " + std::to_string(g.num_holders) +
             " holders, more than limits.max_holders (" + std::to_string(limits.max_holders) + ")";
  int phases = 0;
  std::vector<bool> named(robots_.size(), false);
  for (const auto& g : msg.robots) {
    size_t r = robots_.size();
    for (size_t i = 0; i < robots_.size(); ++i)
      if (robots_[i]->name == g.robot_id) r = i;
    if (r == robots_.size()) return "unknown robot " + quote(g.robot_id);
    if (named[r]) return "robot '" + g.robot_id + "' named twice";
    named[r] = true;
    if (g.num_waypoints == 0) continue;  // it follows a grasp, or stays where it is
    if (phases != 0 && g.num_waypoints != phases)
      return "robot '" + g.robot_id + "' has " + std::to_string(g.num_waypoints) +
             " waypoints, another robot " + std::to_string(phases);
    phases = g.num_waypoints;
    for (int w = 0; w < g.num_waypoints; ++w) {
      const auto& waypoint = g.waypoints[static_cast<size_t>(w)];
      if (waypoint.num_poses < 1)
        return "robot '" + g.robot_id + "' waypoint " + std::to_string(w) + " has no pose";
      for (const auto& pose : waypoint.poses) {
        FrameTarget t;
        const std::string error = load_pose(pose, *robots_[r], t);
        if (!error.empty()) return "waypoint " + std::to_string(w) + ": " + error;
        t.waypoint = w;
        p.robots[r].targets.push_back(t);
      }
    }
  }
  for (const auto& g : msg.grasps) {
    Grasp grasp;
    if (g.num_holders < 2) return "a grasp needs at least two holders";
    if (!std::isfinite(g.mass) || g.mass < 0.0) return "grasp mass " + str(g.mass);
    grasp.mass = g.mass;
    for (int h = 0; h < g.num_holders; ++h) {
      const std::string& id = g.robot_ids[static_cast<size_t>(h)];
      const std::string& frame = g.tcp_frames[static_cast<size_t>(h)];
      int r = -1;
      for (size_t i = 0; i < robots_.size(); ++i)
        if (robots_[i]->name == id) r = static_cast<int>(i);
      if (r < 0) return "grasp: unknown robot " + quote(id);
      if (!robots_[static_cast<size_t>(r)]->model->has_frame(frame))
        return "grasp: robot '" + id + "' has no frame " + quote(frame);
      grasp.holders.push_back({r, robots_[static_cast<size_t>(r)]->model->frame_id(frame)});
    }
    p.grasps.push_back(grasp);
  }
  return "";
}

void Replanner::on_goal(const tandem::goal_t& msg) {
  const std::string who = "goal " + std::to_string(msg.goal_id);
  if (msg.command == tandem::goal_t::CANCEL) {
    if (msg.goal_id != goal_id_ || (state_ != Status::PLANNING && state_ != Status::EXECUTING)) {
      refuse("goal", state_, "cancel of " + who + ": not the goal being worked on", goal_id_);
      return;
    }
    pending_ = false;
    if (state_ == Status::EXECUTING) brake();
    state_ = Status::IDLE;
    status(state_, who + " cancelled");
    return;
  }
  if (msg.command != tandem::goal_t::GOAL) {
    refuse("goal", state_, who + ": unknown command " + std::to_string(msg.command), goal_id_);
    return;
  }
  if (msg.goal_id == goal_id_ && (state_ == Status::PLANNING || state_ == Status::EXECUTING)) {
    refuse("goal", state_, who + " is already being worked on: ignored", goal_id_);
    return;
  }
  OcpProblem goal;
  const std::string error = check_goal(msg, goal);
  if (!error.empty()) {
    refuse("goal", Status::REJECTED, who + ": " + error, msg.goal_id);
    return;
  }
  goal_ = std::move(goal);
  goal_id_ = msg.goal_id;
  pending_ = true;
  goal_attempts_ = 0;
  waiting_said_ = false;
  map_attempts_ = 0;  // the new goal is solved with the map in force
  state_ = Status::PLANNING;
}

void Replanner::on_bad_message(const std::string& channel, const std::string& error) {
  refuse("message on " + channel, state_, "bad message on " + channel + ": " + error, goal_id_);
}

void Replanner::on_refused(const std::string& kind, const std::string& message,
                           std::optional<int64_t> rejected_goal) {
  if (rejected_goal)
    refuse(kind, Status::REJECTED, message, *rejected_goal);
  else
    refuse(kind, state_, message, goal_id_);
}

void Replanner::on_error(const std::string& what) {
  const std::string error = "internal error: " + what;
  if (state_ != Status::PLANNING && state_ != Status::EXECUTING) {
    refuse("internal error", state_, error, goal_id_);
    return;
  }
  // What threw may have left the goal half done: it fails, the plan in force runs on.
  pending_ = false;
  map_attempts_ = 0;
  state_ = Status::FAILED;
  status(state_, "goal " + std::to_string(goal_id_) + ": " + error +
                     (plan_id_ > 0 ? "; plan " + std::to_string(plan_id_) + " stays" : ""));
}

// ---- refusal statuses, rate-limited per kind ----
int64_t Replanner::limiter_time() const {
  // Without a clock, wall time: the robots' clock stands still while every state is refused.
  return clock_ ? clock_()
                : std::chrono::duration_cast<std::chrono::microseconds>(
                      std::chrono::steady_clock::now().time_since_epoch())
                      .count();
}

void Replanner::refuse(const std::string& kind, int8_t state, const std::string& message,
                       int64_t goal_id) {
  RateLimit& limit = refusals_[kind];
  const int64_t t = limiter_time();
  if (t - limit.window >= 1'000'000 || t < limit.window) {
    if (limit.suppressed > 0) flush_refusals();
    limit.window = t;
    limit.sent = 0;
  }
  if (limit.sent < settings_.refusals_per_second) {
    ++limit.sent;
    status(state, message, goal_id);
    return;
  }
  ++limit.suppressed;
  limit.last = message;
  limit.state = state;
  limit.goal_id = goal_id;
}

void Replanner::flush_refusals() {
  const int64_t t = limiter_time();
  for (auto& [kind, limit] : refusals_) {
    if (limit.suppressed == 0 || (t - limit.window < 1'000'000 && t >= limit.window)) continue;
    const int more = limit.suppressed - 1;
    limit.suppressed = 0;
    limit.window = t;
    limit.sent = 1;
    status(limit.state,
           limit.last + (more > 0 ? " (and " + std::to_string(more) +
                                        " more like it within a second, not reported one by one)"
                                  : ""),
           limit.goal_id);
  }
}

void Replanner::on_silence(double seconds) {
  report("no robot state received for " + str(seconds) + " s (wall time)" +
         (state_ == Status::EXECUTING ? "; plan " + std::to_string(plan_id_) + " stays" : ""));
}

std::string Replanner::missing_states() const {
  const int64_t timeout = micros(settings_.state_timeout);
  const int64_t time = clock_ ? clock_() : 0;
  for (size_t r = 0; r < robots_.size(); ++r) {
    const std::string who = "robot '" + robots_[r]->name + "'";
    if (!states_[r].valid) return "no state of " + who + " yet";
    if (!clocks_[r].refused.empty())
      return "the newest state of " + who + " was refused (" + clocks_[r].refused + ")";
    if (now_ - states_[r].utime > timeout)
      return "the state of " + who + " is " +
             str(1e-6 * static_cast<double>(now_ - states_[r].utime)) + " s old";
    if (clock_ && time - states_[r].received > timeout)
      return "the newest state of " + who + " arrived " +
             str(1e-6 * static_cast<double>(time - states_[r].received)) + " s ago";
  }
  return "";
}

void Replanner::update() {
  flush_refusals();
  if (map_build_.valid() &&
      map_build_.wait_for(std::chrono::seconds(0)) == std::future_status::ready)
    take_map(map_build_.get());
  const std::string missing = missing_states();
  if (pending_map_ && !map_build_.valid() && missing.empty()) start_map_build();
  if (pending_) {
    // Waiting is said at once, then every status_period of the planner's time (limiter_time).
    if (missing.empty()) {
      solve_new_goal();
    } else if (!waiting_said_ ||
               limiter_time() - last_waiting_ >= micros(settings_.status_period)) {
      waiting_said_ = true;
      last_waiting_ = limiter_time();
      status(state_, "waiting: " + missing);
    }
  } else if (state_ == Status::EXECUTING) {
    // A robot stale or refused: where it is is not known, so neither a re-solve nor whether the
    // goal is reached; the plan in force runs on.
    if (!missing.empty()) {
      refuse("re-solve", state_,
             "no re-solve: " + missing + "; plan " + std::to_string(plan_id_) + " stays", goal_id_);
    } else {
      check_reached();
      if (state_ == Status::EXECUTING) map_attempts_ > 0 ? replan_for_map() : resolve();
    }
  }
  if (now_ - last_status_ >= micros(settings_.status_period)) status(state_, "");
}

void Replanner::solve_new_goal() {
  // The plan in force (a re-solve's starts a knot ahead) has not begun for every robot's newest
  // state: that state cannot be read against it, and a goal planned from it, seconds of solve
  // later, would start where the robots no longer are (a cooperative goal sent mid-motion: the
  // panel's robots jumped back at 36 rad/s, 0.2 m off their grasp). Again at the next state;
  // no re-solve publishes a later plan meanwhile.
  if (plan_.times.size() > 0 && !states_in_plan()) return;
  pending_ = false;
  OcpProblem problem = goal_;
  problem.obstacles = map_;
  std::vector<bool> follows(robots_.size(), false);
  for (const Grasp& g : problem.grasps)
    for (size_t h = 1; h < g.holders.size(); ++h)
      follows[static_cast<size_t>(g.holders[h].robot)] = true;
  int phases = 1;
  for (const OcpRobot& r : problem.robots)
    for (const FrameTarget& t : r.targets) phases = std::max(phases, t.waypoint + 1);
  // Where the plan starts: on the plan in force, while its robots follow it, where they will be
  // when the solve is done (the first knot after its budget; the plan's end, at rest and on its
  // grasps, once it has run out), moved by what of the tracking error lies beyond the bands. A
  // goal sent while the robots move is then planned from where they will be, not from where
  // they were, and one sent right after REACHED from rest rather than from the last
  // centimetres per second of settling (a third of such cooperative solves failed).
  double budget = settings_.cold_time_limit;
  int64_t start_utime = -1;  // fixed by the plan in force; else when the solve is done,
  int64_t earliest = now_;   // but not before the plan in force has ended
  const double now = 1e-6 * static_cast<double>(now_ - plan_start_);
  const bool on_plan = plan_.times.size() > 0 && now >= 0.0 && states_in_plan();
  std::vector<Eigen::VectorXd> q0, qd0;
  if (on_plan) {
    if (now < plan_.t_opt) {
      const double last = cold_times_.empty() ? settings_.period : cold_times_.back();
      budget = std::clamp(settings_.map_replan_budget * last * std::ldexp(1.0, goal_attempts_),
                          settings_.period, settings_.cold_time_limit);
    }
    const double start = knot_after(now + budget);
    if (start < plan_.t_opt) {
      start_utime = plan_start_ + static_cast<int64_t>(std::llround(start * 1e6));
    } else {
      budget = settings_.cold_time_limit;
      earliest = plan_start_ + static_cast<int64_t>(std::llround(plan_.t_opt * 1e6));
    }
    predict_starts(now, std::min(start, plan_.t_opt), q0, qd0);
  }
  for (size_t r = 0; r < robots_.size(); ++r) {
    OcpRobot& entry = problem.robots[r];
    entry.q0 = on_plan ? q0[r] : states_[r].q;
    entry.qd0 = on_plan ? qd0[r] : states_[r].qd;
    if (!entry.targets.empty() || follows[r]) continue;
    // A robot the goal does not name stays where it is, in the problem for its collisions.
    dynamics::Workspace ws(*robots_[r]->model);
    dynamics::forward_kinematics(*robots_[r]->model, ws, entry.q0);
    for (int w = 0; w < phases; ++w)
      for (const int frame : robots_[r]->tcp_frames)
        entry.targets.push_back(
            {frame, dynamics::frame_placement(*robots_[r]->model, ws, frame), true, w});
  }
  const std::string who = "goal " + std::to_string(goal_id_);
  // Robots at rest on the targets of a one-waypoint goal have reached it: its OCP would be one
  // of zero motion, whose time-optimal answer (t_f -> 0) Ipopt chases for seconds.
  if (phases == 1) {
    double position = 0.0, orientation = 0.0, speed = 0.0;
    for (size_t r = 0; r < robots_.size(); ++r) {
      target_error(problem.robots[r], states_[r].q, 0, position, orientation);
      speed = std::max(speed, states_[r].qd.cwiseAbs().maxCoeff());
    }
    if (position <= settings_.goal_position_tolerance &&
        orientation <= settings_.goal_orientation_tolerance &&
        speed <= settings_.goal_velocity_tolerance) {
      state_ = Status::IDLE;
      status(Status::REACHED, who + " reached: the robots are at rest " + str(position) + " m, " +
                                  str(orientation) + " rad from its targets");
      return;
    }
  }
  // The guesses (multistart_seeds): the robots' states, their homes (OcpRobot::guess_seed says
  // why), then random configurations around both, solved cold_threads at a time on spare_ and
  // spare2_; once a plan passes, only while the search has taken less than cold_search_time
  // (search_guesses). The shortest plan that passes ends on solver_.
  const double slack = start_utime >= 0 ? kLatency : 0.0;
  // The wall time since the solves began, what the robots' clock ran on meanwhile: a plan is
  // published when the search is done (the home guess's, done in 0.2 s and started 0.2 s later
  // while the other ran 5 s, had its start 4.9 s in the past and sent the simulated robot
  // through itself at 24 rad/s).
  const auto began = std::chrono::steady_clock::now();
  const auto wall = [began] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  };
  const auto judge = [&](const OcpSolver& solver, const OcpSolution& plan,
                         tandem::trajectory_t& msg) -> std::string {
    // The robots kept their clock running while it solved: the plan starts when it can arrive
    // (on the plan in force: at the knot it was solved for, which the budget kept it ahead of).
    const int64_t arrival = now_ + static_cast<int64_t>(std::llround((wall() + kLatency) * 1e6));
    const int64_t start = start_utime >= 0 ? start_utime : std::max(arrival, earliest);
    if (arrival > start) return "solved too late for the robots in motion";
    return check_plan(solver.problem(), plan, start, msg);
  };
  MultiStartOptions options;
  options.time_budget = budget - slack;
  options.search_time = std::min(settings_.cold_search_time, budget - slack);
  options.stop = stop_;
  std::vector<OcpSolver*> workers{&spare_};
  if (settings_.cold_threads >= 2) workers.push_back(&spare2_);
  const MultiStartResult r = search_guesses(
      problem,
      multistart_seeds(problem, settings_.cold_starts, static_cast<unsigned>(goal_id_),
                       MultiStartOptions{}.spread),
      solver_, workers, options, [&](const OcpSolver& solver, const OcpSolution& plan) {
        tandem::trajectory_t msg;
        return judge(solver, plan, msg);
      });
  // What the guesses before the plan (or all of them) said.
  const auto words = [&](size_t k) {
    const StartOutcome& o = r.starts[k];
    return o.status == OcpStatus::kSolved ? o.refusal : o.message;
  };
  std::string failed;
  int more_guesses = 0;
  const size_t tried = r.best_start >= 0 ? static_cast<size_t>(r.best_start) : r.starts.size();
  for (size_t k = 0; k < tried; ++k) {
    if (!r.starts[k].run) continue;
    if (k < 2)
      failed += (failed.empty() ? "" : "; ") +
                std::string(k == 0 ? "from their states: " : "from their homes: ") + words(k);
    else
      ++more_guesses;
  }
  // The plan kept is published now: its start from the time the search took in all.
  tandem::trajectory_t msg;
  const std::string error = r.best_start >= 0 ? judge(solver_, r.best, msg)
                            : failed.empty()  ? r.best.message
                                              : failed;
  const double spent = wall();
  cold_times_.push_back(spent);
  const OcpSolution& s = r.best;
  last_solve_ = s;
  // A goal planned from the robots in motion that ran out of its budget is tried again from
  // later on the plan in force, with twice the budget (map_replan_attempts times).
  if (!error.empty() && start_utime >= 0 && spent >= budget - kLatency &&
      ++goal_attempts_ < settings_.map_replan_attempts) {
    pending_ = true;
    report(who + ": " + error + "; again with " + str(2.0 * budget) + " s");
    return;
  }
  if (!error.empty()) {
    state_ = Status::FAILED;
    status(state_, who + ": " + error +
                       (r.best_start < 0 && more_guesses > 0
                            ? "; " + std::to_string(more_guesses) + " more guesses: none verified"
                            : ""));
    return;
  }
  if (r.best_start > 0 && !failed.empty())
    report(who + ": planned from " +
           (r.best_start == 1 ? std::string("a guess made at the robots' homes")
                              : "guess " + std::to_string(r.best_start + 1) + " of " +
                                    std::to_string(r.starts.size())) +
           " (" + failed + ")");
  solver_.accept();
  publish_plan(solver_.problem(), s, msg);
}

void Replanner::resolve() {
  if (!solver_.has_accepted() || now_ - last_cycle_ < static_cast<int64_t>(settings_.period * 1e6))
    return;
  const double now = 1e-6 * static_cast<double>(now_ - plan_start_);
  if (now < 0.0 || !states_in_plan()) return;  // again at the next state
  last_cycle_ = now_;
  // The new plan starts at the first knot of the plan in force that the solve cannot miss, from
  // the state predicted there: the plan's, moved by the tracking error measured now. Starting
  // on a knot, the warm start is the rest of the plan in force, exactly (OcpSolver::resolve).
  const double budget = settings_.deadline_fraction * settings_.period;
  const double start = knot_after(now + budget);
  double phase_end = 0.0;
  for (Eigen::Index p = 0; p < plan_.phase_durations.size() && phase_end <= start; ++p)
    phase_end += plan_.phase_durations[p];
  if (phase_end - start < settings_.min_horizon) return;  // the plan runs out instead
  std::vector<Eigen::VectorXd> q0, qd0;
  predict_starts(now, start, q0, qd0);
  const OcpSolution s = solver_.resolve(q0, qd0, start, budget);
  last_solve_ = s;
  resolve_times_.push_back(s.solve_time);
  resolve_iterations_.push_back(s.iterations);
  tandem::trajectory_t msg;
  std::string error =
      s.status == OcpStatus::kSolved
          ? check_plan(solver_.problem(), s,
                       plan_start_ + static_cast<int64_t>(std::llround(start * 1e6)), msg)
          : s.message;
  if (!error.empty()) {
    report("re-solve: " + error + "; plan " + std::to_string(plan_id_) + " stays");
    return;
  }
  solver_.accept();
  publish_plan(solver_.problem(), s, msg);
}

bool Replanner::states_in_plan() const {
  // The plan in force was published by the last cycle, and states of one instant arrive one
  // after the other: a state from before it would be read against the wrong plan.
  for (const Measured& m : states_)
    if (m.valid && m.utime < plan_start_) return false;
  return true;
}

double Replanner::knot_after(double t) const {
  Eigen::Index knot = 0;
  while (knot + 1 < plan_.times.size() && plan_.times[knot] < t) ++knot;
  return plan_.times[knot];
}

namespace {
// What of each error lies beyond the band: continuous in the error, so a start does not jump
// when an error crosses the band.
Eigen::VectorXd beyond(const Eigen::VectorXd& error, double band) {
  return error.unaryExpr(
      [band](double e) { return std::copysign(std::max(std::abs(e) - band, 0.0), e); });
}
}  // namespace

void Replanner::predict_starts(double now, double start, std::vector<Eigen::VectorXd>& q0,
                               std::vector<Eigen::VectorXd>& qd0) const {
  Eigen::VectorXd q_now, qd_now, q_start, qd_start, qdd;
  for (size_t r = 0; r < robots_.size(); ++r) {
    // Each state against the plan at its own utime: the robots' states of one instant arrive one
    // after the other, and the cycle runs on the first (a 5 ms old state of robot B against the
    // plan now read as a 1e-2 rad/s tracking error, which no re-solve could absorb in time).
    const double measured = now - 1e-6 * static_cast<double>(now_ - states_[r].utime);
    interpolate(plan_, r, measured, q_now, qd_now, qdd);
    interpolate(plan_, r, start, q_start, qd_start, qdd);
    const auto& model = *robots_[r]->model;
    q0.push_back((q_start + beyond(states_[r].q - q_now, settings_.position_band))
                     .cwiseMax(model.lower_limits())
                     .cwiseMin(model.upper_limits()));
    Eigen::VectorXd v = qd_start + beyond(states_[r].qd - qd_now, settings_.velocity_band);
    for (int j = 0; j < model.nv(); ++j)
      v[j] = std::clamp(v[j], -model.joint(j).velocity_limit, model.joint(j).velocity_limit);
    qd0.push_back(v);
  }
}

// ---- obstacle maps in the loop ----
void Replanner::on_map(const tandem::octomap_t& msg) {
  pending_map_ = msg;
}

void Replanner::on_bad_map(const std::string& error) {
  refuse("map", state_,
         "map refused: " + error + "; " +
             (map_ ? "the map in force stays (" + map_->source() + ")" : "no map in force"),
         goal_id_);
}

namespace {
bool same_obstacles(const ObstacleMap& a, const ObstacleMap& b) {
  return a.boxes().size() == b.boxes().size() &&
         std::equal(a.boxes().begin(), a.boxes().end(), b.boxes().begin(),
                    [](const ObstacleBox& x, const ObstacleBox& y) {
                      return x.lo == y.lo && x.hi == y.hi;
                    });
}
}  // namespace

// In update(), so that a replay gives the same plans (a map takes effect at a state's utime);
// with set_map_worker (run()) on a worker, taken at the first update() after it is built, so
// that the loop re-solves the plan in force meanwhile (2-180 ms by map size, bench_obstacles; a
// map at the voxel limit, seconds). Only the newest of the maps that arrived is built.
void Replanner::start_map_build() {
  // The robots where they are now, holding what the goal grasps: their voxels are not obstacles.
  OcpProblem robots_now;
  for (size_t r = 0; r < robots_.size(); ++r)
    robots_now.robots.push_back({robots_[r], states_[r].q, {}});
  robots_now.grasps = goal_.grasps;
  ObstacleMapOptions options = settings_.maps;
  options.stop = stop_;
  auto build = [msg = std::move(*pending_map_), options,
                filter = self_filter(robots_now, settings_.maps.self_filter)] {
    MapBuild b;
    const auto start = std::chrono::steady_clock::now();
    try {
      b.map = obstacle_map_from_message(msg, options, filter);
    } catch (const std::exception& e) {  // Error for a bad map, bad_alloc
      b.error = e.what();
    }
    b.ms = 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return b;
  };
  pending_map_.reset();
  if (map_worker_)
    map_build_ = std::async(std::launch::async, [build = std::move(build)] {
      // Behind the planning thread: on a loaded machine the build took the re-solves' CPU.
      ::setpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()), 19);
      return build();
    });
  else
    take_map(build());
}

void Replanner::take_map(MapBuild build) {
  if (!build.error.empty()) {
    on_bad_map(build.error);
    return;
  }
  const bool same = map_ && same_obstacles(*map_, *build.map);
  map_ = std::move(build.map);
  ++maps_;
  if (same) return;  // a static map sent again: nothing to say or do
  std::ostringstream what;
  what.precision(3);
  what << "map: " << map_->source() << ", " << map_->size() << " occupied voxels in "
       << map_->boxes().size() << " boxes, built in " << build.ms << " ms";
  if (state_ == Status::EXECUTING && solver_.has_accepted()) {
    map_attempts_ = 1;
    what << "; replanning goal " << goal_id_;
  }
  report(what.str());
}

// The rest of the goal solved again, cold, with the new map, on map_solver_ (solver_ keeps the
// plan in force to re-solve if this fails): from the state predicted at the first knot of the
// plan in force that the solve cannot miss, its budget map_replan_budget times the last cold
// solve's time, doubled at each attempt.
void Replanner::replan_for_map() {
  if (map_attempts_ > 1 && now_ - last_cycle_ < static_cast<int64_t>(settings_.period * 1e6))
    return;  // a retry waits a period
  const double now = 1e-6 * static_cast<double>(now_ - plan_start_);
  if (now < 0.0 || !states_in_plan()) return;  // again at the next state
  last_cycle_ = now_;
  const std::string who = "map replan of goal " + std::to_string(goal_id_) + ", attempt " +
                          std::to_string(map_attempts_) + ": ";
  const std::string stays = "; plan " + std::to_string(plan_id_) + " stays";
  const double last = cold_times_.empty() ? settings_.period : cold_times_.back();
  const double budget =
      std::clamp(settings_.map_replan_budget * last * std::ldexp(1.0, map_attempts_ - 1),
                 settings_.period, settings_.cold_time_limit);
  const double start = knot_after(now + budget);
  if (start > plan_.t_opt - settings_.min_horizon) {
    map_attempts_ = 0;
    report(who + "the plan ends within " + str(settings_.min_horizon) + " s" + stays);
    return;
  }
  OcpProblem problem = plan_problem_;
  problem.obstacles = map_;
  // The phases done by the start are dropped, the others renumbered.
  int done = 0;
  double phase_end = 0.0;
  for (Eigen::Index p = 0; p < plan_.phase_durations.size(); ++p)
    if ((phase_end += plan_.phase_durations[p]) <= start + 1e-9) done = static_cast<int>(p) + 1;
  std::vector<Eigen::VectorXd> q0, qd0;
  predict_starts(now, start, q0, qd0);
  for (size_t r = 0; r < robots_.size(); ++r) {
    OcpRobot& robot = problem.robots[r];
    std::vector<FrameTarget> left;
    for (FrameTarget t : robot.targets)
      if (t.waypoint >= done) {
        t.waypoint -= done;
        left.push_back(t);
      }
    robot.targets = left;
    robot.q0 = q0[r];
    robot.qd0 = qd0[r];
  }
  const OcpSolution s = map_solver_.solve(problem, budget - kLatency);
  last_solve_ = s;
  cold_times_.push_back(s.setup_time + s.solve_time);
  tandem::trajectory_t msg;
  const std::string error =
      s.status == OcpStatus::kSolved
          ? check_plan(map_solver_.problem(), s,
                       plan_start_ + static_cast<int64_t>(std::llround(start * 1e6)), msg)
          : s.message;
  if (!error.empty()) {
    const bool again = map_attempts_ < settings_.map_replan_attempts;
    report(who + error + stays + (again ? "; again in " + str(settings_.period) + " s" : ""));
    map_attempts_ = again ? map_attempts_ + 1 : 0;
    return;
  }
  map_attempts_ = 0;
  map_solver_.accept();
  solver_.swap(map_solver_);
  ++map_replans_;
  publish_plan(solver_.problem(), s, msg);
}
// ---- end obstacle maps ----

std::string Replanner::check_plan(const OcpProblem& problem, const OcpSolution& plan,
                                  int64_t start_utime, tandem::trajectory_t& msg) const {
  // Against the map in force, whichever map the plan was solved with.
  OcpProblem with_map;
  if (problem.obstacles != map_) {
    with_map = problem;
    with_map.obstacles = map_;
  }
  const OcpProblem& checked = problem.obstacles == map_ ? problem : with_map;
  VerificationTolerances tolerances = settings_.ocp.acceptance;
  tolerances.obstacle = settings_.obstacle_tolerance;
  const std::string failure = verification_failure(
      checked, settings_.ocp, verify(checked, plan, 10, /*torques=*/false), tolerances);
  if (!failure.empty()) return failure;
  msg = trajectory_message(problem, plan, plan_id_ + 1, goal_id_, now_, start_utime);
  msg.utime = now_;
  const int bytes = static_cast<int>(messaging::encode_to_vector(msg).size());
  if (bytes > settings_.max_message_bytes)
    return "the plan takes " + std::to_string(bytes) + " bytes, more than one datagram (" +
           std::to_string(settings_.max_message_bytes) + ")";
  return "";
}

void Replanner::publish_plan(const OcpProblem& problem, const OcpSolution& plan,
                             const tandem::trajectory_t& msg) {
  plan_id_ = msg.plan_id;
  sink_.publish(msg);
  plan_ = plan;
  plan_problem_ = problem;
  plan_start_ = msg.start_utime;
  last_cycle_ = now_;
  state_ = Status::EXECUTING;
  status(state_, "");
}

void Replanner::check_reached() {
  const double elapsed = 1e-6 * static_cast<double>(now_ - plan_start_);
  if (elapsed < plan_.t_opt) return;
  double position = 0.0, orientation = 0.0, speed = 0.0;
  // The plan in force's problem: the solver's may be a failed re-solve's, with fewer phases.
  const OcpProblem& problem = plan_problem_;
  const int last = static_cast<int>(plan_.phase_durations.size()) - 1;
  for (size_t r = 0; r < robots_.size(); ++r) {
    target_error(problem.robots[r], states_[r].q, last, position, orientation);
    speed = std::max(speed, states_[r].qd.cwiseAbs().maxCoeff());
  }
  const std::string errors =
      str(position) + " m, " + str(orientation) + " rad from its targets, joints at " + str(speed);
  const std::string who = "goal " + std::to_string(goal_id_);
  // Reached: at the targets and at rest.
  if (position <= settings_.goal_position_tolerance &&
      orientation <= settings_.goal_orientation_tolerance &&
      speed <= settings_.goal_velocity_tolerance) {
    status(Status::REACHED, who + " reached: " + errors);
    state_ = Status::IDLE;
  } else if (elapsed > plan_.t_opt + settings_.settle_time) {
    state_ = Status::FAILED;
    status(state_, who + " not reached " + str(settings_.settle_time) +
                       " s after its plan ended: " + errors);
  }
}

// Cancel: the plan in force, slowed to rest along its own path (s' falls linearly from 1 to 0
// over T), so that grasps stay closed and the path stays collision-free. T grows until the
// accelerations fit.
void Replanner::brake() {
  const double elapsed = std::max(0.0, 1e-6 * static_cast<double>(now_ - plan_start_));
  if (elapsed >= plan_.t_opt) return;  // at rest already
  OcpProblem at_rest = plan_problem_;
  for (OcpRobot& r : at_rest.robots) r.targets.clear();
  std::string error;
  for (double T = 0.1; T < 20.0; T *= 1.5) {
    const int knots = 41;
    OcpSolution b;
    b.status = OcpStatus::kSolved;
    b.times = Eigen::VectorXd::LinSpaced(knots, 0.0, T);
    b.t_opt = T;
    b.phase_durations = Eigen::VectorXd::Constant(1, T);
    Eigen::VectorXd q, qd, qdd;
    for (size_t r = 0; r < robots_.size(); ++r) {
      const int nv = robots_[r]->model->nv();
      Eigen::MatrixXd Q(knots, nv), QD(knots, nv), QDD(knots, nv);
      for (int k = 0; k < knots; ++k) {
        const double t = b.times[k];
        const double rate = 1.0 - t / T;  // s'
        interpolate(plan_, r, std::min(elapsed + t - 0.5 * t * t / T, plan_.t_opt), q, qd, qdd);
        Q.row(k) = q.transpose();
        QD.row(k) = (rate * qd).transpose();
        QDD.row(k) = (rate * rate * qdd - qd / T).transpose();
      }
      b.q.push_back(Q);
      b.qd.push_back(QD);
      b.qdd.push_back(QDD);
      b.u.push_back(QDD);
    }
    at_rest.robots.clear();
    for (size_t r = 0; r < robots_.size(); ++r)
      at_rest.robots.push_back({robots_[r], b.q[r].row(0).transpose(), {}});
    tandem::trajectory_t msg;
    error = check_plan(at_rest, b, now_, msg);
    if (error.empty()) {
      publish_plan(at_rest, b, msg);
      return;
    }
  }
  report("cannot brake within the limits (" + error + "); plan " + std::to_string(plan_id_) +
         " stays");
}

void Replanner::status(int8_t state, const std::string& message) {
  status(state, message, goal_id_);
}

void Replanner::status(int8_t state, const std::string& message, int64_t goal_id) {
  Status msg{};
  msg.utime = now_;
  msg.plan_id = plan_id_;
  msg.goal_id = goal_id;
  msg.state = state;
  msg.solve_time = last_solve_.solve_time;
  msg.iterations = last_solve_.iterations;
  msg.ipopt_status = last_solve_.ipopt_status;
  msg.t_opt = last_solve_.t_opt;
  msg.message = message.size() <= kMaxStatusBytes ? message
                                                  : message.substr(0, kMaxStatusBytes) + "... (" +
                                                        std::to_string(message.size()) + " bytes)";
  sink_.publish(msg);
  last_status_ = now_;
}

void Replanner::report(const std::string& message) {
  status(state_, message, goal_id_);
}

}  // namespace tandem::planner
