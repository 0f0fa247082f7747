#include "ocp/collocation_nlp.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>

#include "nlp_shared.hpp"
#include "tandem/dynamics/error.hpp"
#include "tandem/planner/reachability.hpp"

namespace tandem::planner::internal {
namespace {

Layout make_layout(const std::vector<OcpRobot>& robots, const std::vector<int>& intervals,
                   bool hermite_simpson) {
  Layout L;
  L.phase_knot.push_back(0);
  for (const int n : intervals) L.phase_knot.push_back(L.phase_knot.back() + n);
  L.K = L.phase_knot.back();
  for (const auto& r : robots) {
    L.offset.push_back(L.nt);
    L.nv.push_back(r.robot->model->nv());
    L.nt += r.robot->model->nv();
  }
  L.block = 3 * L.nt;
  L.h0 = (L.K + 1) * L.block;
  if (hermite_simpson) L.um0 = L.h0 + L.K;
  return L;
}

}  // namespace

CollocationNlp::CollocationNlp(const OcpProblem& problem, const OcpSettings& settings,
                               const std::vector<std::vector<Eigen::VectorXd>>& q_goal,
                               std::vector<Eigen::MatrixXd> tracked,
                               const std::vector<int>& intervals)
    : robots_(problem.robots),
      settings_(settings),
      q_goal_(q_goal),
      tracked_(std::move(tracked)),
      L_(make_layout(problem.robots, intervals,
                     settings.transcription == Transcription::kHermiteSimpson)),
      kin_(problem.robots, L_),
      knot_hessian_(L_) {
  for (int p = 0; p < L_.phases(); ++p)
    for (int k = L_.pk(p); k < L_.pk(p + 1); ++k) interval_phase_.push_back(p);
  n_ = L_.h0 + L_.K + (L_.um0 >= 0 ? L_.K * L_.nt : 0);
  if (settings.model == DynamicsModel::kForwardDynamics) {
    auto fd = std::make_unique<ForwardDynamicsDefects>(problem, L_);
    fd_ = fd.get();
    defects_ = std::move(fd);
  } else if (L_.um0 >= 0) {
    defects_ = std::make_unique<HermiteSimpsonDefects>(L_);
  } else {
    defects_ = std::make_unique<TrapezoidalDefects>(L_);
  }
  const int defect_rows = L_.K * 2 * L_.nt;
  durations_ = std::make_unique<PhaseDurations>(L_, defect_rows);
  targets_ = std::make_unique<PoseTargets>(kin_, defect_rows + L_.K - L_.phases());
  grasp_row0_ = defect_rows + L_.K - L_.phases() + targets_->rows();
  grasps_ = std::make_unique<GraspLinks>(problem, kin_, grasp_row0_);
  collision_row0_ = grasp_row0_ + L_.K * grasps_->rows_per_knot();
  m_ = collision_row0_;
  pairs_ = std::make_unique<SpherePairRows>(kin_, settings_);
  obstacles_ = std::make_unique<ObstacleBoxRows>(problem, kin_, settings_);
  if (static_cast<double>(obstacles_->spheres().size()) * obstacles_->boxes() +
          static_cast<double>(pairs_->pairs().size()) >
      std::numeric_limits<int>::max())
    throw Error(problem.obstacles->source() + ": " + std::to_string(obstacles_->boxes()) +
                " obstacle boxes are too many for the problem's spheres");
  time_ = std::make_unique<TimeCost>(L_);
  if (settings_.cost == Cost::kTimeAndEffort)
    effort_ = std::make_unique<EffortCost>(L_, settings_.effort_weight);
  if (settings_.posture_weight > 0.0 &&
      std::all_of(robots_.begin(), robots_.end(),
                  [](const OcpRobot& r) { return r.robot->home.has_value(); })) {
    std::vector<Eigen::VectorXd> home, weight;
    for (size_t r = 0; r < robots_.size(); ++r) {
      const auto& robot = *robots_[r].robot;
      // Home on the turns of the goal's configuration: a wrist is not wound back a turn.
      home.push_back(nearest_turns(*robot.model, *robot.home, q_goal_[r].back()));
      weight.push_back(Eigen::VectorXd::Constant(robot.model->nv(), settings_.posture_weight));
      for (const int j : robot.platform_joints) weight.back()[j] = 0.0;
    }
    posture_ = std::make_unique<PostureCost>(L_, std::move(home), std::move(weight));
  }
  constraints_ = {defects_.get(), durations_.get(), targets_.get(),
                  grasps_.get(),  pairs_.get(),     obstacles_.get()};
  costs_ = {time_.get()};
  if (effort_) costs_.push_back(effort_.get());
  if (posture_) costs_.push_back(posture_.get());
  build_structure();
}

std::vector<Term*> CollocationNlp::terms() const {
  std::vector<Term*> all = constraints_;
  all.insert(all.end(), costs_.begin(), costs_.end());
  return all;
}

std::vector<int> CollocationNlp::phase_intervals() const {
  std::vector<int> n;
  for (int p = 0; p < L_.phases(); ++p) n.push_back(L_.intervals(p));
  return n;
}

void CollocationNlp::build_structure() {
  jac_ = {};
  jac_first_.clear();
  for (const Term* t : constraints_) {
    jac_first_.push_back(static_cast<Index>(jac_.size()));
    t->declare_jacobian(jac_);
  }
  jac_first_.push_back(static_cast<Index>(jac_.size()));
  if (check_terms) {
    // Every row is one term's.
    std::vector<int> owner(static_cast<size_t>(m_), -1);
    std::vector<Index> rows;
    for (size_t t = 0; t < constraints_.size(); ++t) {
      rows.clear();
      constraints_[t]->declare_rows(rows);
      for (const Index row : rows) {
        if (row < 0 || row >= m_ || owner[static_cast<size_t>(row)] >= 0)
          throw std::logic_error("term '" + constraints_[t]->name() + "' declares row " +
                                 std::to_string(row) + " of " + std::to_string(m_) +
                                 (row >= 0 && row < m_ ? ", another term's" : ""));
        owner[static_cast<size_t>(row)] = static_cast<int>(t);
      }
    }
    for (Index row = 0; row < m_; ++row)
      if (owner[static_cast<size_t>(row)] < 0)
        throw std::logic_error("no term declares row " + std::to_string(row));
  }
  hess_ = {};
  hess_first_.clear();
  hessian_terms_.clear();
  hessian_knots_.clear();
  knot_terms_.clear();
  if (fd()) return;  // Ipopt approximates the FD Hessian
  hessian_terms_ = constraints_;
  hessian_terms_.insert(hessian_terms_.end(), costs_.begin(), costs_.end());
  for (const Term* t : hessian_terms_) {
    hess_first_.push_back(static_cast<Index>(hess_.size()));
    t->declare_hessian(hess_);
  }
  hess_first_.push_back(static_cast<Index>(hess_.size()));
  std::vector<Term*> knot_order = costs_;
  knot_order.insert(knot_order.end(), constraints_.begin(), constraints_.end());
  std::vector<std::vector<int>> knots(knot_order.size());
  for (size_t t = 0; t < knot_order.size(); ++t) {
    knot_order[t]->hessian_knots(knots[t]);
    std::sort(knots[t].begin(), knots[t].end());
    knots[t].erase(std::unique(knots[t].begin(), knots[t].end()), knots[t].end());
    hessian_knots_.insert(hessian_knots_.end(), knots[t].begin(), knots[t].end());
  }
  std::sort(hessian_knots_.begin(), hessian_knots_.end());
  hessian_knots_.erase(std::unique(hessian_knots_.begin(), hessian_knots_.end()),
                       hessian_knots_.end());
  knot_terms_.resize(hessian_knots_.size());
  for (size_t i = 0; i < hessian_knots_.size(); ++i) {
    for (size_t t = 0; t < knot_order.size(); ++t)
      if (std::binary_search(knots[t].begin(), knots[t].end(), hessian_knots_[i]))
        knot_terms_[i].push_back(knot_order[t]);
    KnotHessian::declare(L_, hessian_knots_[i], hess_);
  }
}

void CollocationNlp::set_active(std::vector<CollisionRow> rows) {
  active_ = std::move(rows);
  m_ = collision_row0_ + static_cast<int>(active_.size());
  std::vector<SpherePairRows::Row> pair_rows;
  std::vector<ObstacleBoxRows::Row> obstacle_rows;
  const auto P = static_cast<int>(pairs_->pairs().size());
  for (size_t i = 0; i < active_.size(); ++i) {
    const int row = collision_row0_ + static_cast<int>(i);
    const CollisionRow& a = active_[i];
    if (a.pair < P) {
      pair_rows.push_back({row, a.knot, a.pair});
    } else {
      const auto [sphere, box] = obstacle_candidate(a.pair);
      obstacle_rows.push_back({row, a.knot, sphere, box});
    }
  }
  pairs_->set_rows(std::move(pair_rows));
  obstacles_->set_rows(std::move(obstacle_rows));
  build_structure();
}

int CollocationNlp::obstacle_rows(const std::vector<CollisionRow>& rows) const {
  return static_cast<int>(std::count_if(rows.begin(), rows.end(),
                                        [this](const CollisionRow& r) { return is_obstacle(r); }));
}

std::vector<CollocationNlp::CollisionRow> CollocationNlp::close_pairs(const Number* x,
                                                                      double threshold) {
  std::vector<CollisionRow> rows;
  const auto& pairs = pairs_->pairs();
  for (int k = 1; k <= L_.K; ++k) {
    if (!kin_.set(x, k)) break;
    for (size_t p = 0; p < pairs.size(); ++p)
      if (pairs_->separation(pairs[p]) < threshold) rows.push_back({k, static_cast<int>(p)});
    // The boxes within the same distance beyond obstacle_margin.
    for (size_t s = 0; s < obstacles_->spheres().size(); ++s) {
      obstacles_->boxes_near(s, threshold, near_boxes_);
      for (const std::uint32_t b : near_boxes_) rows.push_back({k, obstacle_candidate(s, b)});
    }
  }
  return rows;
}

double CollocationNlp::least_clearance(const std::vector<CollisionRow>& rows, const Number* x) {
  double least = std::numeric_limits<double>::infinity();
  int knot = -1;
  for (const CollisionRow& row : rows) {
    if (row.knot != knot && !kin_.set(x, knot = row.knot)) return -least;
    if (is_obstacle(row)) {
      const auto [sphere, box] = obstacle_candidate(row.pair);
      least = std::min(least, obstacles_->clearance(static_cast<size_t>(sphere), box));
    } else {
      least = std::min(least, pairs_->separation(pairs_->pairs()[static_cast<size_t>(row.pair)]) -
                                  settings_.collision_margin);
    }
  }
  return least;
}

bool CollocationNlp::get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                                  IndexStyleEnum& index_style) {
  n = n_;
  m = m_;
  nnz_jac_g = static_cast<Index>(jac_.size());
  nnz_h_lag = static_cast<Index>(hess_.size());
  index_style = C_STYLE;
  return true;
}

bool CollocationNlp::eval_f(Index, const Number* x, bool, Number& f) {
  f = 0.0;
  for (Term* t : costs_)
    if (!t->cost(x, f)) return false;
  return true;
}

bool CollocationNlp::eval_grad_f(Index, const Number* x, bool, Number* grad) {
  std::fill(grad, grad + n_, 0.0);
  for (Term* t : costs_) t->add_gradient(x, grad);
  return true;
}

bool CollocationNlp::eval_g(Index, const Number* x, bool, Index, Number* g) {
  for (Term* t : constraints_)
    if (!t->value(x, g)) return false;
  return true;
}

namespace {

void expect_count(const std::string& term, const Entries& e, Index end) {
  if (e.next() != end)
    throw std::logic_error("term '" + term + "' wrote " + std::to_string(e.next()) +
                           " entries where it declared up to " + std::to_string(end));
}

}  // namespace

bool CollocationNlp::eval_jac_g(Index, const Number* x, bool, Index, Index nele, Index* rows,
                                Index* cols, Number* values) {
  if (!values) {
    copy_sparsity(jac_.rows, jac_.cols, nele, rows, cols);
    return true;
  }
  Entries e(values, &jac_, check_terms);
  for (size_t t = 0; t < constraints_.size(); ++t) {
    e.begin(&constraints_[t]->name(), jac_first_[t]);
    if (!constraints_[t]->jacobian(x, e)) return false;
    if (check_terms) expect_count(constraints_[t]->name(), e, jac_first_[t + 1]);
  }
  return true;
}

bool CollocationNlp::eval_h(Index, const Number* x, bool, Number obj_factor, Index,
                            const Number* lambda, bool, Index nele, Index* rows, Index* cols,
                            Number* values) {
  if (!values) {
    copy_sparsity(hess_.rows, hess_.cols, nele, rows, cols);
    return true;
  }
  if (fd()) return false;  // no structure: Ipopt approximates the FD Hessian
  Entries e(values, &hess_, check_terms);
  for (size_t t = 0; t < hessian_terms_.size(); ++t) {
    e.begin(&hessian_terms_[t]->name(), hess_first_[t]);
    if (!hessian_terms_[t]->hessian(x, obj_factor, lambda, e)) return false;
    if (check_terms) expect_count(hessian_terms_[t]->name(), e, hess_first_[t + 1]);
  }
  static const std::string kKnots = "knot blocks";
  e.begin(&kKnots, hess_first_.back());
  for (size_t i = 0; i < hessian_knots_.size(); ++i) {
    const int k = hessian_knots_[i];
    knot_hessian_.zero();
    if (!kin_.set(x, k)) return false;
    for (Term* t : knot_terms_[i]) t->knot_hessian(k, obj_factor, lambda, knot_hessian_);
    knot_hessian_.emit(e, k);
  }
  if (check_terms) expect_count(kKnots, e, static_cast<Index>(hess_.size()));
  return true;
}

bool CollocationNlp::intermediate_callback(Ipopt::AlgorithmMode, Index iteration, Number,
                                           Number inf_pr, Number inf_du, Number mu, Number, Number,
                                           Number, Number, Index, const Ipopt::IpoptData*,
                                           Ipopt::IpoptCalculatedQuantities*) {
  if (std::chrono::steady_clock::now() >= deadline || (stop && stop->load()) || cut_off())
    return false;
  // A stall: the optimality error max(inf_pr, inf_du, mu) has not halved in stall_window
  // iterations (Tandem's LDL^T ran 500 and 3000 iterations next to a cooperative optimum where
  // MUMPS converged in 30).
  const double error = std::max({inf_pr, inf_du, mu});
  if (iteration == 0 || error < 0.5 * best_error_) {
    best_error_ = error;
    best_iteration_ = iteration;
  }
  stalled = stall_window > 0 && iteration - best_iteration_ >= stall_window;
  return !stalled;
}

void CollocationNlp::finalize_solution(Ipopt::SolverReturn, Index n, const Number* x,
                                       const Number* z_L, const Number* z_U, Index m, const Number*,
                                       const Number* lambda, Number, const Ipopt::IpoptData*,
                                       Ipopt::IpoptCalculatedQuantities*) {
  x_solution.assign(x, x + n);
  z_L_solution_.assign(z_L, z_L + n);
  z_U_solution_.assign(z_U, z_U + n);
  lambda_solution_.assign(lambda, lambda + m);
  solved_active_ = active_;
  solution = trajectory(x);
}

OcpSolution CollocationNlp::trajectory(const Number* x) {
  OcpSolution out;
  out.model = settings_.model;
  out.phase_durations.setZero(L_.phases());
  for (int k = 0; k < L_.K; ++k) out.phase_durations[phase_of(k)] += x[L_.h(k)];
  out.times.resize(L_.K + 1);
  out.times[0] = 0.0;
  for (int k = 0; k < L_.K; ++k) out.times[k + 1] = out.times[k] + x[L_.h(k)];
  out.t_opt = out.times[L_.K];
  for (size_t r = 0; r < robots_.size(); ++r) {
    const int nv = L_.nv[r];
    Eigen::MatrixXd q(L_.K + 1, nv), qd(L_.K + 1, nv), u(L_.K + 1, nv);
    for (int k = 0; k <= L_.K; ++k)
      for (int j = 0; j < nv; ++j) {
        const int iq = L_.q(k, static_cast<int>(r), j);
        q(k, j) = x[iq];
        qd(k, j) = x[iq + L_.nt];
        u(k, j) = x[iq + 2 * L_.nt];
      }
    Eigen::MatrixXd qdd = u;
    if (fd())
      for (int k = 0; k <= L_.K; ++k)
        qdd.row(k) =
            fd_->dynamics(r, q.row(k).transpose(), qd.row(k).transpose(), u.row(k).transpose())
                .transpose();
    out.q.push_back(std::move(q));
    out.qd.push_back(std::move(qd));
    out.qdd.push_back(std::move(qdd));
    out.u.push_back(std::move(u));
    if (L_.um0 < 0) continue;
    Eigen::MatrixXd mid(L_.K, nv);
    for (int k = 0; k < L_.K; ++k)
      for (int j = 0; j < nv; ++j) mid(k, j) = x[L_.um(k, L_.offset[r] + j)];
    out.qdd_mid.push_back(std::move(mid));
  }
  return out;
}

}  // namespace tandem::planner::internal
