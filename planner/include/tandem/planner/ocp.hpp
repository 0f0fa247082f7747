#pragma once
// The paper's time-optimal OCP (eq. 12-17) for the integrator-chain model (INT, eq. 10: u = qdd)
// or the forward-dynamics model (FD, eq. 9: platform accelerations and arm torques), transcribed
// by trapezoidal direct collocation with a free final time, solved by Ipopt with an exact sparse
// constraint Jacobian and, for INT, the exact Lagrangian Hessian (FD: limited-memory): phases
// ending at TCP poses, rest at the end, the URDF position and velocity limits and the robot
// YAML's acceleration limits (INT; FD: platform accelerations and URDF efforts), sphere
// collisions (self and inter-robot) and cooperative grasps. Hermite-Simpson and multiple
// shooting build on it.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "tandem/description/robot.hpp"
#include "tandem/planner/ik.hpp"
#include "tandem/planner/shooting_integrator.hpp"

namespace tandem::planner {

class ObstacleMap;  // obstacle_map.hpp

enum class Cost {
  kTime,           ///< J1 = t_f
  kTimeAndEffort,  ///< J2 = t_f + integral of u^T Q u, Q = effort_weight * I
};

/// One robot of the problem: where it starts and the TCP poses it must pass through. Targets
/// with waypoint w are met at the end of phase w; the phases are free-time segments joined
/// continuously, and the robot is at rest at the end of the last one. Every robot needs targets
/// at every waypoint 0..P-1.
struct OcpRobot {
  const description::RobotDescription* robot = nullptr;
  Eigen::VectorXd q0;                ///< start positions, size nq, within limits
  std::vector<FrameTarget> targets;  ///< TCP poses, by waypoint
  Eigen::VectorXd qd0 = {};          ///< start velocities, size nv, within limits; empty: at rest
  /// Where the inverse kinematics of the guess starts (size nq); empty: q0, so that the guess
  /// moves the least. A replanner retries from the robot's home: a redundant robot's
  /// configuration drifts in its null space goal after goal.
  Eigen::VectorXd guess_seed = {};
};

/// How a grasp couples its holders' TCPs at every knot.
enum class GraspForm {
  /// Every other holder's TCP stays fixed in the first holder's TCP frame, position and
  /// orientation: a rigid workpiece. The default: the paper's form lets the grip line turn in
  /// the grippers (45-49 degrees measured, docs/formulation.md) at the same t_opt.
  kRigid,
  /// The paper's (16) constant TCP distance and (17) constant relative orientation.
  kPaper,
};

struct GraspHolder {
  int robot = 0;   ///< index into OcpProblem::robots
  int frame = -1;  ///< the TCP frame of that robot
};

/// TCPs that hold one workpiece from the start on: their relative poses at the start (q0) are
/// kept at every knot. Targets are given for the first holder only (with orientation); the
/// others' follow from the grasp, and their IK targets are derived for the initial guess.
struct Grasp {
  std::vector<GraspHolder> holders;  ///< at least two; the constraints relate each to the first
  /// kg; its weight is shared equally by the holders, in verification and in the FD dynamics
  double mass = 0.0;
  GraspForm form = GraspForm::kRigid;
  /// Holder h's pose in the first holder's TCP frame at offsets[h - 1]; empty: as at the start.
  /// A replanner fixes them when it takes the workpiece, so that measured states, never exactly
  /// on the grasp, do not let it drift from one plan to the next.
  std::vector<dynamics::SE3> offsets;
};

struct OcpProblem {
  std::vector<OcpRobot> robots;
  std::vector<Grasp> grasps;
  /// Occupied space (OctoMap) that every robot's self-collision spheres keep
  /// OcpSettings::obstacle_margin from at every knot after the start; none when null. Voxels the
  /// robots and their workpieces occupy at the start are not obstacles (obstacle_filter.hpp).
  std::shared_ptr<const ObstacleMap> obstacles =
      nullptr;  // initialised: {robots, grasps} stays valid
};

/// The pose of grasp holder `holder` (>= 1) in the first holder's TCP frame: what the grasp
/// keeps, its offsets or else as at the robots' starts. Throws tandem::Error for bad indices.
dynamics::SE3 grasp_offset(const OcpProblem& problem, const Grasp& grasp, size_t holder);

/// Per robot, the TCP poses inverse kinematics must reach: its own targets and those its grasps
/// derive from their first holder's (offsets as grasp_offset). The grasps must be valid.
std::vector<std::vector<FrameTarget>> inverse_kinematics_targets(const OcpProblem& problem);

/// How the OCP becomes an NLP.
enum class Transcription {
  kTrapezoidal,  ///< direct collocation (DC), trapezoidal defects
  /// DC, Hermite-Simpson (compressed: the midpoint state from the cubic through both knots,
  /// one control variable more per interval); with INT it integrates a piecewise-quadratic
  /// acceleration exactly. Not the default: slower, and its acceleration is bounded at knots
  /// and midpoints only, bulging beyond the limits between them (docs/design.md).
  kHermiteSimpson,
  /// The paper's SA: multiple shooting, a constant control per interval integrated by CVODES
  /// with sensitivities; limited-memory Hessian, one robot.
  kMultipleShooting,
};

/// The sparse symmetric indefinite solver of Ipopt's KKT systems.
enum class LinearSolver {
  kAuto,   ///< Tandem's with the exact Hessian, MUMPS with the quasi-Newton one
  kLdlt,   ///< Tandem's (tandem::kkt::SparseLdlt, through Ipopt's Pardiso interface)
  kMumps,  ///< Ipopt's MUMPS
};

/// The robots' equations of motion in the OCP.
enum class DynamicsModel {
  kIntegrator,       ///< INT (eq. 10): u = qdd for every joint
  kForwardDynamics,  ///< FD (eq. 9): platform joints by acceleration, the others by torque through
                     ///< the forward dynamics
};

/// How far a verified plan may stray from its problem and still be called solved
/// (verification_failures, verification.hpp). The defaults are the daemon's
/// (Replanner::check_plan), whose OCP keeps the knots within limit_scale = 95 % of the velocity and
/// acceleration limits and leaves the rest to what bulges between knots.
struct VerificationTolerances {
  double position = 1e-6;  ///< m or rad beyond a position limit
  /// Beyond a velocity or acceleration limit, as a fraction of it.
  double rate = 1e-6;
  /// m below collision_margin - start_overlap, every sample: a plan that starts a little inside
  /// the margin (a measured start) stays there for a while.
  double collision = 1e-6;
  /// m below obstacle_margin (ReplannerSettings::obstacle_tolerance: corners cut between knots).
  double obstacle = 0.002;
  double grasp_position = 1e-3, grasp_orientation = 1e-3;        ///< m, rad
  double terminal_position = 1e-4, terminal_orientation = 1e-3;  ///< m, rad
  /// FD only (its OCP keeps the efforts of the joints it drives by effort; INT's torques are
  /// unconstrained): beyond the effort limits, as a fraction of them (Verification::
  /// max_effort_ratio, which needs a verification with torques).
  double torque = 1e-6;
};

/// The tolerances of a plan solved at the robots' own limits (limit_scale 1, as the shipped
/// scenarios are), for `tandem solve` and the benchmarks. Between knots, velocities bulge past
/// what the knots keep and spheres cut the corners of active pairs; bench/README.md has the
/// measurements these bounds come from.
VerificationTolerances offline_tolerances();

struct OcpSettings {
  Transcription transcription = Transcription::kTrapezoidal;
  DynamicsModel model = DynamicsModel::kIntegrator;
  int intervals = 40;  ///< N per phase: P phases have P N + 1 knots
  Cost cost = Cost::kTimeAndEffort;
  /// Q = effort_weight * I (the paper's INT value; the paper uses 1e-2 with FD, where u holds
  /// torques).
  double effort_weight = 1e-8;
  double tolerance = 1e-6;  ///< Ipopt tol
  int max_iterations = 500;
  /// Ipopt's initial barrier parameter mu_init. 1e-3 rather than Ipopt's 0.1: the initial guess
  /// (inverse kinematics, bang-bang times) is close enough that a small barrier does not push
  /// it away first (about twice as fast, docs/design.md).
  double barrier_init = 1e-3;
  /// mu_init of the screening rounds after the first, which start from the last solution and
  /// its multipliers.
  double warm_barrier_init = 1e-6;
  /// mu_init of OcpSolver::resolve, which starts from the accepted solution (the fastest
  /// re-solves of `tandem bench replan`, docs/design.md).
  double resolve_barrier_init = 1e-8;
  /// MUMPS's fill-reducing ordering (Ipopt's mumps_pivot_order): 6 = QAMD, faster than Ipopt's
  /// automatic choice (METIS here) on every shipped problem (docs/design.md).
  int mumps_pivot_order = 6;
  /// Tandem's LDL^T is about 4x faster than MUMPS with the exact Hessian (bench/README.md); with
  /// the quasi-Newton one (FD, multiple shooting) MUMPS's threshold pivoting converged where a
  /// change of rounding made robot A's FD reach hit the iteration limit: kAuto keeps MUMPS there.
  LinearSolver linear_solver = LinearSolver::kAuto;
  /// CVODES settings of multiple shooting (the integration of each interval).
  ShootingSettings shooting;
  double max_final_time = 60.0;  ///< s, upper bound of t_f
  int print_level = 0;           ///< Ipopt's, 0 = silent
  /// Exact Lagrangian Hessian (true) or Ipopt's limited-memory quasi-Newton approximation. The
  /// FD model always uses the approximation, whatever this says: the exact Hessian of its
  /// defects needs second derivatives of the forward dynamics, which Tandem does not have.
  bool exact_hessian = true;
  /// Sphere self-collision constraints (11) of every robot at every knot after the start.
  bool self_collision = true;
  /// Sphere constraints between the inter-robot spheres of every pair of robots, at every knot.
  bool inter_robot_collision = true;
  double collision_margin = 0.0;  ///< m, the least distance between sphere surfaces
  /// m by which a start may come closer than the margin: a replanner's starts are measured
  /// states, which track plans that run along active sphere constraints a little inside them.
  /// Knots after the start keep the margin.
  double start_overlap = 0.0;
  /// The velocity and acceleration limits the OCP keeps at the knots, as a fraction of the
  /// robots': below 1 it leaves room for the velocities trapezoidal collocation lets bulge
  /// between knots and for tracking errors.
  double limit_scale = 1.0;
  /// rad or m the collocation knots after the start keep inside the position limits: between
  /// knots the trajectory bulges past what the knots keep.
  double position_margin = 0.0;
  /// Pairs enter the NLP where the trajectory brings them closer than this (m); a solve that
  /// brings other pairs within half of it is repeated with them, at most max_screening_rounds
  /// more times. The answer is the full problem's: every pair stays constrained where it could
  /// become active.
  /// Obstacle rows (a sphere against the occupied space at a knot) are screened alike, by their
  /// distance beyond obstacle_margin against this distance beyond collision_margin.
  double screening_distance = 0.15;
  int max_screening_rounds = 5;
  /// Ipopt iterations at most in a warm re-solve (OcpSolver::resolve): a receding-horizon cycle
  /// that needs more keeps its last plan rather than run late.
  int warm_max_iterations = 30;
  /// m, the least distance between robot spheres and occupied voxels (OcpProblem::obstacles).
  double obstacle_margin = 0.02;
  /// s: a cold solve whose intervals come out longer is solved again on a finer grid, from its
  /// solution (<= 0: no limit); so is one that verification finds violating a constraint
  /// between knots (twice the intervals), at most max_refinements times, each phase up to
  /// max_phase_intervals. Long plans keep the accuracy of short ones.
  double max_interval = 0.1;
  int max_refinements = 2;
  int max_phase_intervals = 160;
  /// What a cold solve's plan, verified at 10x the grid, must meet to be called solved (else
  /// the grid is refined, or its status is kNotVerified): offline_tolerances() for plans at the
  /// robots' own limits; replanning() sets the daemon's.
  VerificationTolerances acceptance = offline_tolerances();
  /// s per rad^2 (or m^2): J += posture_weight / 2 |q_K - home|^2 over every joint but the
  /// platform's at the last knot, home on the turns nearest the goal's; 0: none (every robot
  /// needs a home). A redundant robot's end configuration is otherwise wherever the optimum
  /// leaves it in its null space, and goal after goal it drifts there.
  double posture_weight = 0.0;
  /// Iterations without the optimality error halving after which Tandem's LDL^T is taken for
  /// stalled and MUMPS goes on from its iterate (0: never).
  int stall_window = 30;
};

/// kNotVerified: Ipopt converged, but verification between the knots found a constraint
/// violated even on the finest grid tried; the message says which.
enum class OcpStatus { kSolved, kUnreachable, kInvalidStart, kSolverFailed, kNotVerified };

struct OcpSolution {
  OcpStatus status = OcpStatus::kSolverFailed;
  std::string message;                               ///< why, in words, when not solved
  DynamicsModel model = DynamicsModel::kIntegrator;  ///< the model solved for
  int ipopt_status = 0;                              ///< Ipopt's ApplicationReturnStatus
  int iterations = 0;        ///< Ipopt iterations, summed over the screening rounds
  int collision_rows = 0;    ///< collision constraints in the last round
  int obstacle_rows = 0;     ///< of those, spheres against the obstacle map
  int screening_rounds = 0;  ///< solves run
  int refinements = 0;       ///< times the grid was refined (OcpSettings::max_interval)
  int stalls = 0;            ///< stalls of Tandem's LDL^T that MUMPS went on from
  /// OcpSolver::resolve: started from the accepted solution shifted; and on the same NLP object.
  bool warm = false, reused_nlp = false;
  double solve_time = 0.0;  ///< s, wall clock of Ipopt
  /// s, OcpSolver::solve before Ipopt: the checks, the guess's inverse kinematics and building
  /// the NLP (a cold solve takes setup_time + solve_time; a re-solve has none: 0).
  double setup_time = 0.0;
  double t_opt = 0.0;               ///< s, the sum of the phase durations
  Eigen::VectorXd phase_durations;  ///< s, one per waypoint
  Eigen::VectorXd times;            ///< knot times from 0 to t_opt, size P N + 1
  /// Per robot, (P N + 1) x nq: positions, velocities, accelerations at the knots.
  std::vector<Eigen::MatrixXd> q, qd, qdd;
  /// Per robot, (P N + 1) x nv: the controls at the knots, the accelerations with INT, with FD
  /// the platform joints' accelerations and the other joints' efforts (N m or N), joint order.
  std::vector<Eigen::MatrixXd> u;
  /// Hermite-Simpson only (else empty): per robot, P N x nq accelerations at the middle of each
  /// interval.
  std::vector<Eigen::MatrixXd> qdd_mid;
  /// The initial guess Ipopt started from (phase_durations, q, qd, qdd filled; no status), so
  /// that another solver can start from the same point.
  std::shared_ptr<const OcpSolution> guess;
};

/// Solves the OCP. Bad input (sizes, a start outside the limits or in collision, a bad grasp)
/// gives status kInvalidStart, a target that inverse kinematics cannot reach kUnreachable, both
/// before Ipopt runs.
OcpSolution solve_ocp(const OcpProblem& problem, const OcpSettings& settings = {});

/// Tunes glibc's allocator for a process that solves: MUMPS allocates and frees its work arrays
/// at every factorization, which above the mmap threshold are mapped fresh and faulted in page
/// by page; and faults in 32 MB of heap up front (the real-time practice of prefaulting), so that
/// the first solve takes no page faults of its own data (docs/design.md). Call it once, at the
/// start of main.
void keep_solver_memory_on_heap();

/// One problem solved again and again as its robots move: the receding-horizon use of the OCP
/// (collocation only). A re-solve starts from the accepted solution and its multipliers, shifted
/// by the time elapsed onto the new grid, and re-solves the same Ipopt NLP object when the
/// structure (phases, collision rows) is unchanged.
class OcpSolver {
 public:
  explicit OcpSolver(const OcpSettings& settings = {});
  ~OcpSolver();
  OcpSolver(const OcpSolver&) = delete;
  OcpSolver& operator=(const OcpSolver&) = delete;

  /// A new problem (copied; its robot descriptions must outlive the solver), solved from the
  /// initial guess as solve_ocp does, within time_budget s of wall time (<= 0: no limit). Grasp
  /// offsets are fixed here, from the starts, for every
  /// re-solve. Forgets the accepted solution.
  OcpSolution solve(const OcpProblem& problem, double time_budget = 0.0);
  /// Makes the last solution the one re-solves start from: call it for a solution that passed
  /// verification. Until a solution is accepted, resolve() refuses to run.
  void accept();
  bool has_accepted() const;
  /// Re-solves from new starts (per robot positions q0[r] and velocities qd0[r]) measured
  /// `elapsed` s after t = 0 of the accepted solution, which must lie before the end of its
  /// first phase: phases that ended before are dropped. Stops after warm_max_iterations or
  /// when `time_budget` s of wall time are spent (<= 0: no limit), with status kSolverFailed.
  /// Grid times in the result start at 0 at the new start.
  OcpSolution resolve(const std::vector<Eigen::VectorXd>& q0,
                      const std::vector<Eigen::VectorXd>& qd0, double elapsed, double time_budget);
  /// The problem of the last solve: the starts of the last re-solve, only the phases not yet
  /// done.
  const OcpProblem& problem() const;
  /// Exchanges the two solvers' problems, NLPs and accepted solutions: a replanner solves a
  /// new problem on a second solver while the first keeps the plan in force to re-solve.
  void swap(OcpSolver& other) noexcept { impl_.swap(other.impl_); }
  /// Solves stop at Ipopt's next iteration once *stop is set (a stopping daemon); null: never.
  void set_stop(const std::atomic<bool>* stop);
  /// Solves stop at Ipopt's next iteration once std::chrono::steady_clock's ticks reach
  /// *cutoff, which another thread may move (a search that has kept a plan cuts the guesses
  /// still running at its search time); null: never.
  void set_cutoff(const std::atomic<std::int64_t>* cutoff);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tandem::planner
