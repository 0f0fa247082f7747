// One multiple-shooting interval (planner::ShootingIntegrator: CVODES with 3 nv forward
// sensitivities) at the default settings, h = 25 ms (t_f = 1 s over N = 40), for the integrator
// chain and the FD model with the first three joints as the platform. Same fixed state as
// bench_dynamics.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <random>

#include "tandem/dynamics/urdf.hpp"
#include "tandem/planner/shooting_integrator.hpp"

namespace {

using namespace tandem;

struct Case {
  std::shared_ptr<const dynamics::Model> model;
  Eigen::VectorXd x0, u;
};

Case& get_case(const std::string& name) {
  static std::map<std::string, Case> cases;
  auto it = cases.find(name);
  if (it != cases.end()) return it->second;
  const std::map<std::string, std::string> files = {{"RobotA", "/config/robots/robot_a.urdf"},
                                                    {"RobotB", "/config/robots/robot_b.urdf"}};
  Case c;
  c.model = dynamics::build_model_from_urdf_file(TANDEM_SOURCE_DIR + files.at(name));
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = c.model->nv();
  c.x0 = Eigen::VectorXd::NullaryExpr(2 * n, [&] { return u(rng); });
  for (int i = 0; i < n; ++i) u(rng);  // bench_dynamics' qdd, not used here
  c.u = Eigen::VectorXd::NullaryExpr(n, [&] { return 10.0 * u(rng); });
  return cases.emplace(name, std::move(c)).first->second;
}

void run(benchmark::State& state, planner::ShootingIntegrator& integrator, const Case& c) {
  for (auto _ : state) {
    if (integrator.integrate(c.x0, c.u, 0.025) != planner::ShootingStatus::kSuccess) {
      state.SkipWithError(integrator.message());
      break;
    }
    benchmark::DoNotOptimize(integrator.dx_du().data());
  }
  const auto stats = integrator.statistics();
  state.counters["steps"] = static_cast<double>(stats.steps);
  state.counters["rhs"] = static_cast<double>(stats.rhs_evaluations);
  state.counters["sens_rhs"] = static_cast<double>(stats.sensitivity_rhs_evaluations);
}

void BM_ShootingInt(benchmark::State& state, const std::string& name) {
  const Case& c = get_case(name);
  planner::ShootingIntegrator integrator(c.model->nv());
  run(state, integrator, c);
}
void BM_ShootingFd(benchmark::State& state, const std::string& name) {
  const Case& c = get_case(name);
  planner::ShootingIntegrator integrator(c.model, dynamics::HybridSplit(*c.model, {0, 1, 2}));
  run(state, integrator, c);
}

}  // namespace

#define TANDEM_BENCH_SHOOTING(NAME)                                                        \
  BENCHMARK_CAPTURE(BM_ShootingInt, NAME, std::string(#NAME))->Name(#NAME "/ShootingInt"); \
  BENCHMARK_CAPTURE(BM_ShootingFd, NAME, std::string(#NAME))->Name(#NAME "/ShootingFd");

TANDEM_BENCH_SHOOTING(RobotA)
TANDEM_BENCH_SHOOTING(RobotB)

BENCHMARK_MAIN();
