#include "tandem/planner/multistart.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <memory>
#include <mutex>
#include <random>
#include <thread>

#include "tandem/dynamics/error.hpp"

namespace tandem::planner {

std::vector<std::vector<Eigen::VectorXd>> multistart_seeds(const OcpProblem& problem, int count,
                                                           unsigned seed, double spread) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<std::vector<Eigen::VectorXd>> seeds;
  for (int k = 0; k < count; ++k) {
    std::vector<Eigen::VectorXd> s;
    for (const OcpRobot& r : problem.robots) {
      const auto& model = *r.robot->model;
      const Eigen::VectorXd& home = r.robot->home ? *r.robot->home : r.q0;
      if (k == 0) {
        s.emplace_back();
      } else if (k == 1) {
        s.push_back(home);
      } else {
        Eigen::VectorXd q = k % 2 == 0 ? r.q0 : home;
        for (int j = 0; j < model.nq(); ++j) q[j] += spread * unit(rng);
        s.push_back(q.cwiseMax(model.lower_limits()).cwiseMin(model.upper_limits()));
      }
    }
    seeds.push_back(std::move(s));
  }
  return seeds;
}

MultiStartResult solve_multistart(const OcpProblem& problem, const OcpSettings& settings,
                                  const MultiStartOptions& options) {
  if (options.starts < 1 || options.threads < 1)
    throw Error("solve_multistart: starts and threads must be >= 1");
  std::vector<std::vector<Eigen::VectorXd>> seeds(
      options.seeds.begin(),
      options.seeds.begin() + std::min<std::ptrdiff_t>(options.starts, options.seeds.size()));
  const auto defaults = multistart_seeds(problem, options.starts - static_cast<int>(seeds.size()),
                                         options.seed, options.spread);
  seeds.insert(seeds.end(), defaults.begin(), defaults.end());
  const bool torques = settings.model == DynamicsModel::kForwardDynamics;
  const PlanCheck verified = [&](const OcpSolver&, const OcpSolution& s) {
    return verification_failure(problem, settings, verify(problem, s, options.resample, torques),
                                options.tolerances);
  };
  const int threads = std::min<int>(options.threads, static_cast<int>(seeds.size()));
  OcpSolver best(settings);
  std::vector<std::unique_ptr<OcpSolver>> own;
  std::vector<OcpSolver*> workers;
  for (int t = 0; t < threads; ++t) {
    own.push_back(std::make_unique<OcpSolver>(settings));
    workers.push_back(own.back().get());
  }
  return search_guesses(problem, seeds, best, workers, options, verified);
}

MultiStartResult search_guesses(const OcpProblem& problem,
                                const std::vector<std::vector<Eigen::VectorXd>>& seeds,
                                OcpSolver& best, const std::vector<OcpSolver*>& workers,
                                const MultiStartOptions& options, const PlanCheck& check) {
  if (workers.empty()) throw Error("search_guesses: no solver to solve on");
  for (const auto& s : seeds) {
    if (s.size() != problem.robots.size())
      throw Error("solve_multistart: a seed has " + std::to_string(s.size()) +
                  " configurations for " + std::to_string(problem.robots.size()) + " robots");
    for (size_t r = 0; r < s.size(); ++r)
      if (s[r].size() != 0 && s[r].size() != problem.robots[r].robot->model->nq())
        throw Error("solve_multistart: a seed of robot '" + problem.robots[r].robot->name +
                    "' has " + std::to_string(s[r].size()) + " joints, expected " +
                    std::to_string(problem.robots[r].robot->model->nq()));
  }

  using Clock = std::chrono::steady_clock;
  const Clock::time_point begin = Clock::now();
  const auto since = [begin] {
    return std::chrono::duration<double>(Clock::now() - begin).count();
  };
  MultiStartResult result;
  result.starts.resize(seeds.size());
  // The plan kept so far (under `kept`), and when the starts still running are cut.
  std::mutex kept;
  std::atomic<std::int64_t> cutoff{Clock::time_point::max().time_since_epoch().count()};
  std::atomic<bool> have_plan{false};
  std::atomic<bool> ended{false};  // a start from an invalid start
  OcpSolution first;               // start 0's, while no plan is kept
  std::atomic<size_t> next{0};
  std::vector<std::exception_ptr> errors(seeds.size());
  auto work = [&](OcpSolver& solver) {
    solver.set_cutoff(&cutoff);
    double last = 0.0;  // s, this thread's last start
    for (size_t k = next++; k < seeds.size(); k = next++) try {
        const double elapsed = since();
        if (ended || (options.stop && *options.stop) ||
            (have_plan && options.search_time > 0.0 && last > 0.0 &&
             elapsed + last > options.search_time))
          continue;
        double budget = options.solve_time_limit;
        if (options.time_budget > 0.0) {
          // The first start runs however little is left (and says it ran out of time).
          const double left = std::max(options.time_budget - elapsed, k == 0 ? 1e-9 : 0.0);
          if (left <= 0.0) continue;
          budget = budget > 0.0 ? std::min(budget, left) : left;
        }
        OcpProblem p = problem;
        for (size_t r = 0; r < p.robots.size(); ++r) p.robots[r].guess_seed = seeds[k][r];
        // MUMPS's solves take turns inside OcpSolver (its global state); Tandem's LDL^T runs in
        // parallel.
        OcpSolution s = solver.solve(p, budget);
        last = since() - elapsed;
        StartOutcome o;
        o.run = true;
        o.status = s.status;
        o.ipopt_status = s.ipopt_status;
        o.iterations = s.iterations;
        o.t_opt = s.t_opt;
        o.setup_time = s.setup_time;
        o.solve_time = s.solve_time;
        o.message = s.message;
        if (s.status == OcpStatus::kSolved) o.refusal = check(solver, s);
        if (s.status == OcpStatus::kInvalidStart) ended = true;
        const std::lock_guard<std::mutex> lock(kept);
        result.starts[k] = o;
        const int b = result.best_start;
        if (o.verified() &&
            (b < 0 || o.t_opt < result.starts[static_cast<size_t>(b)].t_opt ||
             (o.t_opt == result.starts[static_cast<size_t>(b)].t_opt && static_cast<int>(k) < b))) {
          best.swap(solver);
          solver.set_cutoff(&cutoff);  // the swap gave it best's
          result.best_start = static_cast<int>(k);
          result.best = std::move(s);
          have_plan = true;
          if (b < 0 && options.search_time > 0.0)
            cutoff = (begin + std::chrono::duration_cast<Clock::duration>(
                                  std::chrono::duration<double>(options.search_time)))
                         .time_since_epoch()
                         .count();
        } else if (k == 0) {
          first = std::move(s);
        }
      } catch (...) {
        errors[k] = std::current_exception();  // bad input: thrown again by the caller's thread
      }
    solver.set_cutoff(nullptr);
  };
  std::vector<std::thread> pool;
  for (size_t t = 1; t < workers.size() && t < seeds.size(); ++t)
    pool.emplace_back(work, std::ref(*workers[t]));
  work(*workers[0]);
  for (std::thread& t : pool) t.join();
  best.set_cutoff(nullptr);
  result.wall_time = since();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  for (StartOutcome& o : result.starts)
    if (!o.run) o.message = "not run: the time budget was spent";
  if (result.best_start < 0) {
    result.best = std::move(first);
    if (!result.starts.empty() && !result.starts.front().run)
      result.best.message = result.starts.front().message;
  }
  return result;
}

}  // namespace tandem::planner
