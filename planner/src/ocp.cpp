#include "tandem/planner/ocp.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>
#include <sstream>

#include "tandem/dynamics/collision.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "tandem/planner/pose_error.hpp"

namespace tandem::planner {
namespace {

using Ipopt::Index;
using Ipopt::Number;

// Variables, knot after knot: [q (nt), qd (nt), u (nt)] for k = 0..N, then t_f. The robots are
// stacked in each block (robot r at offset_[r]), so every defect row touches one joint.
// Constraints: trapezoidal defects (2 nt per interval), then per terminal target its position
// (3 rows) and, when prescribed, quaternion vector (3) and branch inequality (1), then the
// self-collision sphere pairs (11) of the active set: (knot, pair) rows, knots 1..N (knot 0 is
// the fixed start). solve_ocp screens the pairs: only those close along the current trajectory
// enter, and pairs found close after a solve are added before solving again.
class IntTrapezoidalNlp : public Ipopt::TNLP {
 public:
  IntTrapezoidalNlp(const std::vector<OcpRobot>& robots, const OcpSettings& settings,
                    const std::vector<Eigen::VectorXd>& q_goal)
      : robots_(robots), settings_(settings), q_goal_(q_goal), N_(settings.intervals) {
    for (const auto& r : robots_) {
      offset_.push_back(nt_);
      nt_ += r.robot->model->nv();
      ws_.emplace_back(*r.robot->model);
      for (const auto& t : r.targets) {
        target_row_.push_back(N_ * 2 * nt_ + pose_rows_);
        target_size_.push_back(t.orientation ? 7 : 3);
        pose_rows_ += target_size_.back();
      }
    }
    targets_ = static_cast<int>(target_row_.size());
    block_ = 3 * nt_;
    n_ = (N_ + 1) * block_ + 1;
    if (settings_.self_collision)
      for (size_t r = 0; r < robots_.size(); ++r) {
        const auto& collision = robots_[r].robot->collision;
        for (const auto& [ga, gb] : collision.self_pairs) {
          const auto& A = collision.self_groups[static_cast<size_t>(ga)];
          const auto& B = collision.self_groups[static_cast<size_t>(gb)];
          for (int sa = 0; sa < static_cast<int>(A.spheres.size()); ++sa)
            for (int sb = 0; sb < static_cast<int>(B.spheres.size()); ++sb)
              self_pairs_.push_back({static_cast<int>(r), {&A, sa}, {&B, sb}});
        }
      }
    collision_row0_ = N_ * 2 * nt_ + pose_rows_;
    m_ = collision_row0_;
    for (const auto& r : robots_) {
      knot_hessian_.push_back(Eigen::MatrixXd::Zero(r.robot->model->nv(), r.robot->model->nv()));
      gradient_.push_back(Eigen::VectorXd::Zero(r.robot->model->nv()));
    }
    build_jacobian_structure();
    build_hessian_structure();
  }

  OcpSolution solution;
  std::vector<Number> x_solution;  ///< the last solve's primal solution
  std::vector<Number> x_start;     ///< where the next solve starts (the guess if empty)

  /// A collision constraint: sphere pair p (index into the candidate pairs) at knot k.
  struct CollisionRow {
    int knot;
    int pair;
    bool operator<(const CollisionRow& o) const {
      return knot != o.knot ? knot < o.knot : pair < o.pair;
    }
    bool operator==(const CollisionRow& o) const { return knot == o.knot && pair == o.pair; }
  };

  /// Replaces the active collision rows (sorted, unique) and rebuilds the sparsity.
  void set_active(std::vector<CollisionRow> rows) {
    active_ = std::move(rows);
    m_ = collision_row0_ + static_cast<int>(active_.size());
    jac_rows_.clear();
    jac_cols_.clear();
    hess_rows_.clear();
    hess_cols_.clear();
    pose_hessian_.clear();
    build_jacobian_structure();
    build_hessian_structure();
  }
  const std::vector<CollisionRow>& active() const { return active_; }

  /// The candidate rows whose distance along trajectory x is below `threshold` (m).
  std::vector<CollisionRow> close_pairs(const Number* x, double threshold) {
    std::vector<CollisionRow> rows;
    for (int k = 1; k <= N_; ++k) {
      if (!set_knot(x, k)) break;
      for (size_t p = 0; p < self_pairs_.size(); ++p) {
        const SelfPair& pair = self_pairs_[p];
        if (dynamics::sphere_distance(model_of(pair), ws_of(pair), pair.a, pair.b,
                                      gradient_of(pair)) < threshold)
          rows.push_back({k, static_cast<int>(p)});
      }
    }
    return rows;
  }

  /// The initial guess (see get_starting_point) as a vector.
  std::vector<Number> guess() {
    std::vector<Number> x(static_cast<size_t>(n_));
    x_start.clear();
    get_starting_point(n_, true, x.data(), false, nullptr, nullptr, m_, false, nullptr);
    return x;
  }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = n_;
    m = m_;
    nnz_jac_g = static_cast<Index>(jac_rows_.size());
    nnz_h_lag = static_cast<Index>(hess_rows_.size());
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index, Number* x_l, Number* x_u, Index, Number* g_l, Number* g_u) override {
    for (int k = 0; k <= N_; ++k) {
      for (size_t r = 0; r < robots_.size(); ++r) {
        const auto& model = *robots_[r].robot->model;
        const Eigen::VectorXd& acc = robots_[r].robot->acceleration_limits;
        for (int j = 0; j < model.nv(); ++j) {
          const auto& joint = model.joint(j);
          const int iq = q_index(k, static_cast<int>(r), j);
          // The start is fixed through its bounds (Ipopt removes fixed variables); the end is
          // at rest.
          x_l[iq] = k == 0 ? robots_[r].q0[j] : joint.lower;
          x_u[iq] = k == 0 ? robots_[r].q0[j] : joint.upper;
          const bool at_rest = k == 0 || k == N_;
          x_l[iq + nt_] = at_rest ? 0.0 : -joint.velocity_limit;
          x_u[iq + nt_] = at_rest ? 0.0 : joint.velocity_limit;
          x_l[iq + 2 * nt_] = -acc[j];
          x_u[iq + 2 * nt_] = acc[j];
        }
      }
    }
    x_l[n_ - 1] = 1e-3;
    x_u[n_ - 1] = settings_.max_final_time;
    for (int i = 0; i < m_; ++i) g_l[i] = g_u[i] = 0.0;
    for (int t = 0; t < targets_; ++t) {
      if (target_size_[static_cast<size_t>(t)] < 7) continue;
      const int row = target_row_[static_cast<size_t>(t)] + 6;
      g_l[row] = kOrientationBranchBound;
      g_u[row] = 2e19;  // Ipopt's infinity
    }
    for (int row = collision_row0_; row < m_; ++row) {
      g_l[row] = settings_.collision_margin;
      g_u[row] = 2e19;
    }
    return true;
  }

  bool get_starting_point(Index, bool, Number* x, bool, Number*, Number*, Index, bool,
                          Number*) override {
    if (!x_start.empty()) {
      std::copy(x_start.begin(), x_start.end(), x);
      return true;
    }
    // A smooth rest-to-rest blend q0 -> IK solution, q(s) = q0 + (3 s^2 - 2 s^3) dq, over the
    // slowest joint's bang-bang time stretched by 1.25 so that its peak acceleration (6 dq /
    // T^2 for the blend) stays within the limit reached by bang-bang (4 dq / T^2).
    double T = 0.1;
    for (size_t r = 0; r < robots_.size(); ++r) {
      const auto& model = *robots_[r].robot->model;
      for (int j = 0; j < model.nv(); ++j) {
        const double d = std::abs(q_goal_[r][j] - robots_[r].q0[j]);
        const double a = robots_[r].robot->acceleration_limits[j];
        const double v = model.joint(j).velocity_limit;
        T = std::max(T, d <= v * v / a ? 2.0 * std::sqrt(d / a) : d / v + v / a);
      }
    }
    T = std::min(1.25 * T, settings_.max_final_time);
    for (int k = 0; k <= N_; ++k) {
      const double s = static_cast<double>(k) / N_;
      for (size_t r = 0; r < robots_.size(); ++r) {
        for (int j = 0; j < robots_[r].robot->model->nv(); ++j) {
          const double dq = q_goal_[r][j] - robots_[r].q0[j];
          const int iq = q_index(k, static_cast<int>(r), j);
          x[iq] = robots_[r].q0[j] + (3 * s * s - 2 * s * s * s) * dq;
          x[iq + nt_] = (6 * s - 6 * s * s) * dq / T;
          x[iq + 2 * nt_] = (6 - 12 * s) * dq / (T * T);
        }
      }
    }
    x[n_ - 1] = T;
    return true;
  }

  bool eval_f(Index, const Number* x, bool, Number& f) override {
    f = x[n_ - 1];
    if (settings_.cost == Cost::kTimeAndEffort) f += x[n_ - 1] / N_ * effort_sum(x);
    return true;
  }

  bool eval_grad_f(Index, const Number* x, bool, Number* grad) override {
    std::fill(grad, grad + n_, 0.0);
    grad[n_ - 1] = 1.0;
    if (settings_.cost != Cost::kTimeAndEffort) return true;
    const double T = x[n_ - 1], w = settings_.effort_weight;
    for (int k = 0; k <= N_; ++k) {
      const double end = (k == 0 || k == N_) ? 0.5 : 1.0;  // trapezoidal quadrature weights
      for (int j = 0; j < nt_; ++j) {
        const int iu = k * block_ + 2 * nt_ + j;
        grad[iu] = 2.0 * T / N_ * end * w * x[iu];
      }
    }
    grad[n_ - 1] += effort_sum(x) / N_;
    return true;
  }

  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    const double h = x[n_ - 1] / N_;
    for (int k = 0; k < N_; ++k) {
      for (int j = 0; j < nt_; ++j) {
        const int a = k * block_ + j, b = a + block_;
        const int row = k * 2 * nt_ + j;
        g[row] = x[b] - x[a] - 0.5 * h * (x[a + nt_] + x[b + nt_]);
        g[row + nt_] = x[b + nt_] - x[a + nt_] - 0.5 * h * (x[a + 2 * nt_] + x[b + 2 * nt_]);
      }
    }
    if (!terminal_poses(x)) return false;
    for (size_t t = 0; t < errors_.size(); ++t)
      for (int i = 0; i < target_size_[t]; ++i) g[target_row_[t] + i] = errors_[t].value[i];
    return for_each_collision_pair(x, [&](int row, const SelfPair& p) {
      g[row] = dynamics::sphere_distance(model_of(p), ws_of(p), p.a, p.b, gradient_of(p));
    });
  }

  bool eval_jac_g(Index, const Number* x, bool, Index, Index nele, Index* rows, Index* cols,
                  Number* values) override {
    if (!values) {
      for (Index i = 0; i < nele; ++i) {
        rows[i] = jac_rows_[static_cast<size_t>(i)];
        cols[i] = jac_cols_[static_cast<size_t>(i)];
      }
      return true;
    }
    const double h = x[n_ - 1] / N_;
    Index e = 0;
    for (int k = 0; k < N_; ++k) {
      for (int j = 0; j < nt_; ++j) {
        const int a = k * block_ + j, b = a + block_;
        // position defect: q_a, q_b, qd_a, qd_b, t_f
        values[e++] = -1.0;
        values[e++] = 1.0;
        values[e++] = -0.5 * h;
        values[e++] = -0.5 * h;
        values[e++] = -0.5 / N_ * (x[a + nt_] + x[b + nt_]);
        // velocity defect: qd_a, qd_b, u_a, u_b, t_f
        values[e++] = -1.0;
        values[e++] = 1.0;
        values[e++] = -0.5 * h;
        values[e++] = -0.5 * h;
        values[e++] = -0.5 / N_ * (x[a + 2 * nt_] + x[b + 2 * nt_]);
      }
    }
    if (!terminal_poses(x)) return false;
    size_t t = 0;
    for (size_t r = 0; r < robots_.size(); ++r)
      for (size_t i = 0; i < robots_[r].targets.size(); ++i, ++t)
        for (int row = 0; row < target_size_[t]; ++row)
          for (int j = 0; j < robots_[r].robot->model->nv(); ++j)
            values[e++] = errors_[t].jacobian(row, j);
    return for_each_collision_pair(x, [&](int, const SelfPair& p) {
      Eigen::VectorXd& gradient = gradient_of(p);
      dynamics::sphere_distance(model_of(p), ws_of(p), p.a, p.b, gradient);
      for (Eigen::Index j = 0; j < gradient.size(); ++j) values[e++] = gradient[j];
    });
  }

  bool eval_h(Index, const Number* x, bool, Number obj_factor, Index, const Number* lambda, bool,
              Index nele, Index* rows, Index* cols, Number* values) override {
    if (!values) {
      for (Index i = 0; i < nele; ++i) {
        rows[i] = hess_rows_[static_cast<size_t>(i)];
        cols[i] = hess_cols_[static_cast<size_t>(i)];
      }
      return true;
    }
    const bool effort = settings_.cost == Cost::kTimeAndEffort;
    const double T = x[n_ - 1], w = settings_.effort_weight;
    Index e = 0;
    // Defects are bilinear in t_f and the velocities (position rows) or controls (velocity
    // rows): d^2 / dt_f dv = -1 / (2 N) from each neighbouring interval.
    for (int k = 0; k <= N_; ++k) {
      const double end = (k == 0 || k == N_) ? 0.5 : 1.0;
      for (int j = 0; j < nt_; ++j) {
        double lp = 0.0, lv = 0.0;
        for (int interval : {k - 1, k}) {
          if (interval < 0 || interval >= N_) continue;
          lp += lambda[interval * 2 * nt_ + j];
          lv += lambda[interval * 2 * nt_ + nt_ + j];
        }
        const double u = x[k * block_ + 2 * nt_ + j];
        values[e++] = -0.5 / N_ * lp;
        values[e++] = -0.5 / N_ * lv + (effort ? obj_factor * 2.0 / N_ * end * w * u : 0.0);
        if (effort) values[e++] = obj_factor * 2.0 * T / N_ * end * w;
      }
    }
    if (!terminal_poses(x)) return false;
    size_t t = 0;
    for (size_t r = 0; r < robots_.size(); ++r) {
      const auto& model = *robots_[r].robot->model;
      Eigen::MatrixXd& H = pose_hessian_[r];
      H.setZero();
      for (const auto& target : robots_[r].targets) {
        Eigen::Matrix<double, 7, 1> weights = Eigen::Matrix<double, 7, 1>::Zero();
        for (int i = 0; i < target_size_[t]; ++i) weights[i] = lambda[target_row_[t] + i];
        add_pose_error_hessian(model, ws_[r], target.frame, target.pose, weights, H);
        ++t;
      }
      for (int b = 0; b < model.nv(); ++b)
        for (int a = 0; a <= b; ++a) values[e++] = H(b, a);
    }
    // Collision rows: one dense block per robot and knot with rows, in the structure's order.
    for (size_t i = 0; i < active_.size();) {
      const int k = active_[i].knot;
      for (auto& H : knot_hessian_) H.setZero();
      if (!set_knot(x, k)) return false;
      for (; i < active_.size() && active_[i].knot == k; ++i) {
        const SelfPair& pair = self_pairs_[static_cast<size_t>(active_[i].pair)];
        const double weight = lambda[collision_row0_ + static_cast<int>(i)];
        if (weight != 0.0)
          dynamics::add_sphere_distance_hessian(model_of(pair), ws_of(pair), pair.a, pair.b, weight,
                                                knot_hessian_[static_cast<size_t>(pair.robot)]);
      }
      for (const auto& H : knot_hessian_)
        for (Eigen::Index b = 0; b < H.rows(); ++b)
          for (Eigen::Index a = 0; a <= b; ++a) values[e++] = H(b, a);
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*,
                         const Number*, Index, const Number*, const Number*, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    x_solution.assign(x, x + n);
    solution.t_opt = x[n_ - 1];
    solution.times = Eigen::VectorXd::LinSpaced(N_ + 1, 0.0, solution.t_opt);
    solution.q.clear();
    solution.qd.clear();
    solution.qdd.clear();
    for (size_t r = 0; r < robots_.size(); ++r) {
      const int nv = robots_[r].robot->model->nv();
      Eigen::MatrixXd q(N_ + 1, nv), qd(N_ + 1, nv), u(N_ + 1, nv);
      for (int k = 0; k <= N_; ++k)
        for (int j = 0; j < nv; ++j) {
          const int iq = q_index(k, static_cast<int>(r), j);
          q(k, j) = x[iq];
          qd(k, j) = x[iq + nt_];
          u(k, j) = x[iq + 2 * nt_];
        }
      solution.q.push_back(std::move(q));
      solution.qd.push_back(std::move(qd));
      solution.qdd.push_back(std::move(u));
    }
  }

 private:
  int q_index(int k, int r, int j) const {
    return k * block_ + offset_[static_cast<size_t>(r)] + j;
  }

  double effort_sum(const Number* x) const {
    double sum = 0.0;
    for (int k = 0; k <= N_; ++k) {
      const double end = (k == 0 || k == N_) ? 0.5 : 1.0;
      for (int j = 0; j < nt_; ++j) {
        const double u = x[k * block_ + 2 * nt_ + j];
        sum += end * u * u;
      }
    }
    return settings_.effort_weight * sum;
  }

  struct SelfPair {
    int robot;
    dynamics::SphereRef a, b;
  };
  const dynamics::Model& model_of(const SelfPair& p) const {
    return *robots_[static_cast<size_t>(p.robot)].robot->model;
  }
  dynamics::Workspace& ws_of(const SelfPair& p) { return ws_[static_cast<size_t>(p.robot)]; }
  Eigen::VectorXd& gradient_of(const SelfPair& p) {
    return gradient_[static_cast<size_t>(p.robot)];
  }

  // Forward kinematics of every robot at knot k; false on a non-finite iterate.
  bool set_knot(const Number* x, int k) {
    for (size_t r = 0; r < robots_.size(); ++r) {
      const Eigen::Map<const Eigen::VectorXd> q(x + q_index(k, static_cast<int>(r), 0),
                                                robots_[r].robot->model->nq());
      if (!q.allFinite()) return false;
      dynamics::forward_kinematics(*robots_[r].robot->model, ws_[r], q);
    }
    return true;
  }

  // Calls f(row, pair) for every active collision row, with the kinematics of its knot in place.
  template <typename F>
  bool for_each_collision_pair(const Number* x, F f) {
    int knot = -1;
    for (size_t i = 0; i < active_.size(); ++i) {
      if (active_[i].knot != knot) {
        knot = active_[i].knot;
        if (!set_knot(x, knot)) return false;
      }
      f(collision_row0_ + static_cast<int>(i), self_pairs_[static_cast<size_t>(active_[i].pair)]);
    }
    return true;
  }

  // Pose errors of every target at the last knot into errors_; false on a non-finite iterate.
  bool terminal_poses(const Number* x) {
    errors_.resize(static_cast<size_t>(targets_));
    size_t t = 0;
    for (size_t r = 0; r < robots_.size(); ++r) {
      const auto& model = *robots_[r].robot->model;
      const Eigen::Map<const Eigen::VectorXd> q(x + q_index(N_, static_cast<int>(r), 0),
                                                model.nq());
      if (!q.allFinite()) return false;
      dynamics::forward_kinematics(model, ws_[r], q);
      for (const auto& target : robots_[r].targets)
        pose_error(model, ws_[r], target.frame, target.pose, errors_[t++]);
    }
    return true;
  }

  void build_jacobian_structure() {
    auto add = [this](int row, int col) {
      jac_rows_.push_back(row);
      jac_cols_.push_back(col);
    };
    for (int k = 0; k < N_; ++k) {
      for (int j = 0; j < nt_; ++j) {
        const int a = k * block_ + j, b = a + block_;
        const int row = k * 2 * nt_ + j;
        for (int col : {a, b, a + nt_, b + nt_, n_ - 1}) add(row, col);
        for (int col : {a + nt_, b + nt_, a + 2 * nt_, b + 2 * nt_, n_ - 1}) add(row + nt_, col);
      }
    }
    size_t t = 0;
    for (size_t r = 0; r < robots_.size(); ++r)
      for (size_t i = 0; i < robots_[r].targets.size(); ++i, ++t)
        for (int row = 0; row < target_size_[t]; ++row)
          for (int j = 0; j < robots_[r].robot->model->nv(); ++j)
            add(target_row_[t] + row, q_index(N_, static_cast<int>(r), j));
    for (size_t i = 0; i < active_.size(); ++i) {
      const SelfPair& pair = self_pairs_[static_cast<size_t>(active_[i].pair)];
      for (int j = 0; j < model_of(pair).nv(); ++j)
        add(collision_row0_ + static_cast<int>(i), q_index(active_[i].knot, pair.robot, j));
    }
  }

  // Lower triangle: per knot and joint (t_f, qd), (t_f, u) and, for J2, (u, u); then the dense
  // terminal-pose block of each robot.
  void build_hessian_structure() {
    const bool effort = settings_.cost == Cost::kTimeAndEffort;
    for (int k = 0; k <= N_; ++k)
      for (int j = 0; j < nt_; ++j) {
        const int iqd = k * block_ + nt_ + j, iu = iqd + nt_;
        hess_rows_.push_back(n_ - 1);
        hess_cols_.push_back(iqd);
        hess_rows_.push_back(n_ - 1);
        hess_cols_.push_back(iu);
        if (effort) {
          hess_rows_.push_back(iu);
          hess_cols_.push_back(iu);
        }
      }
    for (size_t r = 0; r < robots_.size(); ++r) {
      const int nv = robots_[r].robot->model->nv();
      pose_hessian_.push_back(Eigen::MatrixXd::Zero(nv, nv));
      for (int b = 0; b < nv; ++b)
        for (int a = 0; a <= b; ++a) {
          hess_rows_.push_back(q_index(N_, static_cast<int>(r), b));
          hess_cols_.push_back(q_index(N_, static_cast<int>(r), a));
        }
    }
    for (size_t i = 0; i < active_.size(); ++i) {
      if (i > 0 && active_[i].knot == active_[i - 1].knot) continue;
      for (size_t r = 0; r < robots_.size(); ++r)
        for (int b = 0; b < robots_[r].robot->model->nv(); ++b)
          for (int a = 0; a <= b; ++a) {
            hess_rows_.push_back(q_index(active_[i].knot, static_cast<int>(r), b));
            hess_cols_.push_back(q_index(active_[i].knot, static_cast<int>(r), a));
          }
    }
  }

  const std::vector<OcpRobot>& robots_;
  const OcpSettings& settings_;
  const std::vector<Eigen::VectorXd>& q_goal_;
  const int N_;
  int nt_ = 0, block_ = 0, n_ = 0, m_ = 0, targets_ = 0, pose_rows_ = 0;
  std::vector<int> target_row_, target_size_;  ///< first row and row count of each target
  std::vector<int> offset_;
  std::vector<dynamics::Workspace> ws_;
  std::vector<PoseError> errors_;
  std::vector<Index> jac_rows_, jac_cols_;
  std::vector<Index> hess_rows_, hess_cols_;
  std::vector<Eigen::MatrixXd> pose_hessian_;
  std::vector<SelfPair> self_pairs_;  ///< candidate pairs
  std::vector<CollisionRow> active_;  ///< sorted by knot
  int collision_row0_ = 0;
  std::vector<Eigen::MatrixXd> knot_hessian_;  ///< per robot, scratch of eval_h
  std::vector<Eigen::VectorXd> gradient_;      ///< per robot, scratch
};

std::string describe_start_problem(const OcpRobot& r) {
  const auto& model = *r.robot->model;
  if (r.q0.size() != model.nq())
    return "robot '" + r.robot->name + "': start has " + std::to_string(r.q0.size()) +
           " positions, expected " + std::to_string(model.nq());
  for (int j = 0; j < model.nq(); ++j) {
    const auto& joint = model.joint(j);
    if (!std::isfinite(r.q0[j]) || r.q0[j] < joint.lower || r.q0[j] > joint.upper) {
      std::ostringstream s;
      s << "robot '" << r.robot->name << "': start position of joint '" << joint.name
        << "' = " << r.q0[j] << " is outside its limits [" << joint.lower << ", " << joint.upper
        << "]";
      return s.str();
    }
  }
  if (r.targets.empty()) return "robot '" + r.robot->name + "': no target";
  return "";
}

}  // namespace

OcpSolution solve_ocp(const std::vector<OcpRobot>& robots, const OcpSettings& settings) {
  OcpSolution failed;
  if (robots.empty() || settings.intervals < 2) {
    failed.status = OcpStatus::kInvalidStart;
    failed.message = robots.empty() ? "no robot" : "intervals must be >= 2";
    return failed;
  }
  std::vector<Eigen::VectorXd> q_goal;
  for (const auto& r : robots) {
    const std::string problem = describe_start_problem(r);
    if (!problem.empty()) {
      failed.status = OcpStatus::kInvalidStart;
      failed.message = problem;
      return failed;
    }
    dynamics::Workspace ws(*r.robot->model);
    const IkResult ik = solve_ik(*r.robot->model, ws, r.targets, r.q0);
    if (!ik.converged) {
      std::ostringstream s;
      s << "robot '" << r.robot->name << "': target out of reach (closest pose found is "
        << ik.position_error << " m and " << ik.orientation_error << " rad away)";
      failed.status = OcpStatus::kUnreachable;
      failed.message = s.str();
      return failed;
    }
    q_goal.push_back(ik.q);
  }

  Ipopt::SmartPtr<IntTrapezoidalNlp> nlp = new IntTrapezoidalNlp(robots, settings, q_goal);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetIntegerValue("print_level", settings.print_level);
  app->Options()->SetNumericValue("tol", settings.tolerance);
  app->Options()->SetIntegerValue("max_iter", settings.max_iterations);
  app->Options()->SetStringValue("hessian_approximation",
                                 settings.exact_hessian ? "exact" : "limited-memory");
  if (app->Initialize() != Ipopt::Solve_Succeeded) {
    failed.message = "Ipopt could not be initialised";
    return failed;
  }
  // Collision screening: solve with the pairs that come close along the guess, then add every
  // pair the solution brings close and solve again from there, until no pair is missing.
  const auto start = std::chrono::steady_clock::now();
  using Row = IntTrapezoidalNlp::CollisionRow;
  const std::vector<Number> guess = nlp->guess();
  std::vector<Row> active = nlp->close_pairs(guess.data(), settings.screening_distance);
  Ipopt::ApplicationReturnStatus status = Ipopt::Internal_Error;
  int iterations = 0, rounds = 0;
  for (;; ++rounds) {
    nlp->set_active(active);
    status = app->OptimizeTNLP(nlp);
    iterations += Ipopt::IsValid(app->Statistics()) ? app->Statistics()->IterationCount() : 0;
    const bool ok = status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
    if (!ok || rounds >= settings.max_screening_rounds) break;
    std::vector<Row> close = nlp->close_pairs(
        nlp->x_solution.data(), settings.collision_margin + 0.5 * settings.screening_distance);
    std::vector<Row> missing;
    std::set_difference(close.begin(), close.end(), active.begin(), active.end(),
                        std::back_inserter(missing));
    if (missing.empty()) break;
    std::vector<Row> merged;
    std::set_union(active.begin(), active.end(), missing.begin(), missing.end(),
                   std::back_inserter(merged));
    active = std::move(merged);
    nlp->x_start = nlp->x_solution;
  }
  OcpSolution solution = nlp->solution;
  solution.solve_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  solution.ipopt_status = static_cast<int>(status);
  solution.iterations = iterations;
  solution.collision_rows = static_cast<int>(active.size());
  solution.screening_rounds = rounds + 1;
  const bool ok = status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
  solution.status = ok ? OcpStatus::kSolved : OcpStatus::kSolverFailed;
  if (!ok) solution.message = "Ipopt returned status " + std::to_string(static_cast<int>(status));
  return solution;
}

}  // namespace tandem::planner
