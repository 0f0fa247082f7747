#pragma once
// Inverse kinematics for initial guesses: damped least squares on the TCP poses of one robot,
// within joint limits, from several seeds. It also decides reachability before any OCP is built,
// so that a goal outside the workspace is reported in milliseconds instead of Ipopt failing
// slowly.
#include <limits>
#include <vector>

#include "tandem/description/robot.hpp"
#include "tandem/dynamics/collision.hpp"
#include "tandem/dynamics/workspace.hpp"
#include "tandem/planner/obstacle_map.hpp"

namespace tandem::planner {

/// A desired world pose of one frame (a TCP).
struct FrameTarget {
  int frame = -1;
  dynamics::SE3 pose;
  bool orientation = true;  ///< false: only the position is prescribed
  int waypoint = 0;         ///< in an OCP: reached at the end of phase `waypoint` (0 = first)
};

struct IkOptions {
  int max_iterations = 200;
  int restarts = 8;                     ///< random seeds tried after the given one
  double position_tolerance = 1e-6;     ///< m
  double orientation_tolerance = 1e-6;  ///< rad
  double damping = 1e-3;                ///< Levenberg-Marquardt damping (m or rad)^2
  unsigned seed = 1;                    ///< for the random restarts
  /// Per joint (size nv), how much moving it costs against the others in the damping: a
  /// redundant robot then moves the cheap joints. Empty: all alike.
  Eigen::VectorXd joint_weights;
  /// Collision-aware: the robot's self pairs (of these groups) and its inter-robot spheres
  /// against `world_spheres` are kept `clearance` apart by rows of the least squares that act
  /// where a pair comes closer; a solution whose spheres overlap has not converged. Null: no
  /// collisions. A guess through the robot itself sent Ipopt to a 12 s local optimum where a
  /// 2 s motion exists.
  const dynamics::CollisionModel* collision = nullptr;
  bool self_collision = true;                   ///< false: only the inter-robot and obstacle rows
  std::vector<dynamics::Sphere> world_spheres;  ///< centres in world coordinates
  /// Occupied space that the robot's self-collision spheres keep obstacle_margin from (null:
  /// none); the clearance is counted beyond that margin.
  const ObstacleMap* obstacles = nullptr;
  double obstacle_margin = 0.0;  ///< m
  double clearance = 0.02;       ///< m
};

struct IkResult {
  Eigen::VectorXd q;
  bool converged = false;
  double position_error = 0.0;     ///< worst over the targets, m
  double orientation_error = 0.0;  ///< worst over the targets, rad
  int iterations = 0;              ///< total over the seeds tried
  /// With IkOptions::collision: the least distance between the checked spheres, m (+inf
  /// without).
  double clearance = std::numeric_limits<double>::infinity();
};

/// Joint positions that put every target frame at its pose, starting from q_seed (size nq) and,
/// if that fails, from random configurations within the limits. Positions stay within the
/// joint limits. Not converged means: no seed reached the tolerances, or with collisions none
/// did collision-free (the closest is returned).
IkResult solve_ik(const dynamics::Model& model, dynamics::Workspace& ws,
                  const std::vector<FrameTarget>& targets, const Eigen::VectorXd& q_seed,
                  const IkOptions& options = {});

/// Rotation error as a rotation vector (axis * angle, world axes) that takes R to R_target.
Eigen::Vector3d rotation_error(const Eigen::Matrix3d& R, const Eigen::Matrix3d& R_target);

}  // namespace tandem::planner
