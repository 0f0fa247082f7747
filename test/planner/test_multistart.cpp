// Multi-start keeps the best verified plan of its starts, and solving them on several threads
// changes nothing: each thread has its own OcpSolver, and neither Ipopt with MUMPS nor Tandem's
// LDL^T shares state between solves.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "tandem/dynamics/error.hpp"
#include "tandem/planner/multistart.hpp"
#include "tandem/planner/scenario.hpp"

namespace tandem::planner {
namespace {

Scenario shipped(const std::string& name) {
  return load_scenario(std::string(TANDEM_SOURCE_DIR) + "/config/scenarios/" + name + ".yaml");
}

// The best is the verified start of least t_opt, and it is that start's own solution: the same
// as a single solve from that seed.
TEST(MultiStart, BestOfItsStarts) {
  const Scenario scenario = shipped("robot_a_point_to_point");
  MultiStartOptions options;
  options.starts = 4;
  const MultiStartResult r = solve_multistart(scenario.problem, scenario.settings, options);
  ASSERT_EQ(r.starts.size(), 4u);
  ASSERT_GE(r.best_start, 0);
  const StartOutcome& best = r.starts[static_cast<size_t>(r.best_start)];
  int verified = 0;
  for (const StartOutcome& s : r.starts) {
    EXPECT_TRUE(s.run);
    if (!s.verified()) continue;
    ++verified;
    EXPECT_LE(best.t_opt, s.t_opt);
  }
  EXPECT_GE(verified, 2);
  EXPECT_EQ(r.best.t_opt, best.t_opt);
  EXPECT_EQ(r.best.status, OcpStatus::kSolved);
  const auto seeds = multistart_seeds(scenario.problem, 4, options.seed, options.spread);
  OcpProblem p = scenario.problem;
  p.robots[0].guess_seed = seeds[static_cast<size_t>(r.best_start)][0];
  EXPECT_EQ(solve_ocp(p, scenario.settings).t_opt, best.t_opt);
  // Start 0 is the problem's own guess, start 1 the home.
  EXPECT_TRUE(seeds[0][0].size() == 0);
  EXPECT_EQ(seeds[1][0], *scenario.robots[0]->home);
}

// Starts on 3 threads end exactly as on one, with each KKT solver: Tandem's (robot A alone, the
// cooperative panel) and MUMPS (whose solves take turns: FD's default takes the same path).
TEST(MultiStart, ThreadsChangeNothing) {
  struct Case {
    const char* scenario;
    LinearSolver solver;
    int starts;
  };
  for (const Case& c : {Case{"robot_a_point_to_point", LinearSolver::kAuto, 6},
                        Case{"robot_a_point_to_point", LinearSolver::kMumps, 6},
                        Case{"cooperative_panel", LinearSolver::kAuto, 3}}) {
    const Scenario scenario = shipped(c.scenario);
    OcpSettings settings = scenario.settings;
    settings.linear_solver = c.solver;
    MultiStartOptions options;
    options.starts = c.starts;
    const MultiStartResult serial = solve_multistart(scenario.problem, settings, options);
    options.threads = 3;
    const MultiStartResult parallel = solve_multistart(scenario.problem, settings, options);
    ASSERT_EQ(serial.starts.size(), parallel.starts.size());
    for (size_t k = 0; k < serial.starts.size(); ++k) {
      SCOPED_TRACE(std::string(c.scenario) + " start " + std::to_string(k));
      EXPECT_EQ(serial.starts[k].status, parallel.starts[k].status);
      EXPECT_EQ(serial.starts[k].iterations, parallel.starts[k].iterations);
      EXPECT_EQ(serial.starts[k].t_opt, parallel.starts[k].t_opt);
      EXPECT_EQ(serial.starts[k].refusal, parallel.starts[k].refusal);
    }
    EXPECT_EQ(serial.best_start, parallel.best_start);
  }
}

// Seeds of one's own go first; a time budget spent leaves starts unrun but the first; bad options
// are refused.
TEST(MultiStart, SeedsBudgetAndBadOptions) {
  const Scenario scenario = shipped("robot_a_point_to_point");
  MultiStartOptions options;
  options.starts = 3;
  options.seeds = {{*scenario.robots[0]->home}};
  options.time_budget = 1e-9;
  const MultiStartResult r = solve_multistart(scenario.problem, scenario.settings, options);
  ASSERT_EQ(r.starts.size(), 3u);
  EXPECT_EQ(r.best_start, -1);
  // The first start runs and says it is out of time; the others are not run.
  EXPECT_TRUE(r.starts[0].run);
  EXPECT_EQ(r.starts[0].message.rfind("out of time", 0), 0u) << r.starts[0].message;
  EXPECT_EQ(r.best.message, r.starts[0].message);
  for (size_t k = 1; k < r.starts.size(); ++k) {
    EXPECT_FALSE(r.starts[k].run);
    EXPECT_EQ(r.starts[k].message, "not run: the time budget was spent");
  }
  options.time_budget = 0.0;
  options.seeds = {{Eigen::VectorXd::Zero(3)}};
  EXPECT_THROW(solve_multistart(scenario.problem, scenario.settings, options), Error);
  options.seeds = {{}, {}};
  EXPECT_THROW(solve_multistart(scenario.problem, scenario.settings, options), Error);
  options.seeds.clear();
  options.threads = 0;
  EXPECT_THROW(solve_multistart(scenario.problem, scenario.settings, options), Error);
}

// The search on the caller's solvers: the kept plan ends on `best`; once a plan is kept within a
// (here spent) search time no more starts begin; until one is kept they go on; a start from an
// invalid start ends the search.
TEST(SearchGuesses, KeepsItsPlanOnBestAndStopsAtTheSearchTime) {
  const Scenario scenario = shipped("robot_a_point_to_point");
  const auto seeds = multistart_seeds(scenario.problem, 4, 1, 0.5);
  OcpSolver best(scenario.settings), worker(scenario.settings);
  MultiStartOptions options;
  options.search_time = 1e-9;
  int checked = 0;
  const PlanCheck pass = [&](const OcpSolver&, const OcpSolution&) {
    ++checked;
    return std::string();
  };
  MultiStartResult r = search_guesses(scenario.problem, seeds, best, {&worker}, options, pass);
  ASSERT_EQ(r.best_start, 0);
  EXPECT_EQ(checked, 1);
  EXPECT_EQ(best.problem().robots[0].q0, scenario.problem.robots[0].q0);
  EXPECT_EQ(r.best.t_opt, r.starts[0].t_opt);
  for (size_t k = 1; k < seeds.size(); ++k) {
    EXPECT_FALSE(r.starts[k].run);
    EXPECT_EQ(r.starts[k].message, "not run: the time budget was spent");
  }
  // None passes: every guess is solved, and the first start's solution is the result.
  const PlanCheck refuse = [](const OcpSolver&, const OcpSolution&) {
    return std::string("refused by the test");
  };
  r = search_guesses(scenario.problem, seeds, best, {&worker}, options, refuse);
  EXPECT_EQ(r.best_start, -1);
  for (const StartOutcome& o : r.starts) {
    EXPECT_TRUE(o.run);
    EXPECT_EQ(o.refusal, "refused by the test");
    EXPECT_FALSE(o.verified());
  }
  EXPECT_EQ(r.best.t_opt, r.starts[0].t_opt);
  // An invalid start: the first start says so and no other runs.
  OcpProblem beyond = scenario.problem;
  beyond.robots[0].q0[3] = scenario.robots[0]->model->upper_limits()[3] + 1.0;
  r = search_guesses(beyond, seeds, best, {&worker}, options, pass);
  EXPECT_EQ(r.best_start, -1);
  EXPECT_EQ(r.starts[0].status, OcpStatus::kInvalidStart);
  EXPECT_EQ(r.best.status, OcpStatus::kInvalidStart);
  for (size_t k = 1; k < seeds.size(); ++k) EXPECT_FALSE(r.starts[k].run);
}

// A solver's cutoff, moved by another thread, stops its solve at Ipopt's next iteration and
// says why; set back to null it solves as before.
TEST(SearchGuesses, ACutoffStopsASolve) {
  const Scenario scenario = shipped("cooperative_panel");
  OcpSolver solver(scenario.settings);
  std::atomic<std::int64_t> cutoff{
      std::chrono::steady_clock::time_point::max().time_since_epoch().count()};
  solver.set_cutoff(&cutoff);
  std::thread cut([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    cutoff = std::chrono::steady_clock::now().time_since_epoch().count();
  });
  const OcpSolution s = solver.solve(scenario.problem, 0.0);
  cut.join();
  EXPECT_EQ(s.status, OcpStatus::kSolverFailed);
  EXPECT_EQ(s.message, "cut off (the search had its plan)");
  solver.set_cutoff(nullptr);
  EXPECT_EQ(solver.solve(scenario.problem, 0.0).status, OcpStatus::kSolved);
}

}  // namespace
}  // namespace tandem::planner
