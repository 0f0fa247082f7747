#include "tandem/planner/multistart.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <optional>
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
  const bool torques = settings.model == DynamicsModel::kForwardDynamics;
  MultiStartResult result;
  result.starts.resize(seeds.size());
  std::vector<OcpSolution> solutions(seeds.size());
  std::atomic<size_t> next{0};
  std::vector<std::exception_ptr> errors(seeds.size());
  auto work = [&] {
    std::optional<OcpSolver> solver(std::in_place, settings);
    double last = 0.0;  // s, this thread's last start
    for (size_t k = next++; k < seeds.size(); k = next++) try {
        const double elapsed = std::chrono::duration<double>(Clock::now() - begin).count();
        if (options.search_time > 0.0 && last > 0.0 && elapsed + last > options.search_time)
          continue;
        double budget = options.solve_time_limit;
        if (options.time_budget > 0.0) {
          const double left =
              options.time_budget - std::chrono::duration<double>(Clock::now() - begin).count();
          if (left <= 0.0) continue;
          budget = budget > 0.0 ? std::min(budget, left) : left;
        }
        OcpProblem p = problem;
        for (size_t r = 0; r < p.robots.size(); ++r) p.robots[r].guess_seed = seeds[k][r];
        // MUMPS's solves take turns inside OcpSolver (its global state); Tandem's LDL^T runs in
        // parallel.
        OcpSolution s = solver->solve(p, budget);
        last = std::chrono::duration<double>(Clock::now() - begin).count() - elapsed;
        StartOutcome& o = result.starts[k];
        o.run = true;
        o.status = s.status;
        o.ipopt_status = s.ipopt_status;
        o.iterations = s.iterations;
        o.t_opt = s.t_opt;
        o.setup_time = s.setup_time;
        o.solve_time = s.solve_time;
        o.message = s.message;
        if (s.status == OcpStatus::kSolved)
          o.failures = verification_failures(
              problem, settings, verify(problem, s, options.resample, torques), options.tolerances);
        solutions[k] = std::move(s);
      } catch (...) {
        errors[k] = std::current_exception();  // bad input: thrown again by the caller's thread
      }
    solver.reset();
  };
  const int threads = std::min<int>(options.threads, static_cast<int>(seeds.size()));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  result.wall_time = std::chrono::duration<double>(Clock::now() - begin).count();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  for (size_t k = 0; k < seeds.size(); ++k)
    if (!result.starts[k].run) {
      result.starts[k].message = "not run: the time budget was spent";
      solutions[k].message = result.starts[k].message;
    }

  for (size_t k = 0; k < seeds.size(); ++k)
    if (result.starts[k].verified() &&
        (result.best_start < 0 ||
         result.starts[k].t_opt < result.starts[static_cast<size_t>(result.best_start)].t_opt))
      result.best_start = static_cast<int>(k);
  result.best =
      std::move(solutions[result.best_start < 0 ? 0 : static_cast<size_t>(result.best_start)]);
  return result;
}

}  // namespace tandem::planner
