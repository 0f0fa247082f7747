#pragma once
// Seeded random goals that are reachable by construction, for goal sweeps (tandem bench goals)
// and soaks: every goal comes with a configuration of every robot that reaches it, within the
// joint limits, collision-free (self, inter-robot, the obstacle map, with the OCP's margins) and
// above the floor, so that a goal the planner fails is the planner's failure, never the
// sampler's.
//
// - A robot that holds nothing: a random configuration, its TCPs' poses the targets.
// - Grasps (a workpiece held by several TCPs): a random workpiece pose around the scenario's
//   target (its first holder's), each holder's TCP where the grasp puts it, and every holding
//   robot's configuration found by inverse kinematics from several seeds; a pose for which no
//   combination of those configurations is collision-free is drawn again.
#include <limits>
#include <random>
#include <vector>

#include "tandem/planner/ocp.hpp"

namespace tandem::planner {

struct GoalSamplerOptions {
  unsigned seed = 1;  ///< of the std::mt19937 that draws everything
  /// Random configurations are uniform within the joint limits, except for joints whose range is
  /// wider than a turn: a revolute (or continuous) joint within +-pi of the scenario's start
  /// (every angle modulo 2 pi, without winding the joint up or down), a prismatic one within
  /// +-platform_box (m) of it. A platform on +-10 m rails drawn anywhere would make every goal a
  /// drive of metres, not the motions the robots are for.
  double platform_box = 1.0;
  /// Grasps: the workpiece's position within +-position_range (m) of the scenario's target on
  /// every world axis, its orientation turned by up to angle_range (rad) about a random axis.
  double position_range = 0.25;
  double angle_range = 30.0 * M_PI / 180.0;
  /// Grasps: inverse kinematics seeds per holding robot (its start, its home, random
  /// configurations).
  int ik_seeds = 8;
  /// m beyond the OCP's collision and obstacle margins the goal configuration keeps (0: the
  /// margins themselves, what the OCP asks at its last knot).
  double clearance = 0.0;
  /// World z (m) no sphere may reach below unless it does at the start (platform spheres bulge
  /// below the floor by design), and no TCP: without a map the OCP knows no floor. NaN: the
  /// obstacle map's floor, or 0 without a map.
  double floor = std::numeric_limits<double>::quiet_NaN();
  int max_draws = 1000;  ///< per goal; more throw tandem::Error (nothing reachable to draw)
};

struct SampledGoal {
  /// Per robot, its TCP poses (waypoint 0); a grasp's other holders have none (they follow).
  std::vector<std::vector<FrameTarget>> targets;
  /// Per robot, a configuration that meets the targets: the witness that the goal is reachable.
  std::vector<Eigen::VectorXd> configuration;
  int draws = 0;  ///< draws it took, the accepted one included
};

/// Draws rejected, by why.
struct GoalRejections {
  int inverse_kinematics = 0;  ///< grasps: no seed's inverse kinematics converged for a robot
  int collision = 0;           ///< self, inter-robot or obstacle, or a grasp's error
  int floor = 0;               ///< a sphere or TCP below the floor
};

class GoalSampler {
 public:
  /// `problem`: the scenario's (its robots, starts, targets, grasps, map), copied; its robot
  /// descriptions and map must outlive the sampler. `settings`: the margins. Throws
  /// tandem::Error for bad options or a grasp without targets or start to centre the poses on.
  GoalSampler(const OcpProblem& problem, const OcpSettings& settings,
              const GoalSamplerOptions& options = {});

  /// The next goal. Throws tandem::Error after max_draws rejected draws.
  SampledGoal next();

  const GoalRejections& rejections() const { return rejections_; }

 private:
  Eigen::VectorXd random_configuration(size_t robot);
  bool acceptable(const std::vector<Eigen::VectorXd>& q, bool count);

  OcpProblem problem_;
  OcpSettings settings_;
  GoalSamplerOptions options_;
  std::mt19937 rng_;
  GoalRejections rejections_;
  std::vector<bool> holds_;  ///< per robot: holds a workpiece
  /// Per robot and self-collision sphere, the lowest z (m) it may reach.
  std::vector<std::vector<double>> lowest_;
};

/// `problem` with each robot starting at rest at starts[r] (size nq; empty: its q0) with the
/// goal's targets, its guess from the start (guess_seed cleared).
OcpProblem with_goal(const OcpProblem& problem, const std::vector<Eigen::VectorXd>& starts,
                     const SampledGoal& goal);

}  // namespace tandem::planner
