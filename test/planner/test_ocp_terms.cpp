// Every term of the collocation NLP (ocp/*.hpp) on its own, one factory for all: on random points
// near the guess of problems of robots A and B that hold every term (defects of both models and
// both transcriptions, targets, grasps of both forms, sphere pairs, obstacle boxes, the costs),
// the term writes exactly the rows and entries it declares, and its Jacobian, gradient and
// Lagrangian Hessian equal central finite differences of its value.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <set>

#include <octomap/OcTree.h>

#include "ocp/collocation_nlp.hpp"
#include "tandem/planner/obstacle_map.hpp"
#include "tandem/planner/ocp_nlp.hpp"
#include "tandem/planner/scenario.hpp"

namespace tandem::planner {
namespace {

using internal::CollocationNlp;
using internal::Entries;
using internal::KnotHessian;
using internal::Sparsity;
using internal::Term;
using Ipopt::Index;

constexpr double kStep = 1e-5;  // central differences; see test_ocp_nlp.cpp

// The term's rows, its constraint values (NaN elsewhere) and its cost at x.
struct Evaluation {
  std::vector<double> g;
  double f = 0.0;
};

class TermCheck {
 public:
  TermCheck(CollocationNlp& nlp, Term& term, Index n, Index m) : nlp_(nlp), t_(term), n_(n), m_(m) {
    t_.declare_rows(rows_);
    t_.declare_jacobian(jac_);
    t_.declare_hessian(hess_);
    std::vector<int> knots;
    t_.hessian_knots(knots);
    knots_ = std::set<int>(knots.begin(), knots.end());
  }

  Evaluation evaluate(const std::vector<double>& x) {
    Evaluation e;
    e.g.assign(static_cast<size_t>(m_), std::numeric_limits<double>::quiet_NaN());
    EXPECT_TRUE(t_.value(x.data(), e.g.data())) << t_.name();
    EXPECT_TRUE(t_.cost(x.data(), e.f)) << t_.name();
    return e;
  }

  // The rows written are the rows declared.
  void rows(const std::vector<double>& x) {
    const Evaluation e = evaluate(x);
    std::set<Index> written;
    for (Index i = 0; i < m_; ++i)
      if (!std::isnan(e.g[static_cast<size_t>(i)])) written.insert(i);
    EXPECT_EQ(written, std::set<Index>(rows_.begin(), rows_.end())) << t_.name();
  }

  // Dense Jacobian of the term's rows from its entries (checked against the declaration).
  Eigen::MatrixXd jacobian(const std::vector<double>& x) {
    std::vector<double> values(jac_.size());
    Entries e(values.data(), &jac_, true);
    e.begin(&t_.name(), 0);
    EXPECT_NO_THROW(EXPECT_TRUE(t_.jacobian(x.data(), e)));
    EXPECT_EQ(static_cast<size_t>(e.next()), jac_.size()) << t_.name();
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(m_, n_);
    for (size_t i = 0; i < values.size(); ++i) J(jac_.rows[i], jac_.cols[i]) += values[i];
    return J;
  }

  std::vector<double> gradient(const std::vector<double>& x) {
    std::vector<double> grad(static_cast<size_t>(n_), 0.0);
    t_.add_gradient(x.data(), grad.data());
    return grad;
  }

  // Dense symmetric Hessian of obj f + lambda . g: its own entries, then its knots' blocks.
  Eigen::MatrixXd hessian(const std::vector<double>& x, double obj, const std::vector<double>& l) {
    Sparsity knots_declared;
    for (const int k : knots_) KnotHessian::declare(nlp_.layout(), k, knots_declared);
    std::vector<double> values(hess_.size()), knot_values(knots_declared.size());
    Entries e(values.data(), &hess_, true);
    e.begin(&t_.name(), 0);
    EXPECT_NO_THROW(EXPECT_TRUE(t_.hessian(x.data(), obj, l.data(), e)));
    EXPECT_EQ(static_cast<size_t>(e.next()), hess_.size()) << t_.name();
    KnotHessian H(nlp_.layout());
    Entries ek(knot_values.data(), &knots_declared, true);
    ek.begin(&t_.name(), 0);
    for (const int k : knots_) {
      H.zero();
      EXPECT_TRUE(nlp_.kinematics().set(x.data(), k));
      t_.knot_hessian(k, obj, l.data(), H);
      EXPECT_NO_THROW(H.emit(ek, k));
    }
    Eigen::MatrixXd D = Eigen::MatrixXd::Zero(n_, n_);
    auto add = [&](const Sparsity& s, const std::vector<double>& v) {
      for (size_t i = 0; i < v.size(); ++i) {
        EXPECT_GE(s.rows[i], s.cols[i]) << t_.name() << ": Hessian entries are lower";
        D(s.rows[i], s.cols[i]) += v[i];
        if (s.rows[i] != s.cols[i]) D(s.cols[i], s.rows[i]) += v[i];
      }
    };
    add(hess_, values);
    add(knots_declared, knot_values);
    return D;
  }

  // The term against central differences of its value at x: rows, Jacobian, gradient and (with
  // `hessian`) the Lagrangian Hessian for random multipliers of its rows.
  void derivatives(const std::vector<double>& x, bool hessian, std::mt19937& rng) {
    rows(x);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<double> lambda(static_cast<size_t>(m_), 0.0);
    for (const Index r : rows_) lambda[static_cast<size_t>(r)] = u(rng);
    const double obj = 0.7;
    const Eigen::MatrixXd J = jacobian(x);
    const std::vector<double> grad = gradient(x);
    const Eigen::MatrixXd H = hessian ? this->hessian(x, obj, lambda) : Eigen::MatrixXd();
    auto lagrangian_gradient = [&](const std::vector<double>& at) {
      const Eigen::MatrixXd Ja = jacobian(at);
      const std::vector<double> ga = gradient(at);
      Eigen::VectorXd out = Ja.transpose() * Eigen::Map<const Eigen::VectorXd>(lambda.data(), m_);
      for (Index j = 0; j < n_; ++j) out[j] += obj * ga[static_cast<size_t>(j)];
      return out;
    };
    double worst_j = 0.0, worst_f = 0.0, worst_h = 0.0;
    for (Index j = 0; j < n_; ++j) {
      std::vector<double> xp = x, xm = x;
      xp[static_cast<size_t>(j)] += kStep;
      xm[static_cast<size_t>(j)] -= kStep;
      const Evaluation ep = evaluate(xp), em = evaluate(xm);
      for (const Index i : rows_) {
        const double fd =
            (ep.g[static_cast<size_t>(i)] - em.g[static_cast<size_t>(i)]) / (2 * kStep);
        worst_j = std::max(worst_j, std::abs(fd - J(i, j)) / (1.0 + std::abs(fd)));
        EXPECT_LT(std::abs(fd - J(i, j)) / (1.0 + std::abs(fd)), 1e-6)
            << t_.name() << ": Jacobian row " << i << " column " << j << " fd " << fd
            << " analytic " << J(i, j) << (J(i, j) == 0.0 ? " (not declared or zero)" : "");
      }
      const double fd_f = (ep.f - em.f) / (2 * kStep);
      worst_f = std::max(worst_f, std::abs(fd_f - grad[static_cast<size_t>(j)]));
      if (!hessian) continue;
      const Eigen::VectorXd lp = lagrangian_gradient(xp), lm = lagrangian_gradient(xm);
      for (Index i = 0; i < n_; ++i) {
        const double fd = (lp[i] - lm[i]) / (2 * kStep);
        worst_h = std::max(worst_h, std::abs(fd - H(i, j)) / (1.0 + std::abs(fd)));
      }
    }
    EXPECT_LT(worst_j, 1e-6) << t_.name();
    EXPECT_LT(worst_f, 1e-6) << t_.name() << ": gradient";
    EXPECT_LT(worst_h, 1e-5) << t_.name() << ": Hessian";
  }

 private:
  CollocationNlp& nlp_;
  Term& t_;
  Index n_, m_;
  std::vector<Index> rows_;
  Sparsity jac_, hess_;
  std::set<int> knots_;
};

// Every term of a scenario's NLP at `points` random points near its guess (seeded), every row
// of the NLP a term's. Returns the names of the terms that have rows or a cost, for the callers'
// checks.
std::set<std::string> check_terms(const std::string& name, int intervals,
                                  const std::function<void(Scenario&)>& edit = {}, int points = 1) {
  Scenario s =
      load_scenario(std::string(TANDEM_SOURCE_DIR) + "/config/scenarios/" + name + ".yaml");
  s.settings.intervals = intervals;
  s.settings.posture_weight = 0.3;  // large enough that a wrong posture term shows
  if (edit) edit(s);
  std::vector<double> guess;
  std::string error;
  const Ipopt::SmartPtr<Ipopt::TNLP> tnlp = make_ocp_nlp(s.problem, s.settings, guess, error);
  EXPECT_TRUE(Ipopt::IsValid(tnlp)) << error;
  if (!Ipopt::IsValid(tnlp)) return {};
  auto* nlp = dynamic_cast<CollocationNlp*>(Ipopt::GetRawPtr(tnlp));
  EXPECT_NE(nlp, nullptr);
  if (!nlp) return {};
  nlp->check_terms = true;
  Index n, m, nnz_j, nnz_h;
  Ipopt::TNLP::IndexStyleEnum style;
  EXPECT_TRUE(nlp->get_nlp_info(n, m, nnz_j, nnz_h, style));
  std::set<std::string> active;
  std::mt19937 rng(61);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int point = 0; point < points; ++point) {
    std::vector<double> x = guess;
    for (double& v : x) v += 1e-3 * u(rng);
    for (Term* t : nlp->terms()) {
      TermCheck check(*nlp, *t, n, m);
      SCOPED_TRACE(name + ": term '" + t->name() + "', point " + std::to_string(point));
      check.derivatives(x, s.settings.model != DynamicsModel::kForwardDynamics, rng);
      std::vector<Index> rows;
      t->declare_rows(rows);
      double f = 0.0;
      t->cost(x.data(), f);
      if (!rows.empty() || f != 0.0) active.insert(t->name());
    }
  }
  return active;
}

TEST(OcpTerms, ReachWithOrientationAndPosture) {
  const auto terms = check_terms("robot_a_point_to_point", 3, {}, 3);
  for (const char* t : {"trapezoidal defects", "phase durations", "pose targets", "sphere pairs",
                        "time", "effort", "posture"})
    EXPECT_TRUE(terms.count(t)) << t;
}

TEST(OcpTerms, WaypointsWithTimeOnly) {
  check_terms("robot_a_waypoints", 2, [](Scenario& s) { s.settings.cost = Cost::kTime; });
}

TEST(OcpTerms, TwoRobotsInterRobotPairs) {
  check_terms("two_robots_meet", 2);
}

TEST(OcpTerms, RigidAndPaperGrasps) {
  EXPECT_TRUE(check_terms("cooperative_panel", 2).count("grasp links"));
  check_terms("cooperative_panel", 2,
              [](Scenario& s) { s.problem.grasps[0].form = GraspForm::kPaper; });
}

TEST(OcpTerms, HermiteSimpson) {
  EXPECT_TRUE(check_terms("robot_a_point_to_point", 3, [](Scenario& s) {
                s.settings.transcription = Transcription::kHermiteSimpson;
                s.settings.effort_weight = 0.3;  // large enough that a wrong effort term shows
              }).count("Hermite-Simpson defects"));
  check_terms("cooperative_panel", 2,
              [](Scenario& s) { s.settings.transcription = Transcription::kHermiteSimpson; });
}

TEST(OcpTerms, ObstacleBoxes) {
  EXPECT_TRUE(check_terms("robot_a_point_to_point_room", 3).count("obstacle boxes"));
  check_terms("cooperative_panel_room", 2);
}

TEST(OcpTerms, ForwardDynamicsDefects) {
  EXPECT_TRUE(check_terms("robot_a_point_to_point", 3, [](Scenario& s) {
                s.settings.model = DynamicsModel::kForwardDynamics;
              }).count("forward-dynamics defects"));
  check_terms("cooperative_panel", 2, [](Scenario& s) {
    s.settings.model = DynamicsModel::kForwardDynamics;
    s.settings.effort_weight = 1e-2;
  });
}

// The driver's check finds a term that writes other entries than it declared.
TEST(OcpTerms, EntriesOutsideTheDeclarationAreCaught) {
  Sparsity declared;
  declared.add(0, 1);
  declared.add(2, 3);
  std::vector<double> values(2);
  const std::string name = "a term";
  Entries e(values.data(), &declared, true);
  e.begin(&name, 0);
  e.put(0, 1, 1.0);
  EXPECT_THROW(e.put(2, 4, 1.0), std::logic_error);
  Entries past(values.data(), &declared, true);
  past.begin(&name, 2);
  EXPECT_THROW(past.put(0, 1, 1.0), std::logic_error);
}

}  // namespace
}  // namespace tandem::planner
