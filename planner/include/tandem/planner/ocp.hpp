#pragma once
// The paper's time-optimal OCP (eq. 12-17) for the integrator-chain model (INT, eq. 10: u = qdd),
// transcribed by trapezoidal direct collocation with a free final time, solved by Ipopt with an
// exact sparse constraint Jacobian. This first transcription covers one phase per robot ending at
// terminal TCP poses with zero velocity, within the URDF position and velocity limits and the
// robot YAML's acceleration limits; collisions, cooperation, Hermite-Simpson, FD and multiple
// shooting build on it.
#include <string>
#include <vector>

#include "tandem/description/robot.hpp"
#include "tandem/planner/ik.hpp"

namespace tandem::planner {

enum class Cost {
  kTime,           ///< J1 = t_f
  kTimeAndEffort,  ///< J2 = t_f + integral of u^T Q u, Q = effort_weight * I
};

/// One robot of the problem: where it starts (at rest) and the TCP poses it must pass through.
/// Targets with waypoint w are met at the end of phase w; the phases are free-time segments
/// joined continuously, and the robot is at rest at the end of the last one. Every robot needs
/// targets at every waypoint 0..P-1.
struct OcpRobot {
  const description::RobotDescription* robot = nullptr;
  Eigen::VectorXd q0;                ///< start positions, size nq, within limits
  std::vector<FrameTarget> targets;  ///< TCP poses, by waypoint
};

struct OcpSettings {
  int intervals = 40;  ///< N per phase: P phases have P N + 1 knots
  Cost cost = Cost::kTimeAndEffort;
  double effort_weight = 1e-8;  ///< Q = effort_weight * I (the paper's INT value)
  double tolerance = 1e-6;      ///< Ipopt tol
  int max_iterations = 500;
  /// Ipopt's initial barrier parameter mu_init. 1e-3 rather than Ipopt's 0.1: the initial guess
  /// (inverse kinematics, bang-bang times) is close enough that a small barrier does not push
  /// it away first. Measured: robot A point-to-point 136 -> 67 ms, waypoints 1112 -> 486 ms,
  /// two robots 1824 -> 825 ms, t_opt equal to 1e-5 relative.
  double barrier_init = 1e-3;
  double max_final_time = 60.0;  ///< s, upper bound of t_f
  int print_level = 0;           ///< Ipopt's, 0 = silent
  /// Exact Lagrangian Hessian (true) or Ipopt's limited-memory quasi-Newton approximation.
  bool exact_hessian = true;
  /// Sphere self-collision constraints (11) of every robot at every knot after the start.
  bool self_collision = true;
  /// Sphere constraints between the inter-robot spheres of every pair of robots, at every knot.
  bool inter_robot_collision = true;
  double collision_margin = 0.0;  ///< m, the least distance between sphere surfaces
  /// Pairs enter the NLP where the trajectory brings them closer than this (m); a solve that
  /// brings other pairs within half of it is repeated with them, at most max_screening_rounds
  /// more times. The answer is the full problem's: every pair stays constrained where it could
  /// become active.
  double screening_distance = 0.15;
  int max_screening_rounds = 5;
};

enum class OcpStatus { kSolved, kUnreachable, kInvalidStart, kSolverFailed };

struct OcpSolution {
  OcpStatus status = OcpStatus::kSolverFailed;
  std::string message;              ///< why, in words, when not solved
  int ipopt_status = 0;             ///< Ipopt's ApplicationReturnStatus
  int iterations = 0;               ///< Ipopt iterations, summed over the screening rounds
  int collision_rows = 0;           ///< collision constraints in the last round
  int screening_rounds = 0;         ///< solves run
  double solve_time = 0.0;          ///< s, wall clock of Ipopt
  double t_opt = 0.0;               ///< s, the sum of the phase durations
  Eigen::VectorXd phase_durations;  ///< s, one per waypoint
  Eigen::VectorXd times;            ///< knot times from 0 to t_opt, size P N + 1
  /// Per robot, (P N + 1) x nq: positions, velocities, accelerations at the knots.
  std::vector<Eigen::MatrixXd> q, qd, qdd;
};

/// Solves the OCP. Bad input (sizes, a start outside the limits) gives status kInvalidStart, a
/// target that inverse kinematics cannot reach kUnreachable, both before Ipopt runs.
OcpSolution solve_ocp(const std::vector<OcpRobot>& robots, const OcpSettings& settings = {});

}  // namespace tandem::planner
