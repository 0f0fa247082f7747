#pragma once
// The planner daemon and the mock robots of a scenario in one process, on one memq:// LCM, in
// lockstep on the simulated clock: the robots step, the daemon handles what they published and
// answers, the robots take the answer at their next step. A run is deterministic but for the
// wall-clock deadlines of the solves; it is what `tandem demo`, its benchmark and tests drive.
#include <limits>
#include <string>
#include <vector>

#include "tandem/planner/replanner.hpp"
#include "tandem/planner/scenario.hpp"
#include "tandem/planner/verification.hpp"
#include "tandem/sim/mock_robots.hpp"
#include "tandem/sim/obstacle_script.hpp"

namespace tandem::sim {

struct ClosedLoopOptions {
  MockRobotsSettings robots = [] {
    MockRobotsSettings s;
    s.start_utime = 1'000'000;
    return s;
  }();
  planner::ReplannerSettings planner;
  double goal_time = 0.1;  ///< s of simulated time at which the scenario's goal is sent
  /// Goals sent one after the other, each when the one before is reached: odd ones the
  /// scenario's targets, even ones back to the start (a soak run).
  int goals = 1;
  /// >= 0: each goal after the first is sent this long (s of simulated time) after the start of
  /// the first plan of the one before, preempting it while the robots move; < 0: when it is
  /// reached.
  double preempt_after = -1.0;
  double timeout = 30.0;  ///< s of simulated time
  /// After a goal that FAILED, the next one is sent (a soak run counts failures); else the run
  /// ends there.
  bool keep_going = false;
  std::string log_file;  ///< every message, as an LCM log (timestamps: simulated utime)
  /// A disturbance: at impulse_time (< 0: none) robot impulse_robot's velocities get impulse.
  double impulse_time = -1.0;
  size_t impulse_robot = 0;
  Eigen::VectorXd impulse;
  /// Obstacle maps published to the daemon (a static map, a moving box) on the simulated clock;
  /// none when inactive. The daemon knows no other obstacles: a scenario's map must be here.
  ObstacleScript obstacles;
};

struct ClosedLoopResult {
  bool reached = false;  ///< every goal
  int goals_reached = 0;
  int goals_failed = 0;          ///< with keep_going
  int goals_preempted = 0;       ///< with preempt_after: sent on while the robots moved
  std::string outcome;           ///< the last status message with a text
  std::string failure;           ///< the first FAILED or REJECTED status message, if any
  double time_to_goal = 0.0;     ///< s of simulated time from the first goal to its REACHED
  std::vector<long> rss_kb;      ///< resident memory of the process when each goal was reached
  int64_t heartbeats = 0;        ///< sent by the daemon
  double wall_time = 0.0;        ///< s the run took
  int plans = 0;                 ///< trajectories published
  int largest_message = 0;       ///< bytes, of everything the daemon published
  double first_plan_wall = 0.0;  ///< s of wall time from sending the goal to the first plan
  std::vector<double> cold_times, resolve_times;  ///< s, wall time of each solve
  std::vector<int> resolve_iterations;
  std::vector<std::string> statuses;      ///< every status message with a text, in order
  std::vector<std::string> robot_errors;  ///< what the mock robots refused
  /// The executed motion (states every 10 ms) verified against the scenario's problem: limits,
  /// collisions and grasps of what the robots did, and the final pose errors.
  planner::Verification executed;
  int maps_published = 0;
  int map_replans = 0;  ///< plans the daemon published because a new map arrived
  /// The executed motion against the maps published, each stretch against the map in force then
  /// (the self filter of the scenario's start): the least sphere-voxel clearance, m (+infinity
  /// without maps), and where.
  double obstacle_clearance = std::numeric_limits<double>::infinity();
  std::string obstacle_where;
};

/// The way back: every robot's own targets replaced by its TCP poses at the start.
planner::OcpProblem return_problem(const planner::OcpProblem& problem);

/// kB resident of process `pid` (0: this one); 0 if it is gone.
long resident_kb(int pid);

/// The p-quantile (0..1) of v, nearest rank; 0 for none.
double percentile(std::vector<double> v, double p);

ClosedLoopResult run_closed_loop(const planner::Scenario& scenario,
                                 const ClosedLoopOptions& options);

}  // namespace tandem::sim
