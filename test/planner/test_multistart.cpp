// Multi-start keeps the best verified plan of its starts, and solving them on several threads
// changes nothing: each thread has its own OcpSolver, and neither Ipopt with MUMPS nor Tandem's
// LDL^T shares state between solves.
#include <gtest/gtest.h>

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
      EXPECT_EQ(serial.starts[k].failures.size(), parallel.starts[k].failures.size());
    }
    EXPECT_EQ(serial.best_start, parallel.best_start);
  }
}

// Seeds of one's own go first; a time budget spent leaves starts unrun; bad options are refused.
TEST(MultiStart, SeedsBudgetAndBadOptions) {
  const Scenario scenario = shipped("robot_a_point_to_point");
  MultiStartOptions options;
  options.starts = 3;
  options.seeds = {{*scenario.robots[0]->home}};
  options.time_budget = 1e-9;
  const MultiStartResult r = solve_multistart(scenario.problem, scenario.settings, options);
  ASSERT_EQ(r.starts.size(), 3u);
  EXPECT_EQ(r.best_start, -1);
  for (const StartOutcome& s : r.starts) {
    EXPECT_FALSE(s.run);
    EXPECT_EQ(s.message, "not run: the time budget was spent");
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

}  // namespace
}  // namespace tandem::planner
