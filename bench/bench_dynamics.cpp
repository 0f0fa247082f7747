// Kernel timings of the dynamics library: FK of one frame, frame Jacobian, RNEA, ABA, CRBA, the
// hybrid (FD) model and derivatives on robot A, robot B and a 7-DOF arm. The URDF is loaded once
// per fixture and the state is a fixed non-zero one, so runs compare.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <random>

#include "tandem/dynamics/aba.hpp"
#include "tandem/dynamics/aba_derivatives.hpp"
#include "tandem/dynamics/hybrid_dynamics.hpp"
#include "tandem/dynamics/hybrid_dynamics_derivatives.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "tandem/dynamics/rnea.hpp"
#include "tandem/dynamics/rnea_derivatives.hpp"
#include "tandem/dynamics/urdf.hpp"

namespace {

using namespace tandem::dynamics;

struct Case {
  std::shared_ptr<const Model> model;
  std::unique_ptr<Workspace> ws;
  std::unique_ptr<HybridSplit> split;  ///< the first three joints (the robots' platform)
  Eigen::VectorXd q, qd, qdd, tau;
  int frame = 0;
};

Case& get_case(const std::string& name) {
  static std::map<std::string, Case> cases;
  auto it = cases.find(name);
  if (it != cases.end()) return it->second;
  const std::map<std::string, std::pair<std::string, std::string>> files = {
      {"RobotA", {"/config/robots/robot_a.urdf", "tool0_a"}},
      {"RobotB", {"/config/robots/robot_b.urdf", "tool0_left"}},
      {"Arm7", {"/test/data/urdf/arm7.urdf", "tool0"}}};
  Case c;
  c.model = build_model_from_urdf_file(TANDEM_SOURCE_DIR + files.at(name).first);
  c.ws = std::make_unique<Workspace>(*c.model);
  c.split = std::make_unique<HybridSplit>(*c.model, std::vector<int>{0, 1, 2});
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = c.model->nv();
  c.q = Eigen::VectorXd::NullaryExpr(n, [&] { return u(rng); });
  c.qd = Eigen::VectorXd::NullaryExpr(n, [&] { return u(rng); });
  c.qdd = Eigen::VectorXd::NullaryExpr(n, [&] { return u(rng); });
  c.tau = Eigen::VectorXd::NullaryExpr(n, [&] { return 10.0 * u(rng); });
  c.frame = c.model->frame_id(files.at(name).second);
  return cases.emplace(name, std::move(c)).first->second;
}

void BM_FramePlacement(benchmark::State& state, const std::string& name) {
  Case& c = get_case(name);
  for (auto _ : state) {
    forward_kinematics(*c.model, *c.ws, c.q);
    benchmark::DoNotOptimize(frame_placement(*c.model, *c.ws, c.frame));
  }
}
void BM_FrameJacobian(benchmark::State& state, const std::string& name) {
  Case& c = get_case(name);
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        frame_jacobian(*c.model, *c.ws, c.q, c.frame, ReferenceFrame::kLocalWorldAligned).data());
  }
}
void BM_Rnea(benchmark::State& state, const std::string& name) {
  Case& c = get_case(name);
  for (auto _ : state) benchmark::DoNotOptimize(rnea(*c.model, *c.ws, c.q, c.qd, c.qdd).data());
}
void BM_Aba(benchmark::State& state, const std::string& name) {
  Case& c = get_case(name);
  for (auto _ : state) benchmark::DoNotOptimize(aba(*c.model, *c.ws, c.q, c.qd, c.tau).data());
}
void BM_Crba(benchmark::State& state, const std::string& name) {
  Case& c = get_case(name);
  for (auto _ : state) benchmark::DoNotOptimize(crba(*c.model, *c.ws, c.q).data());
}

void BM_RneaDerivatives(benchmark::State& state, const std::string& name) {
  Case& c = get_case(name);
  for (auto _ : state) {
    rnea_derivatives(*c.model, *c.ws, c.q, c.qd, c.qdd);
    benchmark::DoNotOptimize(c.ws->dtau_dq.data());
  }
}
void BM_AbaDerivatives(benchmark::State& state, const std::string& name) {
  Case& c = get_case(name);
  for (auto _ : state) {
    aba_derivatives(*c.model, *c.ws, c.q, c.qd, c.tau);
    benchmark::DoNotOptimize(c.ws->dqdd_dq.data());
  }
}

void BM_HybridDynamics(benchmark::State& state, const std::string& name) {
  Case& c = get_case(name);
  for (auto _ : state) {
    benchmark::DoNotOptimize(hybrid_dynamics(*c.model, *c.ws, *c.split, c.q, c.qd, c.tau).data());
  }
}
void BM_HybridDynamicsDerivatives(benchmark::State& state, const std::string& name) {
  Case& c = get_case(name);
  for (auto _ : state) {
    hybrid_dynamics_derivatives(*c.model, *c.ws, *c.split, c.q, c.qd, c.tau);
    benchmark::DoNotOptimize(c.ws->dqdd_du.data());
  }
}

}  // namespace

#define TANDEM_BENCH_ALL(NAME)                                                                     \
  BENCHMARK_CAPTURE(BM_FramePlacement, NAME, std::string(#NAME))->Name(#NAME "/FramePlacement");   \
  BENCHMARK_CAPTURE(BM_FrameJacobian, NAME, std::string(#NAME))->Name(#NAME "/FrameJacobian");     \
  BENCHMARK_CAPTURE(BM_Rnea, NAME, std::string(#NAME))->Name(#NAME "/Rnea");                       \
  BENCHMARK_CAPTURE(BM_Aba, NAME, std::string(#NAME))->Name(#NAME "/Aba");                         \
  BENCHMARK_CAPTURE(BM_Crba, NAME, std::string(#NAME))->Name(#NAME "/Crba");                       \
  BENCHMARK_CAPTURE(BM_RneaDerivatives, NAME, std::string(#NAME))->Name(#NAME "/RneaDerivatives"); \
  BENCHMARK_CAPTURE(BM_AbaDerivatives, NAME, std::string(#NAME))->Name(#NAME "/AbaDerivatives");   \
  BENCHMARK_CAPTURE(BM_HybridDynamics, NAME, std::string(#NAME))->Name(#NAME "/HybridDynamics");   \
  BENCHMARK_CAPTURE(BM_HybridDynamicsDerivatives, NAME, std::string(#NAME))                        \
      ->Name(#NAME "/HybridDynamicsDerivatives");

TANDEM_BENCH_ALL(RobotA)
TANDEM_BENCH_ALL(RobotB)
TANDEM_BENCH_ALL(Arm7)

BENCHMARK_MAIN();
