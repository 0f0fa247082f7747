#include "shooting_nlp.hpp"

#include "nlp_shared.hpp"
#include "ocp/phase_durations.hpp"
#include "ocp/pose_targets.hpp"
#include "ocp/sphere_pair_rows.hpp"

#include <IpSolveStatistics.hpp>
#include <chrono>
#include <memory>
#include <optional>

#include "tandem/dynamics/collision.hpp"
#include "tandem/dynamics/hybrid_dynamics.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "tandem/planner/pose_error.hpp"
#include "tandem/planner/shooting_integrator.hpp"

namespace tandem::planner::internal {
namespace {

using Ipopt::Index;
using Ipopt::Number;

// Multiple shooting of one robot (nv joints), like the paper's SA in CasADi: nodes k = 0..K
// (K = P N intervals, P phases of N), variables node after node [q_k (nv), qd_k (nv), u_k (nv)]
// with no control after the last node, then the interval durations h_0..h_(K-1), kept equal
// within each phase by linking rows (as the collocation NLP does). u_k is constant over interval
// k: INT, the accelerations; FD, platform accelerations and arm efforts in joint order.
// Constraints: continuity x_(k+1) - Phi(x_k, u_k, h_k) = 0 (2 nv rows per interval, Phi and its
// exact first derivatives from CVODES' sensitivities), the links h_k - h_(k+1) = 0, per target
// its pose_error rows at the node ending its phase (with the branch inequality), then every
// self sphere pair at every node 1..K (no screening: the node count is small and L-BFGS does not
// need per-knot Hessian blocks). The start is fixed and the end at rest through the bounds.
//
// Hessian: Ipopt's limited-memory (L-BFGS) approximation. The exact Lagrangian Hessian needs
// second-order sensitivities of every interval (CVODES' forward-over-adjoint, a 2 nv x 3 nv
// block per interval and multiplier), which the paper's SA does not use either.
class ShootingNlp : public Ipopt::TNLP {
 public:
  ShootingNlp(const OcpRobot& robot, const OcpSettings& settings, const OcpSolution& guess)
      : robot_(robot),
        model_(*robot.robot->model),
        settings_(settings),
        N_(settings.intervals),
        P_(static_cast<int>(guess.phase_durations.size())),
        K_(P_ * N_),
        nv_(model_.nv()),
        stride_(3 * nv_),
        ws_(model_),
        robots_{robot},
        L_(layout(P_, N_, nv_)),
        kin_(robots_, L_),
        durations_(L_, K_ * 2 * nv_),
        targets_(kin_, K_ * 2 * nv_ + P_ * (N_ - 1)),
        pairs_(kin_, settings_) {
    if (settings.model == DynamicsModel::kForwardDynamics) {
      split_.emplace(model_, robot.robot->platform_joints);
      integrator_ =
          std::make_unique<ShootingIntegrator>(robot.robot->model, *split_, settings.shooting);
    } else {
      integrator_ = std::make_unique<ShootingIntegrator>(nv_, settings.shooting);
    }
    n_ = K_ * stride_ + 2 * nv_ + K_;
    collision_row0_ = K_ * 2 * nv_ + P_ * (N_ - 1) + targets_.rows();
    std::vector<SpherePairRows::Row> rows;
    for (int k = 1; k <= K_; ++k)
      for (size_t p = 0; p < pairs_.pairs().size(); ++p)
        rows.push_back({static_cast<int>(collision_row0_ + rows.size()), k, static_cast<int>(p)});
    m_ = collision_row0_ + static_cast<int>(rows.size());
    pairs_.set_rows(std::move(rows));
    end_.resize(2 * nv_, K_);
    sensitivity_.assign(static_cast<size_t>(K_), Eigen::MatrixXd(2 * nv_, stride_ + 1));
    build_jacobian_structure();
    set_starting_point(guess);
  }

  OcpSolution solution;
  std::vector<Number> x_start;  ///< the starting point (from the collocation guess)

  int collision_rows() const { return m_ - collision_row0_; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = n_;
    m = m_;
    nnz_jac_g = static_cast<Index>(jac_.size());
    nnz_h_lag = 0;  // limited-memory Hessian
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index, Number* x_l, Number* x_u, Index, Number* g_l, Number* g_u) override {
    const Eigen::VectorXd& acc = robot_.robot->acceleration_limits;
    for (int k = 0; k <= K_; ++k)
      for (int j = 0; j < nv_; ++j) {
        const auto& joint = model_.joint(j);
        const int iq = q_index(k) + j;
        x_l[iq] = k == 0 ? robot_.q0[j] : joint.lower;
        x_u[iq] = k == 0 ? robot_.q0[j] : joint.upper;
        const bool at_rest = k == 0 || k == K_;
        x_l[iq + nv_] = at_rest ? 0.0 : -joint.velocity_limit;
        x_u[iq + nv_] = at_rest ? 0.0 : joint.velocity_limit;
        if (k == K_) continue;
        // INT and the FD platform joints: the YAML's accelerations; FD arm joints: the URDF's
        // efforts.
        const bool by_torque = split_ && !split_->is_platform(j);
        const double limit = by_torque ? joint.effort_limit : acc[j];
        x_l[iq + 2 * nv_] = std::max(-limit, -kNoBound);
        x_u[iq + 2 * nv_] = std::min(limit, kNoBound);
      }
    for (int k = 0; k < K_; ++k) {
      x_l[h_index(k)] = 1e-3 / settings_.intervals;
      x_u[h_index(k)] = settings_.max_final_time / settings_.intervals;
    }
    for (int row = 0; row < K_ * 2 * nv_; ++row) g_l[row] = g_u[row] = 0.0;
    for (const Term* t : terms()) t->bounds(g_l, g_u);
    return true;
  }

  bool get_starting_point(Index, bool, Number* x, bool, Number*, Number*, Index, bool,
                          Number*) override {
    std::copy(x_start.begin(), x_start.end(), x);
    return true;
  }

  // J1 = sum of h_k; J2 adds h_k u_k^T Q u_k, Q = effort_weight I (u constant per interval).
  bool eval_f(Index, const Number* x, bool, Number& f) override {
    f = 0.0;
    for (int k = 0; k < K_; ++k) f += x[h_index(k)] * (1.0 + interval_effort(x, k));
    return true;
  }

  bool eval_grad_f(Index, const Number* x, bool, Number* grad) override {
    std::fill(grad, grad + n_, 0.0);
    const double w = effort() ? settings_.effort_weight : 0.0;
    for (int k = 0; k < K_; ++k) {
      grad[h_index(k)] = 1.0 + interval_effort(x, k);
      for (int j = 0; j < nv_ && w > 0.0; ++j)
        grad[u_index(k) + j] = 2.0 * w * x[h_index(k)] * x[u_index(k) + j];
    }
    return true;
  }

  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    if (!integrate(x)) return false;
    for (int k = 0; k < K_; ++k)
      for (int i = 0; i < 2 * nv_; ++i) g[k * 2 * nv_ + i] = x[q_index(k + 1) + i] - end_(i, k);
    for (Term* t : terms())
      if (!t->value(x, g)) return false;
    return true;
  }

  bool eval_jac_g(Index, const Number* x, bool, Index, Index nele, Index* rows, Index* cols,
                  Number* values) override {
    if (!values) {
      internal::copy_sparsity(jac_.rows, jac_.cols, nele, rows, cols);
      return true;
    }
    if (!integrate(x)) return false;
    Index e = 0;
    for (int k = 0; k < K_; ++k) {
      const Eigen::MatrixXd& S = sensitivity_[static_cast<size_t>(k)];
      for (int i = 0; i < 2 * nv_; ++i) {
        for (int c = 0; c < stride_; ++c) values[e++] = -S(i, c);  // x_k, u_k
        values[e++] = 1.0;                                         // x_k+1
        values[e++] = -S(i, stride_);                              // h_k
      }
    }
    Entries entries(values, &jac_, false);
    for (size_t t = 0; t < terms().size(); ++t) {
      entries.begin(&terms()[t]->name(), jac_first_[t]);
      if (!terms()[t]->jacobian(x, entries)) return false;
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Index, const Number* x, const Number*, const Number*,
                         Index, const Number*, const Number*, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    solution = trajectory(x);
  }

  /// The node times and trajectory of the variables x. q and qd are the nodes'; qdd row k
  /// (k < K) is the acceleration at the start of interval k under its constant control (INT: the
  /// control itself; FD: the forward dynamics at node k), the last row that of the last control
  /// at the end node.
  OcpSolution trajectory(const Number* x) {
    OcpSolution out;
    out.phase_durations.setZero(P_);
    out.times.resize(K_ + 1);
    out.times[0] = 0.0;
    for (int k = 0; k < K_; ++k) {
      out.phase_durations[k / N_] += x[h_index(k)];
      out.times[k + 1] = out.times[k] + x[h_index(k)];
    }
    out.t_opt = out.times[K_];
    Eigen::MatrixXd q(K_ + 1, nv_), qd(K_ + 1, nv_), qdd(K_ + 1, nv_);
    for (int k = 0; k <= K_; ++k) {
      const Eigen::Map<const Eigen::VectorXd> qk(x + q_index(k), nv_),
          qdk(x + q_index(k) + nv_, nv_);
      const Eigen::Map<const Eigen::VectorXd> u(x + u_index(std::min(k, K_ - 1)), nv_);
      q.row(k) = qk.transpose();
      qd.row(k) = qdk.transpose();
      if (split_)
        qdd.row(k) = dynamics::hybrid_dynamics(model_, ws_, *split_, qk, qdk, u).transpose();
      else
        qdd.row(k) = u.transpose();
    }
    out.q.push_back(std::move(q));
    out.qd.push_back(std::move(qd));
    out.qdd.push_back(std::move(qdd));
    return out;
  }

 private:
  int q_index(int k) const { return k * stride_; }
  int u_index(int k) const { return k * stride_ + 2 * nv_; }
  int h_index(int k) const { return K_ * stride_ + 2 * nv_ + k; }
  bool effort() const { return settings_.cost == Cost::kTimeAndEffort; }

  // u_k^T Q u_k under J2, else 0.
  double interval_effort(const Number* x, int k) const {
    if (!effort()) return 0.0;
    return settings_.effort_weight *
           Eigen::Map<const Eigen::VectorXd>(x + u_index(k), nv_).squaredNorm();
  }

  // The collocation guess on the shooting grid: node positions and velocities as they are, each
  // interval's control from the mean of its knots' accelerations (INT: the constant acceleration
  // that moves qd_k to qd_k+1 as the trapezoidal defect did; FD: the controls that give it at
  // node k, hybrid_inverse_dynamics).
  void set_starting_point(const OcpSolution& guess) {
    x_start.assign(static_cast<size_t>(n_), 0.0);
    const Eigen::MatrixXd &Q = guess.q.front(), &V = guess.qd.front(), &A = guess.qdd.front();
    for (int k = 0; k <= K_; ++k) {
      Eigen::Map<Eigen::VectorXd>(&x_start[static_cast<size_t>(q_index(k))], nv_) = Q.row(k);
      Eigen::Map<Eigen::VectorXd>(&x_start[static_cast<size_t>(q_index(k) + nv_)], nv_) = V.row(k);
      if (k == K_) break;
      const Eigen::VectorXd a = 0.5 * (A.row(k) + A.row(k + 1)).transpose();
      Eigen::Map<Eigen::VectorXd> u(&x_start[static_cast<size_t>(u_index(k))], nv_);
      if (split_)
        u = dynamics::hybrid_inverse_dynamics(model_, ws_, *split_, Q.row(k).transpose(),
                                              V.row(k).transpose(), a);
      else
        u = a;
      x_start[static_cast<size_t>(h_index(k))] = guess.times[k + 1] - guess.times[k];
    }
  }

  // Integrates every interval at x into end_ and sensitivity_, once per distinct x; false when
  // an integration fails (Ipopt then cuts its step).
  bool integrate(const Number* x) {
    if (cached_ && std::equal(x, x + n_, cached_x_.begin())) return true;
    cached_ = false;
    for (int k = 0; k < K_; ++k) {
      const Eigen::Map<const Eigen::VectorXd> x0(x + q_index(k), 2 * nv_), u(x + u_index(k), nv_);
      if (integrator_->integrate(x0, u, x[h_index(k)]) != ShootingStatus::kSuccess) return false;
      end_.col(k) = integrator_->x();
      Eigen::MatrixXd& S = sensitivity_[static_cast<size_t>(k)];
      S.leftCols(2 * nv_) = integrator_->dx_dx0();
      S.middleCols(2 * nv_, nv_) = integrator_->dx_du();
      S.col(stride_) = integrator_->dx_dh();
    }
    cached_x_.assign(x, x + n_);
    cached_ = true;
    return true;
  }

  static Layout layout(int P, int N, int nv) {
    Layout L;
    L.K = P * N;
    L.nt = nv;
    L.block = 3 * nv;
    L.h0 = L.K * L.block + 2 * nv;
    L.offset = {0};
    L.nv = {nv};
    for (int p = 0; p <= P; ++p) L.phase_knot.push_back(p * N);
    return L;
  }
  const std::vector<Term*>& terms() const { return terms_; }

  void build_jacobian_structure() {
    for (int k = 0; k < K_; ++k)
      for (int i = 0; i < 2 * nv_; ++i) {
        const int row = k * 2 * nv_ + i;
        for (int c = 0; c < stride_; ++c) jac_.add(row, q_index(k) + c);
        jac_.add(row, q_index(k + 1) + i);
        jac_.add(row, h_index(k));
      }
    terms_ = {&durations_, &targets_, &pairs_};
    for (const Term* t : terms_) {
      jac_first_.push_back(static_cast<Index>(jac_.size()));
      t->declare_jacobian(jac_);
    }
  }

  const OcpRobot& robot_;
  const dynamics::Model& model_;
  const OcpSettings settings_;
  const int N_, P_, K_, nv_, stride_;
  int n_ = 0, m_ = 0, collision_row0_ = 0;
  dynamics::Workspace ws_;
  std::optional<dynamics::HybridSplit> split_;  ///< FD only
  std::unique_ptr<ShootingIntegrator> integrator_;
  // The terms it shares with collocation: phase durations, targets, sphere pairs (every pair at
  // every node), on the layout of its variables.
  std::vector<OcpRobot> robots_;
  Layout L_;
  Kinematics kin_;
  PhaseDurations durations_;
  PoseTargets targets_;
  SpherePairRows pairs_;
  std::vector<Term*> terms_;
  Sparsity jac_;  ///< continuity rows, then the terms', jac_first_[t] the first of term t
  std::vector<Index> jac_first_;
  // The integration of every interval at cached_x_: x(h) per column, [dx/dx0, dx/du, dx/dh].
  bool cached_ = false;
  std::vector<Number> cached_x_;
  Eigen::MatrixXd end_;
  std::vector<Eigen::MatrixXd> sensitivity_;
};

}  // namespace

std::string describe_transcription_problem(const OcpProblem& problem, const OcpSettings& settings) {
  if (settings.transcription == Transcription::kHermiteSimpson &&
      settings.model == DynamicsModel::kForwardDynamics)
    return "Hermite-Simpson is implemented for the INT model only; use trapezoidal with FD";
  if (settings.transcription != Transcription::kMultipleShooting) return "";
  if (problem.robots.size() != 1) return "multiple shooting supports one robot";
  if (!problem.grasps.empty()) return "multiple shooting supports no grasps";
  if (problem.robots.front().qd0.size() > 0 && !problem.robots.front().qd0.isZero())
    return "multiple shooting starts at rest";
  return "";
}

Ipopt::SmartPtr<Ipopt::TNLP> make_shooting_nlp(const OcpProblem& problem,
                                               const OcpSettings& settings,
                                               const OcpSolution& guess, std::vector<double>& x0) {
  Ipopt::SmartPtr<ShootingNlp> nlp = new ShootingNlp(problem.robots.front(), settings, guess);
  x0 = nlp->x_start;
  return nlp;
}

OcpSolution solve_shooting(const OcpProblem& problem, const OcpSettings& settings,
                           const OcpSolution& guess, Ipopt::IpoptApplication& app) {
  Ipopt::SmartPtr<ShootingNlp> nlp = new ShootingNlp(problem.robots.front(), settings, guess);
  app.Options()->SetStringValue("hessian_approximation", "limited-memory");
  const auto start = std::chrono::steady_clock::now();
  const Ipopt::ApplicationReturnStatus status = app.OptimizeTNLP(nlp);
  OcpSolution solution = nlp->solution;
  solution.solve_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  solution.guess = std::make_shared<const OcpSolution>(nlp->trajectory(nlp->x_start.data()));
  solution.ipopt_status = static_cast<int>(status);
  solution.iterations = Ipopt::IsValid(app.Statistics()) ? app.Statistics()->IterationCount() : 0;
  solution.collision_rows = nlp->collision_rows();
  solution.screening_rounds = 1;
  const bool ok = status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
  solution.status = ok ? OcpStatus::kSolved : OcpStatus::kSolverFailed;
  if (!ok) solution.message = "Ipopt returned status " + std::to_string(static_cast<int>(status));
  return solution;
}

}  // namespace tandem::planner::internal
