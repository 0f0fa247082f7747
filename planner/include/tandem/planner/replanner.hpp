#pragma once
// The receding-horizon loop of the planner daemon without a transport (OCS2's split of solver
// and real-time loop): decoded messages in, plans and status messages out through a sink. Time
// is the robots' clock, the utime of the states received, never the wall clock of arrival, so
// replaying a log gives the same plans (only the wall-clock deadlines of the solves differ).
//
// Time (docs/daemon.md, "The time model"): with a clock of its own (set_clock: the daemon's steady
// clock in run(), a replay's log times), each robot's clock is learned from its states against
// their receipt: a state ahead of it by more than future_tolerance, or measured more than
// state_timeout before it arrived, is refused, and clock_jump_states consistent such states in a
// row become the robot's new clock (a restart). Without one, each robot's last state stands in
// for its clock. Nothing is planned while a robot's newest state was refused or is stale.
//
// A goal is solved cold from the newest states; while its plan runs, the plan is re-solved
// every period from the newest states, warm-started from the last published plan shifted by the
// time elapsed (OcpSolver::resolve). A plan is published only when verification at 10x the
// grid finds it within every limit, collision-free and on its grasps; otherwise the last plan
// stays in force (it is time-stamped: the robots keep following it) and the status says why.
//
// Obstacle maps (octomap_t, the whole map) replace the map in force; a map with other obstacles
// has the goal being executed solved again, cold (the obstacle rows change the NLP), and every
// plan is verified against the map in force before it is published.
#include <atomic>
#include <cstdint>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tandem/description/robot.hpp"
#include "tandem/goal_t.hpp"
#include "tandem/octomap_t.hpp"
#include "tandem/planner/obstacle_map.hpp"
#include "tandem/planner/ocp.hpp"
#include "tandem/planner_status_t.hpp"
#include "tandem/robot_state_t.hpp"
#include "tandem/trajectory_t.hpp"

namespace tandem::planner {

/// `s` as the replanner solves it: within 95 % of the velocity and acceleration limits and 1
/// mrad or mm inside the position limits (a margin for what bulges between knots and for
/// tracking errors), starts allowed 2 mm inside the sphere margin, re-solves capped at 12
/// iterations (one that needs more keeps the plan in force rather than run late), the daemon's
/// tolerances and a posture term against null-space drift (docs/design.md, "replanner").
OcpSettings replanning(OcpSettings s);

/// What one message may ask of the planner (the planner YAML's `limits:`), checked before any
/// work on it: inverse kinematics and the NLP grow with every waypoint and pose.
struct InputLimits {
  int max_message_bytes = 4 << 20;  ///< any message (a map of 1M single voxels takes 2.3 MB)
  int max_string_bytes = 256;       ///< any string of a message: ids, names, frames
  int max_waypoints = 32;           ///< per robot of a goal
  int max_poses = 8;                ///< per waypoint
  int max_grasps = 4;               ///< per goal
  int max_holders = 8;              ///< per grasp
  /// PlannerDaemon::run(): the messages the receiving thread keeps for the planning thread while
  /// it solves (bytes as received); beyond, messages are dropped and counted.
  std::size_t max_queued_bytes = 64u << 20;
};

struct ReplannerSettings {
  OcpSettings ocp = replanning({});  ///< the OCP of every solve
  double period = 0.05;              ///< s of robot time between re-solves
  double deadline_fraction = 0.8;    ///< a re-solve may take this fraction of the period (wall)
  double cold_time_limit = 5.0;      ///< s of wall time for the solve of a new goal
  /// s: no re-solve when less remains of the plan's current phase; the plan runs out instead
  /// (near a phase's end few intervals are left to absorb a tracking error).
  double min_horizon = 0.25;
  /// s: a robot whose newest state is older (than the newest state of all robots, and, with a
  /// clock, than the planner's time now) is not planned for; and a state measured more than this
  /// before it arrived is refused.
  double state_timeout = 0.5;
  /// s: a state this far ahead of its robot's clock as the planner knows it (with a clock: from
  /// the states' receipt; without: the robot's last state) is refused. Receipt delays only make
  /// states look older, so a tight bound is safe; a forged state within it stalls its robot's
  /// genuine states for at most this long.
  double future_tolerance = 0.25;
  /// A robot whose states keep disagreeing with its clock (a restart, behind or ahead): this
  /// many consistent states in a row become its new clock, and the goal it was executing fails.
  int clock_jump_states = 10;
  /// A measured effort beyond (1 + this) times its limit is refused (drives saturate at their
  /// limit: beyond it, a sensor or a collision is at fault).
  double effort_slack = 0.5;
  /// Refusal statuses (bad messages, states, goals, maps) per kind and second; the rest are
  /// counted, and the next status of its kind says how many ("(N more like it)").
  int refusals_per_second = 10;
  InputLimits limits;
  /// Tracking errors within these bands (rad or m, rad/s or m/s, per joint) are the tracking
  /// controller's: a re-solve starts from the plan's own state, plus only what lies beyond them
  /// (fed back whole, the controller's few mrad made cooperative re-solves run out of time); a
  /// disturbance beyond the band is planned from.
  double position_band = 2e-3;
  double velocity_band = 2e-2;
  /// A measured position beyond a joint limit by at most this (rad or m), or a velocity beyond
  /// by at most this fraction of its limit, is clamped (noise); farther, the state is refused.
  double position_slack = 0.01;
  double velocity_slack = 0.05;
  double goal_position_tolerance = 1e-3;     ///< m: the goal is reached within it
  double goal_orientation_tolerance = 1e-2;  ///< rad
  /// rad/s or m/s, every joint: the goal is reached at rest (and a one-waypoint goal the robots
  /// rest on needs no solve); above the noise of measured velocities.
  double goal_velocity_tolerance = 5e-3;
  /// A new goal is solved from up to cold_starts guesses (multistart_seeds: the robots' states,
  /// their homes, then random configurations around both), cold_threads (1 or 2) at a time;
  /// once a plan passes, only while the search has taken less than cold_search_time s (within
  /// the goal's budget), and guesses still running then are cut (search_guesses): from one
  /// guess Ipopt ends in the optimum nearest it. The shortest plan that passes wins.
  int cold_threads = 2;
  int cold_starts = 16;
  double cold_search_time = 0.5;
  double settle_time = 1.0;       ///< s after a plan's end for the robots to reach the goal
  double status_period = 1.0;     ///< s of robot time between status messages when nothing happens
  int max_message_bytes = 65000;  ///< a plan must fit one UDP datagram
  /// How map messages become obstacles (floor, self filter, size limits); the self filter is
  /// made from the robots' newest states and the grasps of the goal when a map arrives. At most
  /// 2^20 voxels, so that the worst map within the limit builds in about a second.
  ObstacleMapOptions maps = [] {
    ObstacleMapOptions o;
    o.max_voxels = 1u << 20;
    return o;
  }();
  /// m: a plan is published only if its verified obstacle clearance is at least
  /// ocp.obstacle_margin minus this: the OCP keeps the margin at the knots, and between them the
  /// spheres cut corners.
  double obstacle_tolerance = 0.002;
  /// The wall time a map replan may take, as a multiple of the last cold solve's (within
  /// [period, cold_time_limit]): its plan starts that much later, so a larger budget solves more
  /// often but reacts later.
  double map_replan_budget = 2.0;
  /// A map replan that fails (out of time, infeasible) is tried again at the next periods, each
  /// time with twice the budget; after this many the plan in force stays.
  int map_replan_attempts = 3;
};

/// Where the replanner's messages go.
class ReplannerSink {
 public:
  virtual ~ReplannerSink() = default;
  virtual void publish(const tandem::trajectory_t& plan) = 0;
  virtual void publish(const tandem::planner_status_t& status) = 0;
};

class Replanner {
 public:
  /// The robots it plans for (robot_id = RobotDescription::name; they must outlive it).
  /// Throws tandem::Error for bad settings or repeated robot names.
  Replanner(std::vector<const description::RobotDescription*> robots,
            const ReplannerSettings& settings, ReplannerSink& sink);

  /// The planner's own clock (us, monotonic) against which states are checked as they arrive,
  /// and refusal statuses rate-limited; without one (the default), the robots' clock alone.
  using Clock = std::function<int64_t()>;
  void set_clock(Clock clock) { clock_ = std::move(clock); }
  bool has_clock() const { return static_cast<bool>(clock_); }
  /// Solves stop at Ipopt's next iteration once *stop is set (null: never).
  void set_stop(const std::atomic<bool>* stop);
  /// Maps are built on a worker thread, taken at the first update() after the build (run()),
  /// instead of within update() (a replay's plans then depend on how fast the build was).
  void set_map_worker(bool worker) { map_worker_ = worker; }

  /// A measured state; refused with a status message naming the problem when it cannot be used.
  /// `received`: when it arrived, on the clock (us); without, the clock now.
  void on_state(const tandem::robot_state_t& msg);
  void on_state(const tandem::robot_state_t& msg, int64_t received);
  /// A new goal (preempting the one being worked on), solved at the next update(), or a cancel.
  void on_goal(const tandem::goal_t& msg);
  /// A message that could not be decoded: a status message names it.
  void on_bad_message(const std::string& channel, const std::string& error);
  /// Another refusal, of a kind from a fixed set (never from the message: each kind is counted
  /// for the rate limit), e.g. the daemon's "goal signature"; with `rejected_goal` a REJECTED
  /// status of that goal.
  void on_refused(const std::string& kind, const std::string& message,
                  std::optional<int64_t> rejected_goal = std::nullopt);
  /// An exception handling a message or in update(): reported, and the goal being worked on, if
  /// any, fails (the plan in force stays).
  void on_error(const std::string& what);
  /// An obstacle map (the whole map). It is built at the next update() once every robot has a
  /// state (only the newest of the maps that arrived meanwhile); a bad one is refused with a
  /// status naming the problem and the map in force stays.
  void on_map(const tandem::octomap_t& msg);
  /// A map message that could not be decoded: refused as on_map refuses a bad map.
  void on_bad_map(const std::string& error);
  /// No state has arrived for `seconds` of wall time (the robots' clock stands still without
  /// states, so only the transport can tell): a status message says so.
  void on_silence(double seconds);
  /// Runs what is due at the newest state's time: the solve of a new goal, a re-solve, the check
  /// that the goal is reached, a status message. Once after the messages that queued up, so that
  /// it works on the newest states (PlannerDaemon::spin_once).
  void update();

  int8_t state() const { return state_; }
  const ReplannerSettings& settings() const { return settings_; }
  int64_t plan_id() const { return plan_id_; }
  int64_t goal_id() const { return goal_id_; }
  /// Wall times (s) and Ipopt iterations of every re-solve and cold solve so far (a cold solve's
  /// its setup too: OcpSolution::setup_time + solve_time).
  const std::vector<double>& resolve_times() const { return resolve_times_; }
  const std::vector<int>& resolve_iterations() const { return resolve_iterations_; }
  const std::vector<double>& cold_times() const { return cold_times_; }
  int replans() const { return static_cast<int>(resolve_times_.size()); }
  /// The map in force (null: none yet), how many maps were taken, and how many plans were
  /// published because a new map arrived.
  const std::shared_ptr<const ObstacleMap>& map() const { return map_; }
  int maps() const { return maps_; }
  int map_replans() const { return map_replans_; }

 private:
  struct Measured {
    bool valid = false;
    int64_t utime = 0;
    int64_t received = 0;  ///< us, the clock's, when it arrived
    Eigen::VectorXd q, qd;
  };
  /// What the planner knows of a robot's clock, and of the states that disagree with it.
  struct RobotClock {
    bool known = false;     ///< offset learned (from a state with its receipt)
    int64_t offset = 0;     ///< us, utime - receipt: the largest of the accepted states'
    int64_t offset_at = 0;  ///< us, the receipt the offset is from (it may fall 1 ms per s)
    std::string refused;    ///< why the newest state that arrived was refused, "" if taken
    int candidates = 0;     ///< disagreeing states in a row, consistent among themselves
    int64_t candidate_offset = 0, candidate_utime = 0;
  };
  /// Refusal statuses of one kind within the current second.
  struct RateLimit {
    int64_t window = 0;  ///< us, when the second began (the clock's, else the robots')
    int sent = 0, suppressed = 0;
    std::string last;  ///< the last suppressed message, its state and goal
    int8_t state = 0;
    int64_t goal_id = 0;
  };
  struct MapBuild {
    std::shared_ptr<const ObstacleMap> map;
    std::string error;
    double ms = 0.0;
  };
  /// The goal as a problem, its starts filled in when it is solved (its id is goal_id_).
  std::string check_goal(const tandem::goal_t& msg, OcpProblem& goal) const;
  // "" when the state agrees with the robot's clock, else why not; `disagrees`: a sign of a new
  // clock (not only a state out of order).
  std::string check_time(size_t robot, const tandem::robot_state_t& msg,
                         std::optional<int64_t> received, bool& disagrees) const;
  void accept_state(size_t robot, Measured m, std::optional<int64_t> received);
  void on_state(const tandem::robot_state_t& msg, std::optional<int64_t> received);
  // A state that disagrees with its robot's clock: true when it completes a new clock.
  bool clock_candidate(size_t robot, const tandem::robot_state_t& msg,
                       std::optional<int64_t> received);
  void refuse(const std::string& kind, int8_t state, const std::string& message, int64_t goal_id);
  void flush_refusals();
  int64_t limiter_time() const;
  std::string check_fields(const tandem::robot_state_t& msg, size_t& robot, Measured& m) const;
  // Empty when every robot has a state within state_timeout of now_; else who has not.
  std::string missing_states() const;
  void solve_new_goal();
  void resolve();
  // Whether every robot's newest state is from the plan in force's time on.
  bool states_in_plan() const;
  // The starts predicted at plan time `start` from the measured tracking error at `now` (s),
  // less the tracking bands.
  void predict_starts(double now, double start, std::vector<Eigen::VectorXd>& q0,
                      std::vector<Eigen::VectorXd>& qd0) const;
  // The first knot of the plan in force at or after plan time t.
  double knot_after(double t) const;
  void start_map_build();
  void take_map(MapBuild build);
  void replan_for_map();
  void check_reached();
  void brake();
  /// Verifies a solution and builds its message (the next plan id, t = 0 at start_utime: now_ or
  /// a knot of the plan in force), which must fit a datagram; empty when it may be published.
  std::string check_plan(const OcpProblem& problem, const OcpSolution& plan, int64_t start_utime,
                         tandem::trajectory_t& msg) const;
  /// Publishes the plan as check_plan made it.
  void publish_plan(const OcpProblem& problem, const OcpSolution& plan,
                    const tandem::trajectory_t& msg);
  void status(int8_t state, const std::string& message);
  void status(int8_t state, const std::string& message, int64_t goal_id);
  void report(const std::string& message);  ///< a status in the current state

  std::vector<const description::RobotDescription*> robots_;
  ReplannerSettings settings_;
  ReplannerSink& sink_;
  OcpSolver solver_;
  OcpSolver map_solver_;  ///< map replans, so that solver_ keeps the plan in force if one fails
  OcpSolver spare_;       ///< a new goal's second guess, from the robots' homes, and more
  OcpSolver spare2_;      ///< a new goal's further guesses, two at a time
  std::vector<Measured> states_;
  std::vector<RobotClock> clocks_;
  Clock clock_;
  const std::atomic<bool>* stop_ = nullptr;  ///< set_stop: no second attempt once set
  bool map_worker_ = false;
  std::future<MapBuild> map_build_;            ///< valid while a map builds on the worker
  std::map<std::string, RateLimit> refusals_;  ///< by kind: a fixed set
  bool waiting_said_ = false;                  ///< that the goal waits for states, and when
  int64_t last_waiting_ = 0;
  int64_t now_ = 0;  ///< us: the newest state's utime
  int8_t state_ = tandem::planner_status_t::IDLE;
  int64_t goal_id_ = 0, plan_id_ = 0;
  bool pending_ = false;   ///< goal_ accepted, not yet solved
  int goal_attempts_ = 0;  ///< solves of goal_ from the robots in motion that ran out of time
  OcpProblem goal_;
  OcpSolution plan_;                              ///< the plan in force
  OcpProblem plan_problem_;                       ///< and its problem
  std::optional<tandem::octomap_t> pending_map_;  ///< the newest map not yet built
  std::shared_ptr<const ObstacleMap> map_;        ///< the map in force
  int map_attempts_ = 0;                          ///< > 0: a map replan is due, its attempt number
  int maps_ = 0, map_replans_ = 0;
  int64_t plan_start_ = 0, last_cycle_ = 0, last_status_ = 0;
  OcpSolution last_solve_;  ///< for the figures of the status messages
  std::vector<double> resolve_times_, cold_times_;
  std::vector<int> resolve_iterations_;
};

}  // namespace tandem::planner
