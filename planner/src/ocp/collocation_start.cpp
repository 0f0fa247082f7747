// Where a collocation solve starts: the variables' bounds (the start fixed, the end at rest),
// the guess, and the start's collision check.
#include <algorithm>
#include <sstream>

#include "ocp/collocation_nlp.hpp"

namespace tandem::planner::internal {

bool CollocationNlp::get_bounds_info(Index, Number* x_l, Number* x_u, Index, Number* g_l,
                                     Number* g_u) {
  for (int k = 0; k <= L_.K; ++k) {
    for (size_t r = 0; r < robots_.size(); ++r) {
      const auto& model = *robots_[r].robot->model;
      const Eigen::VectorXd& acc = robots_[r].robot->acceleration_limits;
      for (int j = 0; j < model.nv(); ++j) {
        const auto& joint = model.joint(j);
        const int iq = L_.q(k, static_cast<int>(r), j);
        // The start is fixed through its bounds (Ipopt removes fixed variables); the end is at
        // rest; waypoints in between are passed with any velocity.
        const double margin =
            std::min(settings_.position_margin, 0.25 * (joint.upper - joint.lower));
        x_l[iq] = k == 0 ? robots_[r].q0[j] : joint.lower + margin;
        x_u[iq] = k == 0 ? robots_[r].q0[j] : joint.upper - margin;
        const bool fixed = k == 0 || k == L_.K;
        const double v = k == 0 && robots_[r].qd0.size() > 0 ? robots_[r].qd0[j] : 0.0;
        const double v_max = settings_.limit_scale * joint.velocity_limit;
        x_l[iq + L_.nt] = fixed ? v : -v_max;
        x_u[iq + L_.nt] = fixed ? v : v_max;
        // FD drives the arm joints by effort, INT every joint by acceleration.
        const double u_max =
            fd() && !fd_->is_platform(r, j) ? joint.effort_limit : settings_.limit_scale * acc[j];
        // A re-solve starts with the control the plan in force has there (start_u_).
        const bool held = k == 0 && !start_u_.empty();
        const auto iu = static_cast<size_t>(L_.offset[r] + j);
        x_l[iq + 2 * L_.nt] = held ? start_u_[iu] : -u_max;
        x_u[iq + 2 * L_.nt] = held ? start_u_[iu] : u_max;
      }
    }
  }
  for (int k = 0; k < L_.K; ++k) {
    x_l[L_.h(k)] = 1e-3 / settings_.intervals;
    x_u[L_.h(k)] = settings_.max_final_time / settings_.intervals;
  }
  for (int k = 0; L_.um0 >= 0 && k < L_.K; ++k)
    for (size_t r = 0; r < robots_.size(); ++r)
      for (int j = 0; j < L_.nv[r]; ++j) {
        const int im = L_.um(k, L_.offset[r] + j);
        x_l[im] = -robots_[r].robot->acceleration_limits[j];
        x_u[im] = robots_[r].robot->acceleration_limits[j];
      }
  for (const Term* t : constraints_) t->bounds(g_l, g_u);
  return true;
}

bool CollocationNlp::get_starting_point(Index, bool, Number* x, bool init_z, Number* z_L,
                                        Number* z_U, Index, bool init_lambda, Number* lambda) {
  if (!x_start.empty()) {
    // Warm start (start_from_last_solve, shift_from): primal and multipliers; the rows of
    // collision pairs added since start at zero.
    std::copy(x_start.begin(), x_start.end(), x);
    if (init_z) {
      std::copy(z_L_start_.begin(), z_L_start_.end(), z_L);
      std::copy(z_U_start_.begin(), z_U_start_.end(), z_U);
    }
    if (init_lambda) {
      std::copy(lambda_start_.begin(), lambda_start_.end(), lambda);
      for (size_t i = 0; i < active_.size(); ++i) {
        const auto found = std::lower_bound(warm_rows_.begin(), warm_rows_.end(), active_[i]);
        lambda[collision_row0_ + static_cast<int>(i)] =
            found != warm_rows_.end() && *found == active_[i]
                ? warm_row_lambda_[static_cast<size_t>(found - warm_rows_.begin())]
                : 0.0;
      }
    }
    return true;
  }
  // Per phase a smooth rest-to-rest blend between the inverse-kinematics configurations,
  // q(s) = a + (3 s^2 - 2 s^3) (b - a), over the slowest joint's bang-bang time stretched by
  // 1.25 so that the blend's peak acceleration (6 d / T^2) stays within the limit that
  // bang-bang reaches (4 d / T^2).
  for (int p = 0; p < L_.phases(); ++p) {
    double T = 0.1;
    for (size_t r = 0; r < robots_.size(); ++r) {
      const auto& model = *robots_[r].robot->model;
      for (int j = 0; j < model.nv(); ++j) {
        const double d = std::abs(q_goal_[r][static_cast<size_t>(p)][j] - phase_start(r, p)[j]);
        const double a = robots_[r].robot->acceleration_limits[j];
        const double v = model.joint(j).velocity_limit;
        T = std::max(T, d <= v * v / a ? 2.0 * std::sqrt(d / a) : d / v + v / a);
      }
    }
    T = std::min(1.25 * T, settings_.max_final_time);
    const int n = L_.intervals(p);
    for (int k = L_.pk(p); k < L_.pk(p + 1); ++k) x[L_.h(k)] = T / n;
    for (int k = L_.pk(p); k <= L_.pk(p + 1); ++k) {
      const double s = static_cast<double>(k - L_.pk(p)) / n;
      for (size_t r = 0; r < robots_.size(); ++r) {
        if (tracked_[r].size() > 0) {
          set_tracked_knot(x, r, k, T / n);
          continue;
        }
        const Eigen::VectorXd& a = phase_start(r, p);
        const Eigen::VectorXd& b = q_goal_[r][static_cast<size_t>(p)];
        for (int j = 0; j < L_.nv[r]; ++j) {
          const double dq = b[j] - a[j];
          const int iq = L_.q(k, static_cast<int>(r), j);
          x[iq] = a[j] + (3 * s * s - 2 * s * s * s) * dq;
          x[iq + L_.nt] = (6 * s - 6 * s * s) * dq / T;
          x[iq + 2 * L_.nt] = (6 - 12 * s) * dq / (T * T);
        }
      }
    }
  }
  for (int k = 0; L_.um0 >= 0 && k < L_.K; ++k)
    for (int j = 0; j < L_.nt; ++j) x[L_.um(k, j)] = 0.5 * (x[L_.u(k, j)] + x[L_.u(k + 1, j)]);
  if (fd()) fd_->controls_from_accelerations(x);
  return true;
}

// Knot k of a tracked robot: positions as tracked, velocities and accelerations by central
// differences (h the interval), from and to rest at the ends.
void CollocationNlp::set_tracked_knot(Number* x, size_t r, int k, double h) const {
  const Eigen::MatrixXd& Q = tracked_[r];
  for (Eigen::Index j = 0; j < Q.cols(); ++j) {
    const int iq = L_.q(k, static_cast<int>(r), static_cast<int>(j));
    if (k == 0 || k == L_.K) {
      const int inner = k == 0 ? 1 : L_.K - 1;
      x[iq] = Q(k, j);
      x[iq + L_.nt] = 0.0;
      x[iq + 2 * L_.nt] = 2.0 * (Q(inner, j) - Q(k, j)) / (h * h);
    } else {
      x[iq] = Q(k, j);
      x[iq + L_.nt] = (Q(k + 1, j) - Q(k - 1, j)) / (2.0 * h);
      x[iq + 2 * L_.nt] = (Q(k + 1, j) - 2.0 * Q(k, j) + Q(k - 1, j)) / (h * h);
    }
  }
}

std::vector<Number> CollocationNlp::guess() {
  std::vector<Number> x(static_cast<size_t>(n_));
  x_start.clear();
  get_starting_point(n_, true, x.data(), false, nullptr, nullptr, m_, false, nullptr);
  return x;
}

void CollocationNlp::set_start_knot() {
  for (size_t r = 0; r < robots_.size(); ++r)
    for (int j = 0; j < L_.nv[r]; ++j) {
      const auto iq = static_cast<size_t>(L_.q(0, static_cast<int>(r), j));
      x_start[iq] = robots_[r].q0[j];
      x_start[iq + static_cast<size_t>(L_.nt)] =
          robots_[r].qd0.size() > 0 ? robots_[r].qd0[j] : 0.0;
    }
}

std::string CollocationNlp::start_collision(const Number* x) {
  if (!kin_.set(x, 0)) return "the start is not finite";
  for (const SpherePair& p : pairs_->pairs()) {
    const double d = pairs_->separation(p);
    if (d >= settings_.collision_margin - settings_.start_overlap - 1e-9) continue;
    std::ostringstream s;
    s << "the start is in collision: robot '" << robots_[static_cast<size_t>(p.ra)].robot->name
      << "' sphere " << p.a.index << " of group '" << p.a.group->name << "' and robot '"
      << robots_[static_cast<size_t>(p.rb)].robot->name << "' sphere " << p.b.index << " of group '"
      << p.b.group->name << "' are " << d << " m apart (margin " << settings_.collision_margin
      << " m)";
    return s.str();
  }
  return obstacles_->start_problem();
}

}  // namespace tandem::planner::internal
