#include "tandem/planner/ocp.hpp"

#include "tandem/planner/ocp_nlp.hpp"

#include <malloc.h>
#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iterator>
#include <limits>
#include <mutex>

#include "nlp_shared.hpp"
#include "ocp/collocation_nlp.hpp"
#include "ocp_setup.hpp"
#include "shooting_nlp.hpp"
#include "tandem/dynamics/error.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "tandem/kkt/ldlt.hpp"
#include "tandem/planner/reachability.hpp"
#include "tandem/planner/verification.hpp"

namespace tandem::planner {

using Ipopt::Number;

Ipopt::SmartPtr<Ipopt::TNLP> make_ocp_nlp(const OcpProblem& problem, const OcpSettings& settings,
                                          std::vector<double>& guess, std::string& error,
                                          double screening) {
  OcpSolution failed;
  Ipopt::SmartPtr<internal::CollocationNlp> nlp =
      internal::prepare_nlp(problem, settings, guess, failed);
  error = failed.message;
  if (!Ipopt::IsValid(nlp)) return nullptr;
  if (settings.transcription == Transcription::kMultipleShooting)
    return internal::make_shooting_nlp(problem, settings, nlp->trajectory(guess.data()), guess);
  nlp->set_active(nlp->close_pairs(guess.data(), screening));
  return nlp;
}

namespace {

using Row = internal::CollocationNlp::CollisionRow;

std::chrono::steady_clock::time_point deadline_after(std::chrono::steady_clock::time_point start,
                                                     double budget) {
  if (budget <= 0.0) return std::chrono::steady_clock::time_point::max();
  return start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                     std::chrono::duration<double>(budget));
}

bool succeeded(Ipopt::ApplicationReturnStatus status) {
  return status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
}

// A start at a previous solution with its multipliers (warm), or at the guess: Ipopt's pushes
// away from the bounds and a large barrier parameter would throw a warm start away.
void set_start_options(Ipopt::IpoptApplication& app, const OcpSettings& settings, bool warm,
                       int max_iterations, double warm_mu) {
  app.Options()->SetStringValue("warm_start_init_point", warm ? "yes" : "no");
  app.Options()->SetNumericValue("warm_start_bound_push", 1e-9);
  app.Options()->SetNumericValue("warm_start_slack_bound_push", 1e-9);
  app.Options()->SetNumericValue("warm_start_mult_bound_push", 1e-9);
  app.Options()->SetNumericValue("mu_init", warm ? warm_mu : settings.barrier_init);
  app.Options()->SetIntegerValue("max_iter", max_iterations);
}

// Tandem's LDL^T with the exact Hessian, MUMPS with the quasi-Newton one (FD, multiple
// shooting: shooting_nlp.cpp), unless told.
bool uses_ldlt(const OcpSettings& settings) {
  const bool exact = settings.exact_hessian && settings.model != DynamicsModel::kForwardDynamics;
  const bool quasi_newton = !exact || settings.transcription == Transcription::kMultipleShooting;
  return settings.linear_solver == LinearSolver::kLdlt ||
         (settings.linear_solver == LinearSolver::kAuto && !quasi_newton);
}

Ipopt::SmartPtr<Ipopt::IpoptApplication> make_application(const OcpSettings& settings) {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetIntegerValue("print_level", settings.print_level);
  app->Options()->SetNumericValue("tol", settings.tolerance);
  app->Options()->SetIntegerValue("mumps_pivot_order", settings.mumps_pivot_order);
  // Iterative refinement only when a solve's residual asks for it (Ipopt's default is at least
  // one step, i.e. an extra back-solve every time): robot A's Table I targets took 20 % less
  // CPU with the same iterations and t_opt, and so did the other scenarios.
  app->Options()->SetIntegerValue("min_refinement_steps", 0);
  // FD has no exact Hessian (second derivatives of the dynamics): always limited-memory.
  const bool exact = settings.exact_hessian && settings.model != DynamicsModel::kForwardDynamics;
  app->Options()->SetStringValue("hessian_approximation", exact ? "exact" : "limited-memory");
  // Multiple shooting's limited-memory Hessian can stall on a plateau just above tol: Table I's
  // SA+INT+J1 target 5 sat at dual infeasibility 3.8e-6 (tol 1e-6) with the objective moving by
  // 1e-8 per 200 iterations until max_iter 3000. Ten times tol, held for Ipopt's 15 acceptable
  // iterations, ends it there (55 iterations, the same t_opt); the other nine are unchanged.
  if (settings.transcription == Transcription::kMultipleShooting)
    app->Options()->SetNumericValue("acceptable_tol", 10.0 * settings.tolerance);
  const bool ldlt = uses_ldlt(settings);
  app->Options()->SetStringValue("linear_solver", ldlt ? kkt::ipopt_linear_solver() : "mumps");
  // With Tandem's factorization, the constraint rows regularized (-delta_c) in every iteration,
  // not only once a singular matrix is found: the cooperative grasps' constraint Jacobian is of
  // lower rank (redundant rows), which static pivoting leaves to perturbed pivots of the wrong
  // sign and Ipopt then to Hessian regularization, iteration after iteration (the panel: 91
  // iterations, 1.6 s; with this, 24-25 iterations, 0.25-0.4 s; robot A's the same).
  app->Options()->SetStringValue("perturb_always_cd", ldlt ? "yes" : "no");
  // By default MUMPS's analysis permutes the KKT matrix by a maximum-weight matching (MC64); on
  // these (INT, exact Hessian) it cost time and bought nothing. Without it (tandem bench table1,
  // casadi/compare.py): the cooperative panel's cold solve 732 -> 513 ms and its analysis
  // 20 -> 3 ms, the same iterations; robot A's rows alike (+-5 %). The FD rows were mixed.
  if (exact) app->Options()->SetIntegerValue("mumps_permuting_scaling", 0);
  if (app->Initialize() != Ipopt::Solve_Succeeded) throw Error("Ipopt could not be initialised");
  return app;
}

// MUMPS (Debian's sequential build) keeps global state: two factorizations at once, on two
// threads' solvers, ended the process in DMUMPS_LOAD_INIT. Every Ipopt run that may factorize
// with it holds this.
std::mutex& mumps_mutex() {
  static std::mutex m;
  return m;
}

}  // namespace

struct OcpSolver::Impl {
  OcpSettings settings;
  OcpProblem problem;  ///< the NLP refers to it
  Ipopt::SmartPtr<internal::CollocationNlp> nlp;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  /// With Tandem's LDL^T: MUMPS, made at the first stall, to go on from where it stalled.
  Ipopt::SmartPtr<Ipopt::IpoptApplication> fallback;
  bool ldlt = false;    ///< app factorizes with Tandem's LDL^T
  bool solved = false;  ///< the last solve succeeded
  bool seen = false;    ///< Ipopt has solved the NLP object with its current rows
  // The accepted solve: where re-solves start, its problem and IK configurations, and how many
  // of its phases the current NLP has dropped.
  std::unique_ptr<const internal::CollocationNlp::Snapshot> accepted;
  OcpProblem accepted_problem;
  std::vector<std::vector<Eigen::VectorXd>> accepted_q_goal;
  int dropped = 0;
  int stalls = 0;                           ///< of the last solve, each continued by MUMPS
  const std::atomic<bool>* stop = nullptr;  ///< set_stop
  const std::atomic<std::int64_t>* cutoff = nullptr;  ///< set_cutoff

  // One Ipopt run of the NLP as it is; a stall of Tandem's LDL^T goes on with MUMPS from the
  // iterate it stalled at, with its multipliers.
  Ipopt::ApplicationReturnStatus optimize(bool reuse, int max_iterations, int& iterations) {
    nlp->stall_window = ldlt ? settings.stall_window : 0;
    nlp->stalled = false;
    Ipopt::ApplicationReturnStatus status;
    {
      std::unique_lock<std::mutex> lock(mumps_mutex(), std::defer_lock);
      if (!ldlt) lock.lock();
      status = reuse ? app->ReOptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(nlp))
                     : app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(nlp));
    }
    iterations += Ipopt::IsValid(app->Statistics()) ? app->Statistics()->IterationCount() : 0;
    if (status != Ipopt::User_Requested_Stop || !nlp->stalled) return status;
    ++stalls;
    if (!Ipopt::IsValid(fallback)) {
      OcpSettings mumps = settings;
      mumps.linear_solver = LinearSolver::kMumps;
      fallback = make_application(mumps);
    }
    nlp->start_from_last_solve();
    nlp->stall_window = 0;
    set_start_options(*fallback, settings, true, max_iterations, settings.warm_barrier_init);
    {
      const std::lock_guard<std::mutex> lock(mumps_mutex());
      status = fallback->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(nlp));
    }
    iterations +=
        Ipopt::IsValid(fallback->Statistics()) ? fallback->Statistics()->IterationCount() : 0;
    // The next screening round or re-solve starts on app again, which has not seen these rows.
    seen = false;
    return status;
  }

  // Collision screening: solves with the rows `active` (the NLP's already), then adds every pair
  // the solution brings close and solves again from there, until no pair is missing. `reuse`:
  // Ipopt has seen the NLP with these rows, so it re-solves the same object without rebuilding
  // its structures.
  Ipopt::ApplicationReturnStatus solve_screened(std::vector<Row>& active, bool reuse,
                                                int max_iterations, int& iterations, int& rounds) {
    Ipopt::ApplicationReturnStatus status = Ipopt::Internal_Error;
    iterations = 0;
    for (rounds = 0;; ++rounds) {
      if (rounds > 0) nlp->set_active(active);
      status = optimize(rounds == 0 && reuse, max_iterations, iterations);
      if (!succeeded(status) || rounds >= settings.max_screening_rounds) break;
      std::vector<Row> close = nlp->close_pairs(
          nlp->x_solution.data(), settings.collision_margin + 0.5 * settings.screening_distance);
      std::vector<Row> missing;
      std::set_difference(close.begin(), close.end(), active.begin(), active.end(),
                          std::back_inserter(missing));
      if (missing.empty()) break;
      // Pairs the solution passes through (robot A's wrist 0.16 m into its shoulder: from the
      // solution with its multipliers and a barrier of 1e-6, 470 iterations of restoration)
      // are solved for from the solution afresh, at the cold barrier; pairs it only came near,
      // warm.
      const bool through = nlp->least_clearance(missing, nlp->x_solution.data()) < -1e-3;
      std::vector<Row> merged;
      std::set_union(active.begin(), active.end(), missing.begin(), missing.end(),
                     std::back_inserter(merged));
      active = std::move(merged);
      nlp->start_from_last_solve();
      set_start_options(*app, settings, !through, max_iterations, settings.warm_barrier_init);
    }
    return status;
  }

  // A solved cold solve verified between its knots; where the grid is too coarse for the motion
  // (an interval longer than max_interval, or a violation between knots), solved again on a
  // finer one from the solution, until it verifies or max_refinements are spent. A solution
  // that does not verify is not solved.
  void verify_and_refine(OcpSolution& solution, std::chrono::steady_clock::time_point start) {
    double last_excess = std::numeric_limits<double>::infinity();
    for (int round = 0;; ++round) {
      const Verification v = verify(problem, solution, 10, fd());
      const std::string failure = verification_failure(problem, settings, v, settings.acceptance);
      const std::vector<int> intervals = nlp->phase_intervals();
      std::vector<int> wanted = intervals;
      // Refined where it helps: velocities that ring between knots do not shrink with the
      // intervals, so a refinement that did not cut the rate excess by a quarter is the last.
      // Not FD: its torque-driven joints ring at any grid (robot A's wrist at J1: 25 % beyond its
      // velocity limit on 160 intervals) and its quasi-Newton solves grow with the grid (the
      // panel on 40 intervals: 500 iterations, 49 s); nor Hermite-Simpson, whose midpoint
      // controls are not carried to a finer grid.
      const bool ringing =
          v.max_rate_excess > settings.acceptance.rate && v.max_rate_excess > 0.75 * last_excess;
      last_excess = v.max_rate_excess;
      for (size_t p = 0; p < wanted.size() && !ringing && !hs() && !fd(); ++p) {
        const double duration = solution.phase_durations[static_cast<Eigen::Index>(p)];
        if (settings.max_interval > 0.0)
          wanted[p] = std::max(
              wanted[p], static_cast<int>(std::ceil(duration / settings.max_interval - 1e-9)));
        if (!failure.empty()) wanted[p] = std::max(wanted[p], 2 * intervals[p]);
        wanted[p] = std::min(wanted[p], std::max(intervals[p], settings.max_phase_intervals));
      }
      if (wanted == intervals || round >= settings.max_refinements) {
        if (!failure.empty()) reject(solution, failure);
        return;
      }
      const internal::CollocationNlp::Snapshot coarse = nlp->snapshot();
      Ipopt::SmartPtr<internal::CollocationNlp> coarse_nlp = nlp;
      nlp =
          new internal::CollocationNlp(problem, settings, coarse_nlp->q_goal(),
                                       std::vector<Eigen::MatrixXd>(problem.robots.size()), wanted);
      nlp->deadline = coarse_nlp->deadline;
      nlp->stop = stop;
      nlp->cutoff = cutoff;
      std::vector<Row> active = nlp->shift_from(coarse, 0.0, 0, /*refine=*/true);
      std::vector<Row> close = nlp->close_pairs(nlp->x_start.data(), settings.screening_distance);
      std::vector<Row> merged;
      std::set_union(active.begin(), active.end(), close.begin(), close.end(),
                     std::back_inserter(merged));
      nlp->set_active(merged);
      set_start_options(*app, settings, true, settings.max_iterations, settings.warm_barrier_init);
      int iterations = 0, rounds = 0;
      const Ipopt::ApplicationReturnStatus status =
          solve_screened(merged, false, settings.max_iterations, iterations, rounds);
      OcpSolution fine = finish(status, start, solution.iterations + iterations, rounds);
      if (fine.status != OcpStatus::kSolved) {
        // The coarse solution stays, solved if it verified.
        nlp = coarse_nlp;
        seen = false;
        solved = failure.empty();
        if (!solved) reject(solution, failure + "; on a finer grid: " + fine.message);
        return;
      }
      fine.setup_time = solution.setup_time;
      fine.guess = solution.guess;
      fine.refinements = round + 1;
      solution = std::move(fine);
    }
  }

  void reject(OcpSolution& solution, const std::string& why) {
    solved = false;
    solution.status = OcpStatus::kNotVerified;
    solution.message = why;
  }

  bool fd() const { return settings.model == DynamicsModel::kForwardDynamics; }
  bool hs() const { return settings.transcription == Transcription::kHermiteSimpson; }

  OcpSolution finish(Ipopt::ApplicationReturnStatus status,
                     std::chrono::steady_clock::time_point start, int iterations, int rounds) {
    OcpSolution solution = nlp->solution;
    solution.solve_time =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    solution.ipopt_status = static_cast<int>(status);
    solution.iterations = iterations;
    solution.collision_rows = static_cast<int>(nlp->active().size());
    solution.obstacle_rows = nlp->obstacle_rows(nlp->active());
    solution.screening_rounds = rounds + 1;
    solution.stalls = stalls;
    solved = succeeded(status);
    seen = true;
    solution.status = solved ? OcpStatus::kSolved : OcpStatus::kSolverFailed;
    if (status == Ipopt::User_Requested_Stop)
      solution.message = stop && stop->load() ? "stopped (the planner is stopping)"
                         : nlp->cut_off()     ? "cut off (the search had its plan)"
                                              : "out of time (Ipopt stopped at the deadline)";
    else if (!solved)
      solution.message = "Ipopt returned status " + std::to_string(static_cast<int>(status));
    return solution;
  }
};

OcpSolver::OcpSolver(const OcpSettings& settings) : impl_(std::make_unique<Impl>()) {
  impl_->settings = settings;
  impl_->app = make_application(settings);
  impl_->ldlt = uses_ldlt(settings);
}

// Ipopt frees its MUMPS instances with the application, which touches MUMPS's global state.
OcpSolver::~OcpSolver() {
  const std::lock_guard<std::mutex> lock(mumps_mutex());
  impl_.reset();
}

void OcpSolver::set_stop(const std::atomic<bool>* stop) {
  impl_->stop = stop;
}

void OcpSolver::set_cutoff(const std::atomic<std::int64_t>* cutoff) {
  impl_->cutoff = cutoff;
}

OcpSolution OcpSolver::solve(const OcpProblem& problem, double time_budget) {
  Impl& s = *impl_;
  s.accepted.reset();
  s.solved = s.seen = false;
  s.nlp = nullptr;
  s.problem = problem;
  OcpSolution failed;
  std::vector<Number> guess;
  const auto setup = std::chrono::steady_clock::now();
  s.nlp = internal::prepare_nlp(s.problem, s.settings, guess, failed);
  if (!Ipopt::IsValid(s.nlp)) return failed;
  for (Grasp& g : s.problem.grasps)
    if (g.offsets.empty())
      for (size_t h = 1; h < g.holders.size(); ++h)
        g.offsets.push_back(grasp_offset(s.problem, g, h));
  set_start_options(*s.app, s.settings, false, s.settings.max_iterations, 0.0);
  const double setup_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - setup).count();
  // The budget covers the setup too: a goal of many waypoints spends it on inverse kinematics.
  if (time_budget > 0.0 && setup_time >= time_budget) {
    failed.status = OcpStatus::kSolverFailed;
    failed.message = "out of time: the setup (inverse kinematics, the NLP) took " +
                     std::to_string(setup_time) + " s of the " + std::to_string(time_budget) +
                     " s budget";
    failed.setup_time = setup_time;
    return failed;
  }
  // The collocation NLP above gave the checks, the inverse kinematics and the guess.
  if (s.settings.transcription == Transcription::kMultipleShooting) {
    std::unique_lock<std::mutex> lock(mumps_mutex(), std::defer_lock);
    if (!s.ldlt) lock.lock();
    OcpSolution solution =
        internal::solve_shooting(s.problem, s.settings, s.nlp->trajectory(guess.data()), *s.app);
    solution.setup_time = setup_time;
    return solution;
  }
  const auto start = std::chrono::steady_clock::now();
  std::vector<Row> active = s.nlp->close_pairs(guess.data(), s.settings.screening_distance);
  s.nlp->set_active(active);
  int iterations = 0, rounds = 0;
  s.nlp->deadline = deadline_after(setup, time_budget);
  s.nlp->stop = s.stop;
  s.nlp->cutoff = s.cutoff;
  s.stalls = 0;
  const Ipopt::ApplicationReturnStatus status =
      s.solve_screened(active, false, s.settings.max_iterations, iterations, rounds);
  OcpSolution solution = s.finish(status, start, iterations, rounds);
  solution.setup_time = setup_time;
  solution.guess = std::make_shared<const OcpSolution>(s.nlp->trajectory(guess.data()));
  if (solution.status == OcpStatus::kSolved) s.verify_and_refine(solution, start);
  // A failure is said as unreachable when no collision-free configuration at the targets is
  // found at all: no solver could do better. Not for a guess cut off: its search has a plan.
  if (solution.status == OcpStatus::kSolverFailed && !s.nlp->cut_off()) {
    const std::string why = unreachable_reason(s.problem, s.settings);
    if (!why.empty()) {
      solution.status = OcpStatus::kUnreachable;
      solution.message = why + " (" + solution.message + ")";
    }
  }
  // From the first Ipopt run to here: refinement, verification and the reachability check too.
  solution.solve_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return solution;
}

void OcpSolver::accept() {
  Impl& s = *impl_;
  if (!s.solved || s.settings.transcription != Transcription::kTrapezoidal)
    throw Error("OcpSolver::accept: no solved trapezoidal-collocation solution to accept");
  s.accepted = std::make_unique<const internal::CollocationNlp::Snapshot>(s.nlp->snapshot());
  s.accepted_problem = s.problem;
  s.accepted_q_goal = s.nlp->q_goal();
  s.dropped = 0;
}

bool OcpSolver::has_accepted() const {
  return impl_->accepted != nullptr;
}

const OcpProblem& OcpSolver::problem() const {
  return impl_->problem;
}

OcpSolution OcpSolver::resolve(const std::vector<Eigen::VectorXd>& q0,
                               const std::vector<Eigen::VectorXd>& qd0, double elapsed,
                               double time_budget) {
  Impl& s = *impl_;
  OcpSolution failed;
  failed.status = OcpStatus::kInvalidStart;
  if (!s.accepted) {
    failed.message = "no accepted solution to start from";
    return failed;
  }
  const size_t R = s.accepted_problem.robots.size();
  if (q0.size() != R || qd0.size() != R) {
    failed.message =
        "starts for " + std::to_string(q0.size()) + " robots, the problem has " + std::to_string(R);
    return failed;
  }
  // The phases done by `elapsed`, and what remains of the first one left.
  const Eigen::VectorXd& durations = s.accepted->trajectory.phase_durations;
  int dropped = 0;
  double phase_end = durations[0];
  while (dropped + 1 < durations.size() && phase_end <= elapsed) phase_end += durations[++dropped];
  if (!(elapsed >= 0.0) || phase_end - elapsed < 1e-3) {
    failed.message = "elapsed time " + std::to_string(elapsed) +
                     " s is not within the accepted plan of " +
                     std::to_string(s.accepted->trajectory.t_opt) + " s";
    return failed;
  }
  // The first phase keeps the accepted plan's knots ahead of `elapsed`: starting on one of them,
  // the shifted solution is the accepted one on its own grid, exactly.
  const Eigen::VectorXd& T = s.accepted->trajectory.times;
  const auto& opk = s.accepted->phase_knot;
  int first_intervals = 0;
  for (int k = opk[static_cast<size_t>(dropped)] + 1; k <= opk[static_cast<size_t>(dropped) + 1];
       ++k)
    first_intervals += T[k] > elapsed + 1e-9 ? 1 : 0;
  if (first_intervals < 2) {
    failed.message = "elapsed time " + std::to_string(elapsed) +
                     " s leaves less than two intervals of the phase it is in";
    return failed;
  }
  const bool rebuild =
      dropped != s.dropped || !Ipopt::IsValid(s.nlp) || first_intervals != s.nlp->first_intervals();
  if (rebuild) {
    s.nlp = nullptr;
    s.seen = false;
    s.problem = s.accepted_problem;
    for (OcpRobot& r : s.problem.robots) {
      std::vector<FrameTarget> left;
      for (FrameTarget t : r.targets)
        if (t.waypoint >= dropped) {
          t.waypoint -= dropped;
          left.push_back(t);
        }
      r.targets = std::move(left);
    }
  }
  for (size_t r = 0; r < R; ++r) {
    s.problem.robots[r].q0 = q0[r];
    s.problem.robots[r].qd0 = qd0[r];
  }
  // Measured states never close a grasp exactly, and the grasp holds from knot 1 on: each
  // follower's start moves onto it, by the smallest inverse-kinematics step from the state given.
  std::vector<std::vector<FrameTarget>> onto(R);
  for (const Grasp& g : s.problem.grasps) {
    const OcpRobot& first = s.problem.robots[static_cast<size_t>(g.holders[0].robot)];
    dynamics::Workspace ws(*first.robot->model);
    dynamics::forward_kinematics(*first.robot->model, ws, first.q0);
    const dynamics::SE3 held =
        dynamics::frame_placement(*first.robot->model, ws, g.holders[0].frame);
    for (size_t h = 1; h < g.holders.size(); ++h) {
      onto[static_cast<size_t>(g.holders[h].robot)].push_back(
          {g.holders[h].frame, held * g.offsets[h - 1], true, 0});
    }
  }
  for (size_t r = 0; r < R; ++r) {
    if (onto[r].empty()) continue;
    OcpRobot& robot = s.problem.robots[r];
    dynamics::Workspace ws(*robot.robot->model);
    IkOptions options = guess_ik_options(*robot.robot);
    options.restarts = 0;
    const IkResult ik = solve_ik(*robot.robot->model, ws, onto[r], robot.q0, options);
    if (ik.converged) robot.q0 = ik.q;
  }
  for (size_t r = 0; r < R; ++r) {
    // The targets were checked by the first solve: only the start is new.
    failed.message = internal::describe_start_problem(s.problem.robots[r], {}, 0);
    if (!failed.message.empty()) return failed;
  }
  if (rebuild) {
    std::vector<std::vector<Eigen::VectorXd>> q_goal;
    for (const auto& goals : s.accepted_q_goal)
      q_goal.emplace_back(goals.begin() + dropped, goals.end());
    // The phases after the first keep the accepted grid's intervals (refined or not).
    std::vector<int> intervals{first_intervals};
    for (size_t p = static_cast<size_t>(dropped) + 1; p + 1 < opk.size(); ++p)
      intervals.push_back(opk[p + 1] - opk[p]);
    s.nlp = new internal::CollocationNlp(s.problem, s.settings, q_goal,
                                         std::vector<Eigen::MatrixXd>(s.problem.robots.size()),
                                         intervals);
    s.dropped = dropped;
  }
  std::vector<Row> active = s.nlp->shift_from(*s.accepted, elapsed, dropped);
  s.nlp->set_start_knot();
  failed.message = s.nlp->start_collision(s.nlp->x_start.data());
  if (!failed.message.empty()) return failed;
  std::vector<Row> close = s.nlp->close_pairs(s.nlp->x_start.data(), s.settings.screening_distance);
  std::vector<Row> merged;
  std::set_union(active.begin(), active.end(), close.begin(), close.end(),
                 std::back_inserter(merged));
  const bool reuse = s.seen && merged == s.nlp->active();
  if (!reuse) s.nlp->set_active(merged);
  s.nlp->price_first_phase();
  set_start_options(*s.app, s.settings, true, s.settings.warm_max_iterations,
                    s.settings.resolve_barrier_init);
  const auto start = std::chrono::steady_clock::now();
  s.nlp->deadline = deadline_after(start, time_budget);
  s.nlp->stop = s.stop;
  s.nlp->cutoff = s.cutoff;
  int iterations = 0, rounds = 0;
  s.stalls = 0;
  const Ipopt::ApplicationReturnStatus status =
      s.solve_screened(merged, reuse, s.settings.warm_max_iterations, iterations, rounds);
  OcpSolution solution = s.finish(status, start, iterations, rounds);
  solution.warm = true;
  solution.reused_nlp = reuse;
  return solution;
}

void keep_solver_memory_on_heap() {
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  // Fault the heap in now, a byte a page: freed below the trim threshold, it stays the
  // process's, and the solves' allocations then take pages already mapped.
  constexpr std::size_t kHeap = 32u << 20;
  if (auto* block = static_cast<volatile char*>(std::malloc(kHeap))) {
    for (std::size_t i = 0; i < kHeap; i += 4096) block[i] = 0;
    std::free(const_cast<char*>(block));
  }
}

OcpSolution solve_ocp(const OcpProblem& problem, const OcpSettings& settings) {
  try {
    OcpSolver solver(settings);
    return solver.solve(problem);
  } catch (const Error& e) {
    OcpSolution failed;
    failed.message = e.what();
    return failed;
  }
}

}  // namespace tandem::planner
