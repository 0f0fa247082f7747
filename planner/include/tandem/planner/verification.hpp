#pragma once
// Checking a solution after every solve, between the knots too: the trajectory is resampled
// (default 10x finer than the grid) with the interpolants of the transcription, and the worst
// violation of every constraint family is reported with where it happens, together with the
// joint torques that the motion needs (RNEA) against the URDF effort limits.
#include <limits>
#include <string>
#include <vector>

#include "tandem/planner/ocp.hpp"

namespace tandem::planner {

struct Verification {
  double max_bound_violation = 0.0;  ///< worst excess over a position, velocity or acceleration
                                     ///< limit (m, rad, /s, /s^2; <= 0 means within)
  std::string bound_where;           ///< "robot_a joint elbow velocity at t = 0.31 s"
  /// The bounds again by kind, for a verdict (verification_failure): positions by their excess,
  /// m or rad; velocities and accelerations by their excess as a fraction of the limit, since
  /// between knots trapezoidal collocation lets a velocity bulge by up to h |du| / 8 (h the
  /// interval, du the change of acceleration over it), a share of the limit whatever its size.
  double max_position_excess = 0.0;  ///< <= 0 means within
  std::string position_where;
  double max_rate_excess = 0.0;       ///< (|qd| - limit) / limit or (|qdd| - limit) / limit
  double rate_limit = 0.0;            ///< the limit of that joint and kind (m/s, rad/s, /s^2)
  std::string rate_where;             ///< "robot_a joint elbow velocity at t = 0.31 s"
  double min_collision_distance = 0;  ///< smallest sphere-surface distance, m: self pairs of
                                      ///< each robot and inter-robot pairs
  std::string collision_where;        ///< "robot_a wrist/platform at t = 0.20 s"
  /// Obstacles (OcpProblem::obstacles): the least distance between a robot's self-collision
  /// sphere and an occupied leaf of the octree itself (at the map's resolution; the floor and the
  /// robots' own voxels at the start left out, as in the OCP), m; +infinity without a map, or when
  /// no voxel comes within kObstacleReach of a sphere.
  double min_obstacle_clearance = std::numeric_limits<double>::infinity();
  std::string obstacle_where;     ///< "robot_a wrist and the voxel at (1.2, 0.4, 0.8) at t = 0.4 s"
  double max_torque_ratio = 0.0;  ///< max |tau| / effort limit over joints and samples, the
                                  ///< workpieces' weight included
  std::string torque_where;
  /// FD: the same over the joints its model drives by effort (not the platform joints, which
  /// it drives by acceleration): what its OCP keeps within the effort limits. 0 with INT.
  double max_effort_ratio = 0.0;
  std::string effort_where;
  /// Largest workpiece mass (kg) the motion could carry within the effort limits, its weight
  /// shared equally by the holders of a grasp, or without grasps by each robot's TCPs (the
  /// paper's payload figure); infinity if unbounded.
  double max_payload = 0.0;
  std::string payload_where;  ///< the joint and time that limit it
  /// Length of every TCP's path (robots in order, each robot's TCPs in order), m: how much the
  /// motion detours (J1 against J2).
  std::vector<double> tcp_path_lengths;
  /// Worst over the targets, each at the knot that ends its phase: m and rad.
  double terminal_position_error = 0.0;
  double terminal_orientation_error = 0.0;
  /// Cooperative error: worst over grasp holders and samples of the drift from the grasp's
  /// relative pose (position in the first holder's frame, m, or distance for the paper's form;
  /// relative rotation, rad).
  double max_grasp_position_error = 0.0;
  double max_grasp_orientation_error = 0.0;
  std::string grasp_where;
  int samples = 0;  ///< time samples checked
};

/// One criterion a plan fails.
struct VerificationFailure {
  /// "bounds" (positions, velocities, accelerations), "collision", "obstacle", "grasp",
  /// "target" or "torque"
  std::string check;
  std::string words;  ///< "robot_a joint elbow velocity at t = 3.1 s beyond its limit by 0.02 ..."
};

/// The criteria `v` (a verification of a plan of `problem` solved with `settings`) fails, in
/// that order; empty when the plan may be called solved.
std::vector<VerificationFailure> verification_failures(const OcpProblem& problem,
                                                       const OcpSettings& settings,
                                                       const Verification& v,
                                                       const VerificationTolerances& tolerances);

/// "" when the plan may be called solved, else "verification: " and every failure's words,
/// separated by "; ".
std::string verification_failure(const OcpProblem& problem, const OcpSettings& settings,
                                 const Verification& v, const VerificationTolerances& tolerances);

/// m beyond a sphere's surface within which verification looks for occupied voxels.
inline constexpr double kObstacleReach = 0.3;

/// Verifies `solution` of `problem` at `resample` points per interval. `torques` false leaves out
/// the torques and the payload (max_torque_ratio 0, max_payload infinity): the constraints alone,
/// as the daemon checks every plan before it publishes it (a third of the time for robot B).
Verification verify(const OcpProblem& problem, const OcpSolution& solution, int resample = 10,
                    bool torques = true);

/// What robots did, as opposed to what was planned: per robot, states sampled at the same
/// instants, `period` s apart (q[r][k], qd[r][k]; no accelerations: unchecked), verified against
/// the problem's limits, collisions and grasps, and the end against the targets of its last
/// waypoint.
Verification verify_motion(const OcpProblem& problem, double period,
                           const std::vector<std::vector<Eigen::VectorXd>>& q,
                           const std::vector<std::vector<Eigen::VectorXd>>& qd);

/// The robots standing at q (per robot, size nq) checked as a plan at rest there would be: within
/// the limits, the sphere distances (self and inter-robot), the obstacle clearance, the grasps'
/// error against their offsets (those of `problem`: as at its starts unless given). Targets are
/// not checked. Throws tandem::Error for wrong sizes.
Verification verify_configuration(const OcpProblem& problem, const std::vector<Eigen::VectorXd>& q);

/// The transcription's interpolant at time t (s, within [0, t_opt]): positions, velocities and
/// accelerations of robot r. Trapezoidal: accelerations linear between knots, velocities their
/// integral, positions the cubic Hermite of the knot positions and velocities. Hermite-Simpson:
/// accelerations quadratic through the knots and the midpoint, integrated exactly.
void interpolate(const OcpSolution& solution, size_t robot, double t, Eigen::VectorXd& q,
                 Eigen::VectorXd& qd, Eigen::VectorXd& qdd);

}  // namespace tandem::planner
