#pragma once
// Inverse kinematics of a problem's robots, collision-aware: the configurations an initial guess
// heads for, and the verdict that a goal cannot be reached at all by the group, said as such
// rather than as the solver's failure.
#include <string>
#include <vector>

#include "tandem/planner/ik.hpp"
#include "tandem/planner/ocp.hpp"

namespace tandem::planner {

/// Inverse kinematics that moves the joints quick to move: a joint's step costs 1 / its
/// acceleration limit, so a redundant robot reaches with its arm rather than its platform, as
/// the time-optimal motion does.
IkOptions guess_ik_options(const description::RobotDescription& robot);

/// q with each joint that turns a full circle or more within its limits moved by whole turns as
/// near to `reference` as the limits allow: a goal's configuration is then the one of least
/// motion, and robots do not wind up towards their limits goal after goal.
Eigen::VectorXd nearest_turns(const dynamics::Model& model, Eigen::VectorXd q,
                              const Eigen::VectorXd& reference);

/// Appends the inter-robot spheres of `robot` at q, in world coordinates.
void add_world_spheres(const description::RobotDescription& robot, const Eigen::VectorXd& q,
                       std::vector<dynamics::Sphere>& out);

/// The guess's inverse kinematics from `seed`: collision-aware (the robot's self pairs,
/// `world` spheres, the obstacle map with settings.obstacle_margin), full turns nearest the
/// seed. Without a collision-free solution from the seed, one that collides, from it or random
/// restarts (Ipopt moves it out).
IkResult guess_ik(const description::RobotDescription& robot, const OcpSettings& settings,
                  const ObstacleMap* obstacles, dynamics::Workspace& ws,
                  const std::vector<FrameTarget>& targets, const Eigen::VectorXd& seed,
                  std::vector<dynamics::Sphere> world);

/// Whether the group can be at the problem's targets at all: at every waypoint, a configuration
/// of every robot at its own targets and those its grasps derive, free of its own spheres, of
/// the robots before it there and of the obstacle map, found by collision-aware inverse
/// kinematics from its start, its home and `seeds` random seeds. "" when every waypoint has
/// one; else "unreachable: " and why (the robot, the waypoint, how far the closest
/// configuration found stays from its targets, or that it only reaches them in collision). The
/// problem must be valid (solve_ocp checks it).
std::string unreachable_reason(const OcpProblem& problem, const OcpSettings& settings,
                               int seeds = 8);

}  // namespace tandem::planner
