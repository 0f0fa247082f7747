// The CVODES shooting interval: INT against its closed form, FD sensitivities against central
// differences of the integrator itself, energy conservation of a free arm, reuse without
// allocation, and bad input reported as a status.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "allocation_probe.hpp"
#include "expect_error.hpp"
#include "tandem/dynamics/energy.hpp"
#include "tandem/dynamics/hybrid_dynamics.hpp"
#include "tandem/dynamics/rnea.hpp"
#include "tandem/planner/shooting_integrator.hpp"
#include "test_problems.hpp"

namespace tandem::planner {
namespace {

ShootingSettings tight(LinearMultistep method, SensitivityCorrector corrector) {
  ShootingSettings s;
  s.rtol = 1e-10;
  s.atol = 1e-12;
  s.method = method;
  s.corrector = corrector;
  return s;
}

Eigen::VectorXd random_vector(std::mt19937& rng, int n, double scale) {
  std::uniform_real_distribution<double> d(-scale, scale);
  return Eigen::VectorXd::NullaryExpr(n, [&] { return d(rng); });
}

void expect_close(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double tolerance,
                  const char* what) {
  EXPECT_LT((A - B).norm(), tolerance * (1.0 + B.norm())) << what << "\nintegrator\n"
                                                          << A << "\nreference\n"
                                                          << B;
}

class ShootingMethods
    : public ::testing::TestWithParam<std::tuple<LinearMultistep, SensitivityCorrector>> {
 protected:
  ShootingSettings settings() const {
    return tight(std::get<0>(GetParam()), std::get<1>(GetParam()));
  }
};

// q(h) = q + qd h + u h^2 / 2, qd(h) = qd + u h, and their derivatives, for several calls of
// one integrator (each re-initialises CVODES).
TEST_P(ShootingMethods, IntegratorChainMatchesClosedForm) {
  const int n = 3;
  ShootingIntegrator integrator(n, settings());
  std::mt19937 rng(7);
  for (const double h : {0.7, 0.02, 1.5}) {
    const Eigen::VectorXd x0 = random_vector(rng, 2 * n, 1.0);
    const Eigen::VectorXd u = random_vector(rng, n, 2.0);
    ASSERT_EQ(integrator.integrate(x0, u, h), ShootingStatus::kSuccess) << integrator.message();
    const auto q = x0.head(n), qd = x0.tail(n);
    Eigen::VectorXd x(2 * n), dx_dh(2 * n);
    x << q + qd * h + u * (h * h / 2), qd + u * h;
    dx_dh << qd + u * h, u;
    const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
    Eigen::MatrixXd dx_dx0(2 * n, 2 * n), dx_du(2 * n, n);
    dx_dx0 << I, h * I, Eigen::MatrixXd::Zero(n, n), I;
    dx_du << (h * h / 2) * I, h * I;
    expect_close(integrator.x(), x, 1e-9, "x(h)");
    expect_close(integrator.dx_dx0(), dx_dx0, 1e-9, "dx/dx0");
    expect_close(integrator.dx_du(), dx_du, 1e-9, "dx/du");
    expect_close(integrator.dx_dh(), dx_dh, 1e-9, "dx/dh");
    EXPECT_GT(integrator.statistics().steps, 0);
  }
  // A zero duration is the identity.
  const Eigen::VectorXd x0 = random_vector(rng, 2 * n, 1.0);
  ASSERT_EQ(integrator.integrate(x0, Eigen::VectorXd::Ones(n), 0.0), ShootingStatus::kSuccess);
  EXPECT_EQ(integrator.x(), x0);
  EXPECT_TRUE(integrator.dx_dx0().isIdentity(0.0));
  EXPECT_TRUE(integrator.dx_du().isZero(0.0));
}

// Robot A under the FD model over a shooting interval (t_f / N for t_f = 1.2 s, N = 20), from
// near home with gravity roughly compensated: the sensitivities against central differences of
// x(h) itself. With rtol 1e-10 the integrator's noise over the step 1e-4 stays below 2e-6
// (measured).
TEST_P(ShootingMethods, ForwardDynamicsSensitivitiesMatchFiniteDifferences) {
  const auto robot = test::robot("robot_a");
  const auto& model = *robot.model;
  const int n = model.nv();
  const auto split = dynamics::HybridSplit::from_names(model, {"base_x", "base_y", "base_yaw"});
  ShootingIntegrator integrator(robot.model, split, settings());
  std::mt19937 rng(11);
  Eigen::VectorXd x0(2 * n);
  x0 << *robot.home + random_vector(rng, n, 0.2), random_vector(rng, n, 0.5);
  dynamics::Workspace ws(model);
  Eigen::VectorXd u = dynamics::gravity_torques(model, ws, x0.head(n)) + random_vector(rng, n, 2.0);
  for (const int p : split.platform()) u[p] = random_vector(rng, 1, 0.8)[0];
  const double h = 0.06;

  ASSERT_EQ(integrator.integrate(x0, u, h), ShootingStatus::kSuccess) << integrator.message();
  const Eigen::VectorXd x = integrator.x();
  const Eigen::MatrixXd dx_dx0 = integrator.dx_dx0(), dx_du = integrator.dx_du();
  const Eigen::VectorXd dx_dh = integrator.dx_dh();

  const double step = 1e-4;
  auto end_state = [&](const Eigen::VectorXd& xs, const Eigen::VectorXd& us, double hs) {
    EXPECT_EQ(integrator.integrate(xs, us, hs), ShootingStatus::kSuccess) << integrator.message();
    return Eigen::VectorXd(integrator.x());
  };
  Eigen::MatrixXd fd_x0(2 * n, 2 * n), fd_u(2 * n, n);
  for (int j = 0; j < 2 * n; ++j) {
    Eigen::VectorXd xp = x0, xm = x0;
    xp[j] += step;
    xm[j] -= step;
    fd_x0.col(j) = (end_state(xp, u, h) - end_state(xm, u, h)) / (2 * step);
  }
  for (int j = 0; j < n; ++j) {
    Eigen::VectorXd up = u, um = u;
    up[j] += step;
    um[j] -= step;
    fd_u.col(j) = (end_state(x0, up, h) - end_state(x0, um, h)) / (2 * step);
  }
  const Eigen::VectorXd fd_h =
      (end_state(x0, u, h + step) - end_state(x0, u, h - step)) / (2 * step);
  expect_close(dx_dx0, fd_x0, 1e-5, "dx/dx0");
  expect_close(dx_du, fd_u, 1e-5, "dx/du");
  expect_close(dx_dh, fd_h, 1e-5, "dx/dh");
  // The platform follows its accelerations exactly: q_p(h) = q_p + qd_p h + u_p h^2 / 2.
  for (const int p : split.platform()) {
    EXPECT_NEAR(x[p], x0[p] + x0[n + p] * h + u[p] * h * h / 2, 1e-8);
    EXPECT_NEAR(x[n + p], x0[n + p] + u[p] * h, 1e-8);
  }
}

// Robot A's arm swinging freely under gravity (zero efforts) for a second while the platform and
// the lift are held still (prescribed zero acceleration, at rest): they do no work, so the total
// energy is conserved. Ten calls of 0.1 s, each starting where the last ended.
TEST_P(ShootingMethods, FreeArmConservesEnergy) {
  const auto robot = test::robot("robot_a");
  const auto& model = *robot.model;
  const int n = model.nv();
  const auto split =
      dynamics::HybridSplit::from_names(model, {"base_x", "base_y", "base_yaw", "lift"});
  ShootingIntegrator integrator(robot.model, split, settings());
  dynamics::Workspace ws(model);
  auto energy = [&](const Eigen::VectorXd& x) {
    return dynamics::kinetic_energy(model, ws, x.head(n), x.tail(n)) +
           dynamics::potential_energy(model, ws, x.head(n));
  };
  std::mt19937 rng(3);
  Eigen::VectorXd x(2 * n);
  x << *robot.home, random_vector(rng, n, 0.5);
  for (const int p : split.platform()) x[n + p] = 0.0;
  const Eigen::VectorXd x0 = x;
  const double e0 = energy(x0);
  double kinetic_max = 0.0;
  for (int k = 0; k < 10; ++k) {
    ASSERT_EQ(integrator.integrate(x, Eigen::VectorXd::Zero(n), 0.1), ShootingStatus::kSuccess)
        << integrator.message();
    x = integrator.x();
    kinetic_max = std::max(kinetic_max, dynamics::kinetic_energy(model, ws, x.head(n), x.tail(n)));
  }
  // The arm did move (energy was exchanged), and the balance holds to the tolerances.
  EXPECT_GT(kinetic_max, 10.0);
  EXPECT_NEAR(energy(x), e0, 1e-8 * kinetic_max);
  for (const int p : split.platform()) {
    EXPECT_EQ(x[p], x0[p]) << model.joint(p).name;
    EXPECT_EQ(x[n + p], 0.0) << model.joint(p).name;
  }
}

// Names like BdfStaggered.
std::string case_name(const ::testing::TestParamInfo<ShootingMethods::ParamType>& param) {
  const auto& [method, corrector] = param.param;
  return std::string(method == LinearMultistep::kBdf ? "Bdf" : "Adams") +
         (corrector == SensitivityCorrector::kStaggered ? "Staggered" : "Simultaneous");
}

INSTANTIATE_TEST_SUITE_P(
    Methods, ShootingMethods,
    ::testing::Values(std::tuple(LinearMultistep::kBdf, SensitivityCorrector::kStaggered),
                      std::tuple(LinearMultistep::kBdf, SensitivityCorrector::kSimultaneous),
                      std::tuple(LinearMultistep::kAdams, SensitivityCorrector::kStaggered)),
    case_name);

// Once the integrator exists, calls allocate nothing on the C++ side (CVODES' own C buffers
// are made at construction).
TEST(ShootingIntegrator, CallsDoNotAllocate) {
  const auto robot = test::robot("robot_a");
  const int n = robot.model->nv();
  ShootingIntegrator fd(robot.model, dynamics::HybridSplit(*robot.model, {0, 1, 2}));
  ShootingIntegrator chain(n);
  Eigen::VectorXd x0(2 * n);
  x0 << *robot.home, Eigen::VectorXd::Constant(n, 0.1);
  const Eigen::VectorXd u = Eigen::VectorXd::Constant(n, 0.5);
  const long before = tandem::testing::allocation_count();
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(fd.integrate(x0, u, 0.05), ShootingStatus::kSuccess) << fd.message();
    EXPECT_EQ(chain.integrate(x0, u, 0.05), ShootingStatus::kSuccess) << chain.message();
  }
  EXPECT_EQ(fd.integrate(x0.head(n), u, 0.05), ShootingStatus::kInvalidInput);
  EXPECT_EQ(tandem::testing::allocation_count() - before, 0);
}

// A simulator's step: without sensitivities the states are the same, and external wrenches
// reach the dynamics (the end state's derivative is f with the wrench).
TEST(ShootingIntegrator, StatesOnlyAndWrenches) {
  const auto robot = test::robot("robot_a");
  const auto& model = *robot.model;
  const int n = model.nv();
  const dynamics::HybridSplit none(model, {});
  ShootingSettings states_only;
  states_only.sensitivities = false;
  ShootingIntegrator with(robot.model, none), without(robot.model, none, states_only);
  Eigen::VectorXd x0(2 * n);
  x0 << *robot.home, Eigen::VectorXd::Constant(n, 0.1);
  dynamics::Workspace ws(model);
  const Eigen::VectorXd u = dynamics::gravity_torques(model, ws, *robot.home);
  ASSERT_EQ(with.integrate(x0, u, 0.05), ShootingStatus::kSuccess) << with.message();
  ASSERT_EQ(without.integrate(x0, u, 0.05), ShootingStatus::kSuccess) << without.message();
  EXPECT_LT((with.x() - without.x()).norm(), 1e-7);
  EXPECT_EQ(without.statistics().sensitivity_rhs_evaluations, 0);
  dynamics::FrameWrench weight;
  weight.frame = robot.tcp_frames[0];
  weight.wrench.head<3>() = 5.0 * model.gravity();
  const std::vector<dynamics::FrameWrench> wrenches = {weight};
  ASSERT_EQ(without.integrate(x0, u, 0.05, wrenches), ShootingStatus::kSuccess);
  const Eigen::VectorXd x = without.x();
  const Eigen::VectorXd expected =
      dynamics::hybrid_dynamics(model, ws, none, x.head(n), x.tail(n), u, wrenches);
  EXPECT_LT((without.dx_dh().tail(n) - expected).norm(), 1e-9 * (1.0 + expected.norm()));
  EXPECT_GT((x - with.x()).norm(), 1e-4);  // the weight pulls the arm down
  ShootingIntegrator chain(n);
  EXPECT_EQ(chain.integrate(x0, u, 0.05, wrenches), ShootingStatus::kInvalidInput);
}

TEST(ShootingIntegrator, BadInputIsAStatus) {
  const int n = 2;
  ShootingIntegrator integrator(n);
  const Eigen::VectorXd x0 = Eigen::VectorXd::Ones(2 * n), u = Eigen::VectorXd::Ones(n);
  const double nan = std::nan(""), inf = std::numeric_limits<double>::infinity();
  auto expect_invalid = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& v, double h,
                            const std::string& fragment) {
    EXPECT_EQ(integrator.integrate(x, v, h), ShootingStatus::kInvalidInput);
    EXPECT_NE(std::string(integrator.message()).find(fragment), std::string::npos)
        << integrator.message();
  };
  expect_invalid(Eigen::VectorXd::Ones(3), u, 0.1, "x0 has size 3");
  expect_invalid(x0, Eigen::VectorXd::Ones(3), 0.1, "u 3, expected 4 and 2");
  Eigen::VectorXd x_nan = x0;
  x_nan[1] = nan;
  expect_invalid(x_nan, u, 0.1, "finite");
  expect_invalid(x0, Eigen::VectorXd::Constant(n, inf), 0.1, "finite");
  expect_invalid(x0, u, nan, "h = nan");
  expect_invalid(x0, u, -0.1, "h = -0.1");
  // The integrator stays usable.
  ASSERT_EQ(integrator.integrate(x0, u, 0.1), ShootingStatus::kSuccess);
  EXPECT_STREQ(integrator.message(), "");

  ShootingSettings few;
  few.max_steps = 2;
  ShootingIntegrator starved(n, few);
  EXPECT_EQ(starved.integrate(x0, u, 10.0), ShootingStatus::kTooMuchWork);
  EXPECT_NE(std::string(starved.message()).find("CVODE"), std::string::npos) << starved.message();
}

TEST(ShootingIntegrator, ConstructionChecksItsArguments) {
  const auto robot = test::robot("robot_a");
  using tandem::testing::expect_error;
  ShootingSettings bad;
  bad.rtol = 0.0;
  expect_error([&] { ShootingIntegrator(3, bad); }, {"'rtol' is 0"});
  bad = {};
  bad.atol = std::nan("");
  expect_error([&] { ShootingIntegrator(3, bad); }, {"'atol'"});
  bad = {};
  bad.max_steps = 0;
  expect_error([&] { ShootingIntegrator(3, bad); }, {"'max_steps'"});
  expect_error([] { ShootingIntegrator(0); }, {"nv is 0"});
  const auto slider = test::slider(1.0);
  expect_error([&] { ShootingIntegrator(robot.model, dynamics::HybridSplit(*slider.model, {0})); },
               {"the split has 1 joints"});
}

}  // namespace
}  // namespace tandem::planner
