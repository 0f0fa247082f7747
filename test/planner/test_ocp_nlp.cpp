// Every derivative Ipopt is given, against central finite differences of the functions, through
// the TNLP interface itself: the cost gradient, the constraint Jacobian and the Lagrangian
// Hessian. test_ocp_terms.cpp checks each term of the collocation NLP alone; here the NLPs as
// assembled (the driver's stacking of the terms, multiple shooting), on problems that hold every
// term. The FD model has no Hessian (Ipopt approximates it), so its checks stop at the Jacobian.
#include <gtest/gtest.h>

#include <iomanip>
#include <random>
#include <sstream>

#include <octomap/OcTree.h>

#include "allocation_probe.hpp"
#include "tandem/planner/obstacle_map.hpp"
#include "tandem/planner/ocp_nlp.hpp"
#include "tandem/planner/scenario.hpp"
#include "test_problems.hpp"

namespace tandem::planner {
namespace {

using Ipopt::Index;

struct Sparse {
  std::vector<Index> rows, cols;
  std::vector<double> values;
};

struct DerivativeCheck {
  bool hessian = true;               ///< false for NLPs with a limited-memory Hessian
  double jacobian_tolerance = 1e-6;  ///< relative, per entry
  /// Of the central differences: 1e-5 rather than 1e-6, because the FD defects with a
  /// workpiece's weight lose 1e-6 to roundoff at 1e-6 (light wrists: 1e3-1e4 rad/s^2 per N m),
  /// and every other check is tighter too.
  double step = 1e-5;
};

void check_derivatives(Ipopt::TNLP& nlp, std::vector<double> x, const DerivativeCheck& check = {}) {
  Index n, m, nnz_j, nnz_h;
  Ipopt::TNLP::IndexStyleEnum style;
  ASSERT_TRUE(nlp.get_nlp_info(n, m, nnz_j, nnz_h, style));
  ASSERT_EQ(static_cast<Index>(x.size()), n);
  std::mt19937 rng(61);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // Off the guess's symmetric points, and inside the bounds' interior where it can be.
  for (double& v : x) v += 1e-3 * u(rng);
  std::vector<double> lambda(static_cast<size_t>(m));
  for (double& l : lambda) l = u(rng);
  const double obj_factor = 0.7;

  auto g = [&](const std::vector<double>& at) {
    std::vector<double> out(static_cast<size_t>(m));
    EXPECT_TRUE(nlp.eval_g(n, at.data(), true, m, out.data()));
    return out;
  };
  auto f = [&](const std::vector<double>& at) {
    double out = 0.0;
    EXPECT_TRUE(nlp.eval_f(n, at.data(), true, out));
    return out;
  };
  auto jacobian = [&](const std::vector<double>& at) {
    Sparse J;
    J.rows.resize(static_cast<size_t>(nnz_j));
    J.cols.resize(static_cast<size_t>(nnz_j));
    J.values.resize(static_cast<size_t>(nnz_j));
    EXPECT_TRUE(nlp.eval_jac_g(n, nullptr, true, m, nnz_j, J.rows.data(), J.cols.data(), nullptr));
    EXPECT_TRUE(nlp.eval_jac_g(n, at.data(), true, m, nnz_j, nullptr, nullptr, J.values.data()));
    return J;
  };
  // Gradient of the Lagrangian obj_factor f + lambda . g, from the analytic derivatives.
  auto lagrangian_gradient = [&](const std::vector<double>& at) {
    std::vector<double> grad(static_cast<size_t>(n));
    EXPECT_TRUE(nlp.eval_grad_f(n, at.data(), true, grad.data()));
    for (double& v : grad) v *= obj_factor;
    const Sparse J = jacobian(at);
    for (size_t e = 0; e < J.values.size(); ++e)
      grad[static_cast<size_t>(J.cols[e])] += lambda[static_cast<size_t>(J.rows[e])] * J.values[e];
    return grad;
  };

  // Dense copies (duplicates summed, as Ipopt does).
  const Sparse J = jacobian(x);
  Eigen::MatrixXd Jd = Eigen::MatrixXd::Zero(m, n);
  for (size_t e = 0; e < J.values.size(); ++e) Jd(J.rows[e], J.cols[e]) += J.values[e];
  Eigen::MatrixXd Hd = Eigen::MatrixXd::Zero(n, n);
  Sparse H;
  if (!check.hessian) nnz_h = 0;
  H.rows.resize(static_cast<size_t>(nnz_h));
  H.cols.resize(static_cast<size_t>(nnz_h));
  H.values.resize(static_cast<size_t>(nnz_h));
  if (check.hessian) {
    ASSERT_TRUE(nlp.eval_h(n, nullptr, true, obj_factor, m, lambda.data(), true, nnz_h,
                           H.rows.data(), H.cols.data(), nullptr));
    ASSERT_TRUE(nlp.eval_h(n, x.data(), true, obj_factor, m, lambda.data(), true, nnz_h, nullptr,
                           nullptr, H.values.data()));
  }
  for (size_t e = 0; e < H.values.size(); ++e) {
    ASSERT_GE(H.rows[e], H.cols[e]) << "Hessian entries must be in the lower triangle";
    Hd(H.rows[e], H.cols[e]) += H.values[e];
    if (H.rows[e] != H.cols[e]) Hd(H.cols[e], H.rows[e]) += H.values[e];
  }
  std::vector<double> grad_f(static_cast<size_t>(n));
  ASSERT_TRUE(nlp.eval_grad_f(n, x.data(), true, grad_f.data()));

  const double h = check.step;
  double worst_j = 0.0, worst_h = 0.0, worst_f = 0.0;
  for (Index j = 0; j < n; ++j) {
    std::vector<double> xp = x, xm = x;
    xp[static_cast<size_t>(j)] += h;
    xm[static_cast<size_t>(j)] -= h;
    worst_f =
        std::max(worst_f, std::abs((f(xp) - f(xm)) / (2 * h) - grad_f[static_cast<size_t>(j)]));
    const std::vector<double> gp = g(xp), gm = g(xm);
    for (Index i = 0; i < m; ++i) {
      const double fd = (gp[static_cast<size_t>(i)] - gm[static_cast<size_t>(i)]) / (2 * h);
      const double e = std::abs(fd - Jd(i, j)) / (1.0 + std::abs(fd));
      if (e > worst_j) worst_j = e;
      EXPECT_LT(e, check.jacobian_tolerance)
          << "Jacobian row " << i << " column " << j << " fd " << fd << " analytic " << Jd(i, j);
    }
    if (!check.hessian) continue;
    const std::vector<double> lp = lagrangian_gradient(xp), lm = lagrangian_gradient(xm);
    for (Index i = 0; i < n; ++i) {
      const double fd = (lp[static_cast<size_t>(i)] - lm[static_cast<size_t>(i)]) / (2 * h);
      const double e = std::abs(fd - Hd(i, j)) / (1.0 + std::abs(fd));
      if (e > worst_h) worst_h = e;
      EXPECT_LT(e, 1e-5) << "Hessian row " << i << " column " << j;
    }
  }
  EXPECT_LT(worst_f, 1e-6);
  auto scientific = [](double v) {
    std::ostringstream s;
    s << std::scientific << std::setprecision(2) << v;
    return s.str();
  };
  ::testing::Test::RecordProperty("worst_jacobian", scientific(worst_j));
  if (check.hessian) ::testing::Test::RecordProperty("worst_hessian", scientific(worst_h));
}

void check_scenario(const std::string& name, int intervals,
                    const std::function<void(Scenario&)>& edit = {},
                    const DerivativeCheck& check = {}) {
  Scenario s =
      load_scenario(std::string(TANDEM_SOURCE_DIR) + "/config/scenarios/" + name + ".yaml");
  s.settings.intervals = intervals;
  if (edit) edit(s);
  std::vector<double> guess;
  std::string error;
  const Ipopt::SmartPtr<Ipopt::TNLP> nlp = make_ocp_nlp(s.problem, s.settings, guess, error);
  ASSERT_TRUE(Ipopt::IsValid(nlp)) << error;
  DerivativeCheck with = check;
  with.hessian = with.hessian && s.settings.model != DynamicsModel::kForwardDynamics;
  check_derivatives(*nlp, guess, with);
}

TEST(OcpNlp, DerivativesOfAReachWithOrientation) {
  check_scenario("robot_a_point_to_point", 3);
}

TEST(OcpNlp, DerivativesOfHermiteSimpsonWithTwoPhasesAndGrasps) {
  check_scenario("cooperative_panel", 2,
                 [](Scenario& s) { s.settings.transcription = Transcription::kHermiteSimpson; });
  check_scenario("robot_a_waypoints", 2,
                 [](Scenario& s) { s.settings.transcription = Transcription::kHermiteSimpson; });
}

// A block of 4 x 4 x 4 voxels below robot A's target and a post beside its path: the arm's
// spheres see faces, edges and corners of voxel boxes, some within reach of the exact distance,
// some where the rows level off.
std::shared_ptr<const ObstacleMap> block_below_the_target() {
  octomap::OcTree tree(0.05);
  for (int x = 0; x < 4; ++x)
    for (int y = 0; y < 4; ++y)
      for (int z = 0; z < 4; ++z)
        tree.updateNode(
            octomap::point3d(0.875f + 0.05f * x, -0.225f + 0.05f * y, 0.675f + 0.05f * z), true);
  for (int z = 0; z < 30; ++z)
    tree.updateNode(octomap::point3d(0.775f, 0.475f, 0.025f + 0.05f * z), true);
  return make_obstacle_map(tree);
}

// Obstacle rows: every robot sphere against occupied voxels at every knot; on the room scenarios
// (walls, the table, the panel stack; both robots) and on the block, which the arm comes close to.
TEST(OcpNlp, DerivativesWithObstacles) {
  check_scenario("robot_a_point_to_point", 3,
                 [](Scenario& s) { s.problem.obstacles = block_below_the_target(); });
  check_scenario("robot_a_point_to_point_room", 3);
  check_scenario("cooperative_panel_room", 2);
}

// FD: the velocity defects through the hybrid dynamics' derivatives, which touch every joint of
// a robot at both knots; platform joints by acceleration, arm joints by torque.
TEST(OcpNlp, ForwardDynamicsDerivativesOfTheCooperativePanel) {
  check_scenario("cooperative_panel", 2, [](Scenario& s) {
    s.settings.model = DynamicsModel::kForwardDynamics;
    s.settings.effort_weight = 1e-2;
  });
}

// One evaluation of every function and Jacobian Ipopt asks for, and of the Hessian with INT,
// allocates nothing once the NLP is built, with either dynamics model and with obstacle rows (all
// buffers, the FD derivative blocks too, are sized at construction).
TEST(OcpNlp, EvaluationsDoNotAllocate) {
  for (const DynamicsModel model : {DynamicsModel::kIntegrator, DynamicsModel::kForwardDynamics}) {
    Scenario s =
        load_scenario(std::string(TANDEM_SOURCE_DIR) + "/config/scenarios/two_robots_meet.yaml");
    s.settings.intervals = 4;
    s.settings.model = model;
    s.problem.obstacles =
        load_obstacle_map(std::string(TANDEM_SOURCE_DIR) + "/config/maps/room.bt");
    std::vector<double> x;
    std::string error;
    const Ipopt::SmartPtr<Ipopt::TNLP> nlp = make_ocp_nlp(s.problem, s.settings, x, error);
    ASSERT_TRUE(Ipopt::IsValid(nlp)) << error;
    Index n, m, nnz_j, nnz_h;
    Ipopt::TNLP::IndexStyleEnum style;
    ASSERT_TRUE(nlp->get_nlp_info(n, m, nnz_j, nnz_h, style));
    std::vector<double> g(static_cast<size_t>(m)), grad(static_cast<size_t>(n)),
        jac(static_cast<size_t>(nnz_j));
    std::vector<double> lambda(static_cast<size_t>(m), 0.5), hess(static_cast<size_t>(nnz_h));
    double f = 0.0;
    const long before = tandem::testing::allocation_count();
    EXPECT_TRUE(nlp->eval_f(n, x.data(), true, f));
    EXPECT_TRUE(nlp->eval_grad_f(n, x.data(), false, grad.data()));
    EXPECT_TRUE(nlp->eval_g(n, x.data(), false, m, g.data()));
    EXPECT_TRUE(nlp->eval_jac_g(n, x.data(), false, m, nnz_j, nullptr, nullptr, jac.data()));
    if (model == DynamicsModel::kIntegrator) {  // FD has no Hessian (limited-memory)
      EXPECT_TRUE(nlp->eval_h(n, x.data(), false, 1.0, m, lambda.data(), false, nnz_h, nullptr,
                              nullptr, hess.data()));
    }
    EXPECT_EQ(tandem::testing::allocation_count() - before, 0)
        << (model == DynamicsModel::kIntegrator ? "INT" : "FD");
  }
}

// Multiple shooting (SA): the continuity Jacobian comes from CVODES' sensitivities, which are
// those of the exact flow, not of the discrete integration; tight integration tolerances make the
// two agree to the finite differences' accuracy. INT's flow is quadratic in time and integrated
// to rounding. No Hessian: SA uses the limited-memory approximation.
TEST(OcpNlp, DerivativesOfMultipleShootingInt) {
  check_scenario("robot_a_point_to_point", 3,
                 [](Scenario& s) { s.settings.transcription = Transcription::kMultipleShooting; },
                 {.hessian = false});
}

// FD on a cart with a pendulum (platform joint by acceleration, the pendulum by torque) through
// two waypoints, J2: robot A's FD intervals at these tolerances take minutes of finite
// differences. Steps of 1e-4 keep the integration error (rtol 1e-11) below the tolerance.
TEST(OcpNlp, DerivativesOfMultipleShootingFd) {
  const auto robot = test::cart_pendulum();
  const int tip = robot.tcp_frames[0];
  dynamics::SE3 a, b;
  a.p = {0.6, 0.0, 0.7};
  b.p = {0.2, 0.0, 0.9};
  const OcpProblem problem{
      {{&robot, Eigen::Vector2d(0.0, 0.3), {{tip, a, false, 0}, {tip, b, false, 1}}}}, {}};
  OcpSettings settings;
  settings.transcription = Transcription::kMultipleShooting;
  settings.model = DynamicsModel::kForwardDynamics;
  settings.intervals = 3;
  settings.effort_weight = 1e-2;
  settings.shooting.rtol = 1e-11;
  settings.shooting.atol = 1e-13;
  std::vector<double> guess;
  std::string error;
  const Ipopt::SmartPtr<Ipopt::TNLP> nlp = make_ocp_nlp(problem, settings, guess, error);
  ASSERT_TRUE(Ipopt::IsValid(nlp)) << error;
  check_derivatives(*nlp, guess, {.hessian = false, .jacobian_tolerance = 1e-5, .step = 1e-4});
}

TEST(OcpNlp, MultipleShootingRejectsTwoRobots) {
  Scenario s =
      load_scenario(std::string(TANDEM_SOURCE_DIR) + "/config/scenarios/two_robots_meet.yaml");
  s.settings.transcription = Transcription::kMultipleShooting;
  std::vector<double> guess;
  std::string error;
  EXPECT_FALSE(Ipopt::IsValid(make_ocp_nlp(s.problem, s.settings, guess, error)));
  EXPECT_EQ(error, "multiple shooting supports one robot");
}

}  // namespace
}  // namespace tandem::planner
