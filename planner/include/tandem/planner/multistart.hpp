#pragma once
// Multi-start: one problem solved from several initial guesses, in parallel where there are
// cores, the best verified plan kept. From one guess Ipopt converges to the local optimum
// nearest it; another guess (the inverse kinematics started elsewhere: from home, from random
// configurations) may end in a shorter motion. The daemon's cold search (Replanner) is the same
// search on its own solvers, with its own check of a plan.
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "tandem/planner/ocp.hpp"
#include "tandem/planner/verification.hpp"

namespace tandem::planner {

struct MultiStartOptions {
  int starts = 8;     ///< K, guesses solved
  int threads = 1;    ///< std::threads solving at once, each with its own OcpSolver
  unsigned seed = 1;  ///< of the random seeds
  /// s of wall time for all starts together: each solve gets what is left of it, starts not
  /// begun by then are not run but the first (<= 0: no limit).
  double time_budget = 0.0;
  /// s of wall time for each solve (<= 0: no limit), within what is left of time_budget.
  double solve_time_limit = 0.0;
  /// s (<= 0: no limit): once a plan is kept, a thread begins another start only when the
  /// starts so far and one more as long as its last would end within it, and the starts still
  /// running at this time are cut (the daemon's cold search, ReplannerSettings::
  /// cold_search_time). Until a plan is kept, starts go on within the budgets.
  double search_time = 0.0;
  /// No start begins once *stop is set (a stopping daemon; the solvers' own set_stop ends the
  /// running ones); null: never.
  const std::atomic<bool>* stop = nullptr;
  /// rad or m: random seeds move every joint of the start or the home uniformly within +-spread.
  double spread = 0.5;
  /// Per start, the guess's inverse kinematics seed of every robot (OcpRobot::guess_seed; an
  /// empty vector: that robot's q0): these first, then multistart_seeds() up to `starts`.
  /// Callers put their own here (collision-aware, postures).
  std::vector<std::vector<Eigen::VectorXd>> seeds;
  /// What a plan must pass to be kept (verification_failures), verified at `resample` points
  /// per interval (with torques for FD).
  VerificationTolerances tolerances = offline_tolerances();
  int resample = 10;
};

/// One start's outcome.
struct StartOutcome {
  bool run = false;  ///< false: the budget was spent before it began
  OcpStatus status = OcpStatus::kSolverFailed;
  int ipopt_status = 0;
  int iterations = 0;
  double t_opt = 0.0;       ///< s
  double setup_time = 0.0;  ///< s
  double solve_time = 0.0;  ///< s, Ipopt
  std::string message;      ///< the solver's, when not solved
  /// When solved, why the plan was not kept (the check's words: the verification's failures
  /// for solve_multistart); empty: kept as a candidate.
  std::string refusal;
  bool verified() const { return status == OcpStatus::kSolved && refusal.empty(); }
};

struct MultiStartResult {
  /// The verified plan of least t_opt (the lowest start among equals); when none verified, the
  /// first start's solution (status and message as it ended, kSolved if it solved unverified).
  OcpSolution best;
  int best_start = -1;  ///< index into starts; -1: none verified
  std::vector<StartOutcome> starts;
  double wall_time = 0.0;  ///< s, all starts
};

/// The default seeds: the start itself (empty vectors), the robots' homes (q0 for a robot
/// without one), then random configurations around the start and the home in turn, each joint
/// within +-spread and its limits, drawn by std::mt19937(seed). `count` of them.
std::vector<std::vector<Eigen::VectorXd>> multistart_seeds(const OcpProblem& problem, int count,
                                                           unsigned seed, double spread);

/// Solves `problem` from options.starts guesses (problem's own guess_seeds are replaced), on
/// options.threads threads, and keeps the best verified plan. Throws tandem::Error for bad
/// options (starts or threads < 1, a seed of the wrong count or size).
MultiStartResult solve_multistart(const OcpProblem& problem, const OcpSettings& settings,
                                  const MultiStartOptions& options = {});

/// Why a solved plan is not kept ("": it may be): called on the thread that solved it, with the
/// solver that holds it.
using PlanCheck = std::function<std::string(const OcpSolver& solver, const OcpSolution& plan)>;

/// The search itself, on the caller's solvers: seeds[k] (guess seeds as in options.seeds)
/// solved in order by one thread per worker, each on its worker; a plan that passes `check`
/// and is shorter than the kept one (the lower start among equals) is swapped onto `best`
/// (not one of workers) and returned in result.best, so that `best` holds it for warm
/// re-solves. options.time_budget, solve_time_limit, search_time and stop bound it as in
/// solve_multistart (options.starts, seeds, threads, seed, spread, tolerances and resample are
/// not read); a start that ends kInvalidStart ends it (every guess starts there). Workers get
/// cut by the search's own cutoff (OcpSolver::set_cutoff) and are given it back unset.
MultiStartResult search_guesses(const OcpProblem& problem,
                                const std::vector<std::vector<Eigen::VectorXd>>& seeds,
                                OcpSolver& best, const std::vector<OcpSolver*>& workers,
                                const MultiStartOptions& options, const PlanCheck& check);

}  // namespace tandem::planner
