// How one collocation solve carries over to the next: from the last solve (screening rounds, a
// stalled solve going on with MUMPS), from an accepted plan shifted in time (re-solves), or onto
// a finer grid (refinement).
#include <algorithm>

#include "ocp/collocation_nlp.hpp"
#include "tandem/planner/verification.hpp"

namespace tandem::planner::internal {

void CollocationNlp::start_from_last_solve() {
  x_start = x_solution;
  z_L_start_ = z_L_solution_;
  z_U_start_ = z_U_solution_;
  lambda_start_.assign(lambda_solution_.begin(), lambda_solution_.begin() + collision_row0_);
  warm_rows_ = solved_active_;
  warm_row_lambda_.assign(lambda_solution_.begin() + collision_row0_, lambda_solution_.end());
}

CollocationNlp::Snapshot CollocationNlp::snapshot() const {
  Snapshot s;
  s.K = L_.K;
  s.phase_knot = L_.phase_knot;
  s.grasp_row0 = grasp_row0_;
  s.collision_row0 = collision_row0_;
  for (const PoseTargets::Target& t : targets_->targets())
    s.targets.push_back({t.robot, t.target->waypoint, t.target->frame, t.row});
  s.active = solved_active_;
  s.z_L = z_L_solution_;
  s.z_U = z_U_solution_;
  s.lambda = lambda_solution_;
  s.trajectory = solution;
  return s;
}

std::vector<CollocationNlp::CollisionRow> CollocationNlp::shift_from(const Snapshot& s,
                                                                     double elapsed, int dropped,
                                                                     bool refine) {
  const int K = L_.K, nt = L_.nt, block = L_.block;
  const Eigen::VectorXd& T = s.trajectory.times;
  const std::vector<int>& opk = s.phase_knot;
  auto old_time = [&](int k) {
    const int p = phase_of(k);
    const size_t op = static_cast<size_t>(p + dropped);
    const double begin = p == 0 ? elapsed : T[opk[op]];
    return begin + (T[opk[op + 1]] - begin) * (k - L_.pk(p)) / L_.intervals(p);
  };
  auto interval = [&](double t) {
    const auto i = std::upper_bound(T.data(), T.data() + T.size(), t) - T.data() - 1;
    return std::clamp(static_cast<int>(i), 0, s.K - 1);
  };
  auto nearest = [&](double t) {
    const int i = interval(t);
    return t - T[i] <= T[i + 1] - t ? i : i + 1;
  };
  x_start.assign(static_cast<size_t>(n_), 0.0);
  z_L_start_.assign(static_cast<size_t>(n_), 0.0);
  z_U_start_.assign(static_cast<size_t>(n_), 0.0);
  lambda_start_.assign(static_cast<size_t>(collision_row0_), 0.0);
  // The new intervals against the old ones around a time: 1 for a shift, < 1 refining.
  auto ratio = [&](int k, double t) {
    if (!refine) return 1.0;
    const auto p = static_cast<size_t>(phase_of(k));
    const int i = interval(t);
    return (T[opk[p + 1]] - T[opk[p]]) / L_.intervals(static_cast<int>(p)) / (T[i + 1] - T[i]);
  };
  Eigen::VectorXd q, qd, qdd;
  for (int k = 0; k <= K; ++k) {
    const double t = old_time(k);
    const int i = interval(t);
    const double f = std::clamp((t - T[i]) / (T[i + 1] - T[i]), 0.0, 1.0);
    const double weight = ratio(k, t);
    for (size_t r = 0; r < robots_.size(); ++r) {
      interpolate(s.trajectory, r, t, q, qd, qdd);
      const Eigen::MatrixXd& u = s.trajectory.u[r];
      for (int j = 0; j < L_.nv[r]; ++j) {
        const auto iq = static_cast<size_t>(L_.q(k, static_cast<int>(r), j));
        x_start[iq] = q[j];
        x_start[iq + static_cast<size_t>(nt)] = qd[j];
        x_start[iq + 2 * static_cast<size_t>(nt)] = (1.0 - f) * u(i, j) + f * u(i + 1, j);
      }
    }
    const int kk = nearest(t);
    for (int v = 0; v < block; ++v) {
      z_L_start_[static_cast<size_t>(k * block + v)] =
          weight * s.z_L[static_cast<size_t>(kk * block + v)];
      z_U_start_[static_cast<size_t>(k * block + v)] =
          weight * s.z_U[static_cast<size_t>(kk * block + v)];
    }
  }
  const int old_h0 = (s.K + 1) * block;
  for (int k = 0; k < K; ++k) {
    const int i = interval(0.5 * (old_time(k) + old_time(k + 1)));
    x_start[static_cast<size_t>(L_.h(k))] = old_time(k + 1) - old_time(k);
    z_L_start_[static_cast<size_t>(L_.h(k))] = s.z_L[static_cast<size_t>(old_h0 + i)];
    z_U_start_[static_cast<size_t>(L_.h(k))] = s.z_U[static_cast<size_t>(old_h0 + i)];
    for (int row = 0; row < 2 * nt; ++row)
      lambda_start_[static_cast<size_t>(k * 2 * nt + row)] =
          s.lambda[static_cast<size_t>(i * 2 * nt + row)];
  }
  // The rows keeping a phase's intervals equal: the first phase's are its last ones. Their
  // multipliers telescope along the phase (the stationarity of h_k is
  // df/dh_k + lambda_k - lambda_(k-1) = 0): cut after j intervals, the chain restarts at 0.
  for (int p = 0; p < L_.phases() && !refine; ++p) {  // refining: they start at 0
    const size_t op = static_cast<size_t>(p + dropped);
    const int j = opk[op + 1] - opk[op] - L_.intervals(p);
    const int row0 = s.K * 2 * nt + opk[op] - static_cast<int>(op);
    const double cut = j > 0 ? s.lambda[static_cast<size_t>(row0 + j - 1)] : 0.0;
    for (int i = 0; i + 1 < L_.intervals(p); ++i)
      lambda_start_[static_cast<size_t>(durations_->row(p, i))] =
          s.lambda[static_cast<size_t>(row0 + i + j)] - cut;
  }
  for (const PoseTargets::Target& t : targets_->targets())
    for (const auto& o : s.targets)
      if (o.robot == t.robot && o.frame == t.target->frame &&
          o.waypoint == t.target->waypoint + dropped)
        for (int i = 0; i < t.size; ++i)
          lambda_start_[static_cast<size_t>(t.row + i)] = s.lambda[static_cast<size_t>(o.row + i)];
  std::vector<CollisionRow> rows;
  warm_row_lambda_.clear();
  const int link_rows = grasps_->rows_per_knot();
  for (int k = 1; k <= K; ++k) {
    const double t = old_time(k);
    const int kk = std::max(1, nearest(t));
    const double weight = ratio(k, t);
    for (int i = 0; i < link_rows; ++i)
      lambda_start_[static_cast<size_t>(grasp_row0_ + (k - 1) * link_rows + i)] =
          weight * s.lambda[static_cast<size_t>(s.grasp_row0 + (kk - 1) * link_rows + i)];
    const auto first = std::lower_bound(s.active.begin(), s.active.end(), CollisionRow{kk, 0});
    for (auto o = first; o != s.active.end() && o->knot == kk; ++o) {
      rows.push_back({k, o->pair});
      warm_row_lambda_.push_back(
          weight * s.lambda[static_cast<size_t>(s.collision_row0 + (o - s.active.begin()))]);
    }
  }
  warm_rows_ = rows;
  if (refine) {
    start_u_.clear();
    return rows;
  }
  start_u_.assign(x_start.begin() + 2 * nt, x_start.begin() + 3 * nt);
  for (size_t r = 0; r < robots_.size(); ++r)
    for (int j = 0; j < L_.nv[r]; ++j) {
      const double limit = settings_.limit_scale * robots_[r].robot->acceleration_limits[j];
      Number& u = start_u_[static_cast<size_t>(L_.offset[r] + j)];
      if (!fd() || fd_->is_platform(r, j)) u = std::clamp(u, -limit, limit);
    }
  return rows;
}

// The accepted plan's intervals were kept equal with those already run; cut off from them, its
// rest would want other durations (by the multiplier of the cut linking row), and Ipopt would
// spend iterations moving the whole plan. With the price, a re-solve from a state on the plan
// returns the plan, as the whole problem with its past fixed would; the linking rows'
// multipliers follow from the stationarity of each duration.
void CollocationNlp::price_first_phase() {
  time_->price = 0.0;
  std::vector<Number> grad(static_cast<size_t>(n_)), values(jac_.size());
  std::vector<Number> lambda(static_cast<size_t>(m_), 0.0);
  std::copy(lambda_start_.begin(), lambda_start_.end(), lambda.begin());
  if (!eval_grad_f(n_, x_start.data(), true, grad.data()) ||
      !eval_jac_g(n_, x_start.data(), true, m_, static_cast<Index>(values.size()), nullptr, nullptr,
                  values.data()))
    return;
  // Each first-phase duration's residual without the linking rows.
  const int n0 = L_.pk(1);
  std::vector<double> r(static_cast<size_t>(n0), 0.0);
  for (int k = 0; k < n0; ++k)
    r[static_cast<size_t>(k)] = grad[static_cast<size_t>(L_.h(k))] -
                                z_L_start_[static_cast<size_t>(L_.h(k))] +
                                z_U_start_[static_cast<size_t>(L_.h(k))];
  for (size_t e = 0; e < values.size(); ++e) {
    const int col = jac_.cols[e] - L_.h(0), row = jac_.rows[e];
    if (col < 0 || col >= n0 || row >= L_.K * 2 * L_.nt) continue;  // defect rows only
    r[static_cast<size_t>(col)] += values[e] * lambda[static_cast<size_t>(row)];
  }
  double sum = 0.0;
  for (double v : r) sum += v;
  time_->price = -sum / n0;
  double chain = 0.0;  // h_k: r_k + price + lambda_k - lambda_(k-1) = 0
  for (int k = 0; k + 1 < n0; ++k) {
    chain -= r[static_cast<size_t>(k)] + time_->price;
    lambda_start_[static_cast<size_t>(durations_->row(0, k))] = chain;
  }
}

}  // namespace tandem::planner::internal
