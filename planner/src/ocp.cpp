#include "tandem/planner/ocp.hpp"

#include "tandem/planner/ocp_nlp.hpp"

#include <malloc.h>
#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iterator>
#include <limits>
#include <mutex>
#include <numeric>
#include <sstream>

#include "nlp_shared.hpp"
#include "shooting_nlp.hpp"
#include "tandem/dynamics/collision.hpp"
#include "tandem/dynamics/error.hpp"
#include "tandem/dynamics/hybrid_dynamics.hpp"
#include "tandem/dynamics/hybrid_dynamics_derivatives.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "tandem/kkt/ldlt.hpp"
#include "tandem/planner/obstacle_filter.hpp"
#include "tandem/planner/pose_error.hpp"
#include "tandem/planner/reachability.hpp"
#include "tandem/planner/verification.hpp"

namespace tandem::planner {
namespace {

using Ipopt::Index;
using Ipopt::Number;

// Variables, knot after knot: [q (nt), qd (nt), u (nt)] for k = 0..K (K = P N intervals, P
// phases of N), then the interval durations h_0..h_(K-1). The robots are stacked in each block
// (robot r at offset_[r]), so with INT every defect row touches one joint; with FD (u: platform
// accelerations and arm efforts) a velocity defect row touches all of its robot's q, qd, u at
// both knots of its interval. Constraints: trapezoidal defects (2 nt per interval: positions,
// then velocities), the rows keeping the intervals of each phase equal, then per target its
// position (3 rows) and, when prescribed, quaternion vector (3) and branch inequality (1) at the
// knot ending its phase, then the grasp links (each other holder against the first: 3 position
// rows, rigid, or 1 distance row, paper, then 3 orientation rows) at knots 1..K, then the sphere
// pairs (11), self and inter-robot, of the active set: (knot, pair) rows, knots 1..K (knot 0 is the
// fixed start). solve_ocp screens the pairs: only those close along the current trajectory enter,
// and pairs found close after a solve are added before solving again. With an obstacle map, the
// candidates after the sphere pairs are the robots' spheres against the map's boxes (candidate
// pairs_.size() + s B + b for obstacle_spheres_[s] and box b of B), in the same rows and screened
// alike.
class IntTrapezoidalNlp : public Ipopt::TNLP {
 public:
  /// q_goal[r][w]: robot r's configuration at waypoint w (inverse kinematics), for the guess.
  /// tracked[r]: robot r's knot positions when it holds a workpiece (else empty), for the guess.
  /// intervals[p]: phase p's intervals (a re-solve's first phase has what remains of it, a
  /// refined grid more than settings.intervals).
  IntTrapezoidalNlp(const OcpProblem& problem, const OcpSettings& settings,
                    const std::vector<std::vector<Eigen::VectorXd>>& q_goal,
                    std::vector<Eigen::MatrixXd> tracked, const std::vector<int>& intervals)
      : robots_(problem.robots),
        settings_(settings),
        q_goal_(q_goal),
        tracked_(std::move(tracked)),
        P_(static_cast<int>(q_goal.front().size())),
        K_(std::accumulate(intervals.begin(), intervals.end(), 0)) {
    phase_knot_.push_back(0);
    for (int p = 0; p < P_; ++p)
      phase_knot_.push_back(phase_knot_.back() + intervals[static_cast<size_t>(p)]);
    for (int p = 0; p < P_; ++p)
      for (int k = phase_knot_[static_cast<size_t>(p)]; k < phase_knot_[static_cast<size_t>(p) + 1];
           ++k)
        interval_phase_.push_back(p);
    for (const auto& r : robots_) {
      offset_.push_back(nt_);
      nt_ += r.robot->model->nv();
      ws_.emplace_back(*r.robot->model);
      dynamics_ws_.emplace_back(*r.robot->model);
      split_.emplace_back(*r.robot->model, r.robot->platform_joints);
    }
    if (fd()) {
      // Each grasp's workpiece weighs on its holders in equal shares, as verification counts it.
      payload_.resize(robots_.size());
      for (const Grasp& grasp : problem.grasps)
        for (const GraspHolder& h : grasp.holders) {
          const auto& model = *robots_[static_cast<size_t>(h.robot)].robot->model;
          dynamics::FrameWrench w{h.frame, dynamics::Vector6::Zero()};
          w.wrench.head<3>() =
              grasp.mass / static_cast<double>(grasp.holders.size()) * model.gravity();
          if (grasp.mass > 0.0) payload_[static_cast<size_t>(h.robot)].push_back(w);
        }
      fd_qdd_.setZero((K_ + 1) * nt_);
      for (int k = 0; k <= K_; ++k)
        for (const auto& r : robots_) {
          const int nv = r.robot->model->nv();
          fd_jacobian_.push_back(Eigen::MatrixXd::Zero(nv, 3 * nv));
        }
    }
    defect_rows_ = K_ * 2 * nt_ + K_ - P_;
    for (size_t r = 0; r < robots_.size(); ++r)
      for (const auto& t : robots_[r].targets) {
        targets_.push_back({static_cast<int>(r), &t, pk(t.waypoint + 1), defect_rows_ + pose_rows_,
                            t.orientation ? 7 : 3});
        pose_rows_ += targets_.back().size;
      }
    errors_.resize(targets_.size());
    block_ = 3 * nt_;
    hs_ = settings_.transcription == Transcription::kHermiteSimpson;
    n_ = (K_ + 1) * block_ + K_ + (hs_ ? K_ * nt_ : 0);
    if (settings_.self_collision)
      for (size_t r = 0; r < robots_.size(); ++r) {
        const auto& collision = robots_[r].robot->collision;
        for (const auto& [ga, gb] : collision.self_pairs) {
          const auto& A = collision.self_groups[static_cast<size_t>(ga)];
          const auto& B = collision.self_groups[static_cast<size_t>(gb)];
          for (int sa = 0; sa < static_cast<int>(A.spheres.size()); ++sa)
            for (int sb = 0; sb < static_cast<int>(B.spheres.size()); ++sb)
              pairs_.push_back({static_cast<int>(r), static_cast<int>(r), {&A, sa}, {&B, sb}});
        }
      }
    if (settings_.inter_robot_collision)
      for (size_t ra = 0; ra < robots_.size(); ++ra)
        for (size_t rb = ra + 1; rb < robots_.size(); ++rb)
          for (const auto& A : robots_[ra].robot->collision.inter_robot_groups)
            for (const auto& B : robots_[rb].robot->collision.inter_robot_groups)
              for (int sa = 0; sa < static_cast<int>(A.spheres.size()); ++sa)
                for (int sb = 0; sb < static_cast<int>(B.spheres.size()); ++sb)
                  pairs_.push_back(
                      {static_cast<int>(ra), static_cast<int>(rb), {&A, sa}, {&B, sb}});
    // ---- obstacles (OcpProblem::obstacles) ----
    if (problem.obstacles) {
      obstacles_ = problem.obstacles;
      obstacle_spheres_ = obstacle_spheres(problem);
      obstacle_boxes_ = static_cast<int>(obstacles_->boxes().size());
      if (static_cast<double>(obstacle_spheres_.size()) * obstacle_boxes_ + pairs_.size() >
          std::numeric_limits<int>::max())
        throw Error(obstacles_->source() + ": " + std::to_string(obstacle_boxes_) +
                    " obstacle boxes are too many for the problem's spheres");
    }
    // ---- end obstacles ----
    grasp_row0_ = defect_rows_ + pose_rows_;
    for (const Grasp& grasp : problem.grasps)
      for (size_t h = 1; h < grasp.holders.size(); ++h) {
        const GraspHolder& first = grasp.holders.front();
        const GraspHolder& other = grasp.holders[h];
        GraspLink l;
        l.ri = first.robot;
        l.fi = first.frame;
        l.rj = other.robot;
        l.fj = other.frame;
        l.form = grasp.form;
        l.rows = grasp.form == GraspForm::kRigid ? 6 : 4;
        l.offset = grasp_offset(problem, grasp, h);
        l.distance = l.offset.p.norm();
        l.row = link_rows_;
        l.tcp_i = {"tcp", first.frame, {dynamics::Sphere{}}};
        l.tcp_j = {"tcp", other.frame, {dynamics::Sphere{}}};
        const int ni = robots_[static_cast<size_t>(l.ri)].robot->model->nv();
        const int nj = robots_[static_cast<size_t>(l.rj)].robot->model->nv();
        l.J_i.setZero(6, ni);
        l.J_j.setZero(6, nj);
        l.Jp_i.setZero(3, ni);
        l.Jp_j.setZero(3, nj);
        l.Jo_i.setZero(3, ni);
        l.Jo_j.setZero(3, nj);
        l.g_i.setZero(ni);
        l.g_j.setZero(nj);
        l.H_ba.setZero(nj, ni);
        link_rows_ += l.rows;
        links_.push_back(std::move(l));
      }
    collision_row0_ = grasp_row0_ + K_ * link_rows_;
    m_ = collision_row0_;
    for (const auto& r : robots_) {
      const int nv = r.robot->model->nv();
      block_hessian_.push_back(Eigen::MatrixXd::Zero(nv, nv));
      gradient_.push_back(Eigen::VectorXd::Zero(nv));
    }
    for (size_t ra = 0; ra < robots_.size(); ++ra)
      for (size_t rb = ra + 1; rb < robots_.size(); ++rb)
        coupling_hessian_.push_back(
            Eigen::MatrixXd::Zero(robots_[rb].robot->model->nv(), robots_[ra].robot->model->nv()));
    if (settings_.posture_weight > 0.0 &&
        std::all_of(robots_.begin(), robots_.end(),
                    [](const OcpRobot& r) { return r.robot->home; }))
      for (size_t r = 0; r < robots_.size(); ++r) {
        const auto& robot = *robots_[r].robot;
        // Home on the turns of the goal's configuration: a wrist is not wound back a turn.
        posture_.push_back(nearest_turns(*robot.model, *robot.home, q_goal_[r].back()));
        posture_weight_.push_back(
            Eigen::VectorXd::Constant(robot.model->nv(), settings_.posture_weight));
        for (const int j : robot.platform_joints) posture_weight_.back()[j] = 0.0;
      }
    build_jacobian_structure();
    build_hessian_structure();
  }

  OcpSolution solution;
  std::vector<Number> x_solution;  ///< the last solve's primal solution
  std::vector<Number> x_start;     ///< where the next solve starts (the guess if empty)
  /// Ipopt stops at the first iteration after this time.
  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();
  /// Ipopt stops when the optimality error has not halved in this many iterations (0: never),
  /// and says so here.
  int stall_window = 0;
  bool stalled = false;
  /// And at the first iteration after this is set (OcpSolver::set_stop), if not null.
  const std::atomic<bool>* stop = nullptr;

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
    build_jacobian_structure();
    build_hessian_structure();
  }

  const std::vector<CollisionRow>& active() const { return active_; }
  int first_intervals() const { return phase_knot_[1]; }
  std::vector<int> phase_intervals() const {
    std::vector<int> n;
    for (int p = 0; p < P_; ++p) n.push_back(intervals(p));
    return n;
  }
  /// Robot r's configuration at each waypoint, from inverse kinematics.
  const std::vector<std::vector<Eigen::VectorXd>>& q_goal() const { return q_goal_; }
  /// Puts the problem's starts into knot 0 of x_start.
  void set_start_knot() {
    for (size_t r = 0; r < robots_.size(); ++r)
      for (int j = 0; j < robots_[r].robot->model->nv(); ++j) {
        const auto iq = static_cast<size_t>(q_index(0, static_cast<int>(r), j));
        x_start[iq] = robots_[r].q0[j];
        x_start[iq + static_cast<size_t>(nt_)] =
            robots_[r].qd0.size() > 0 ? robots_[r].qd0[j] : 0.0;
      }
  }

  /// The candidate rows whose distance along trajectory x is below `threshold` (m).
  std::vector<CollisionRow> close_pairs(const Number* x, double threshold) {
    std::vector<CollisionRow> rows;
    for (int k = 1; k <= K_; ++k) {
      if (!set_knot(x, k)) break;
      for (size_t p = 0; p < pairs_.size(); ++p)
        if (separation(pairs_[p]) < threshold) rows.push_back({k, static_cast<int>(p)});
      // ---- obstacles: the boxes within the same distance beyond obstacle_margin ----
      for (size_t s = 0; s < obstacle_spheres_.size(); ++s) {
        const ObstacleSphere& o = obstacle_spheres_[s];
        const auto r = static_cast<size_t>(o.robot);
        const double reach = o.sphere.sphere().radius + settings_.obstacle_margin + threshold -
                             settings_.collision_margin;
        obstacles_->boxes_near(dynamics::sphere_center(*robots_[r].robot->model, ws_[r], o.sphere),
                               std::min(reach, 1e6), near_boxes_);
        for (const std::uint32_t b : near_boxes_)
          rows.push_back(
              {k, static_cast<int>(pairs_.size() + s * static_cast<size_t>(obstacle_boxes_) + b)});
      }
      // ---- end obstacles ----
    }
    return rows;
  }

  /// The least of rows' distances along trajectory x beyond what they must keep (m; negative:
  /// violated), rows sorted by knot; +infinity for none.
  double least_clearance(const std::vector<CollisionRow>& rows, const Number* x) {
    double least = std::numeric_limits<double>::infinity();
    int knot = -1;
    for (const CollisionRow& row : rows) {
      if (row.knot != knot && !set_knot(x, knot = row.knot)) return -least;
      if (is_obstacle(row)) {
        const ObstacleRow o = obstacle_row(row);
        const auto r = static_cast<size_t>(o.sphere->robot);
        box_signed_distance(
            *o.box, dynamics::sphere_center(*robots_[r].robot->model, ws_[r], o.sphere->sphere),
            obstacle_query_);
        least = std::min(least, obstacle_query_.distance - o.sphere->sphere.sphere().radius -
                                    settings_.obstacle_margin);
      } else {
        least = std::min(
            least, separation(pairs_[static_cast<size_t>(row.pair)]) - settings_.collision_margin);
      }
    }
    return least;
  }

  /// The next solve starts at the last solution with its multipliers.
  void start_from_last_solve() {
    x_start = x_solution;
    z_L_start_ = z_L_solution_;
    z_U_start_ = z_U_solution_;
    lambda_start_.assign(lambda_solution_.begin(), lambda_solution_.begin() + collision_row0_);
    warm_rows_ = solved_active_;
    warm_row_lambda_.assign(lambda_solution_.begin() + collision_row0_, lambda_solution_.end());
  }

  /// What a re-solve needs of an accepted solve: its variables and multipliers and where they
  /// sit. Plain data, so that it outlives the NLP it came from.
  struct Snapshot {
    int K = 0, grasp_row0 = 0, collision_row0 = 0;
    std::vector<int> phase_knot;
    struct TargetRows {
      int robot, waypoint, frame, row;
    };
    std::vector<TargetRows> targets;
    std::vector<CollisionRow> active;
    std::vector<Number> z_L, z_U, lambda;
    OcpSolution trajectory;  ///< knot times, q, qd, u
  };
  /// The last solve's.
  Snapshot snapshot() const {
    Snapshot s;
    s.K = K_;
    s.phase_knot = phase_knot_;
    s.grasp_row0 = grasp_row0_;
    s.collision_row0 = collision_row0_;
    for (const Target& t : targets_)
      s.targets.push_back({t.robot, t.target->waypoint, t.target->frame, t.row});
    s.active = solved_active_;
    s.z_L = z_L_solution_;
    s.z_U = z_U_solution_;
    s.lambda = lambda_solution_;
    s.trajectory = solution;
    return s;
  }

  /// The next solve starts from snapshot s, `elapsed` s into it, its first `dropped` phases done
  /// (this NLP has the others and the same robots): the first remaining phase is squeezed
  /// into what remains of it, the others keep their times. Primal values are the snapshot's
  /// interpolant at the old times of the new knots, multipliers those of the nearest old knot
  /// or interval. `refine`: this NLP is the snapshot's problem on a finer grid (elapsed 0, none
  /// dropped): the multipliers of per-knot rows and bounds, a quadrature's weights of the
  /// continuous multipliers, shrink with the intervals, and the first control is not held.
  /// Returns the collision rows so carried over; the caller activates them.
  std::vector<CollisionRow> shift_from(const Snapshot& s, double elapsed, int dropped,
                                       bool refine = false) {
    const Eigen::VectorXd& T = s.trajectory.times;
    const std::vector<int>& opk = s.phase_knot;
    auto old_time = [&](int k) {
      const int p = k == K_ ? P_ - 1 : interval_phase_[static_cast<size_t>(k)];
      const size_t op = static_cast<size_t>(p + dropped);
      const double begin = p == 0 ? elapsed : T[opk[op]];
      return begin + (T[opk[op + 1]] - begin) * (k - pk(p)) / intervals(p);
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
      const int p = k == K_ ? P_ - 1 : interval_phase_[static_cast<size_t>(k)];
      const int i = interval(t);
      return (T[opk[static_cast<size_t>(p) + 1]] - T[opk[static_cast<size_t>(p)]]) / intervals(p) /
             (T[i + 1] - T[i]);
    };
    Eigen::VectorXd q, qd, qdd;
    for (int k = 0; k <= K_; ++k) {
      const double t = old_time(k);
      const int i = interval(t);
      const double f = std::clamp((t - T[i]) / (T[i + 1] - T[i]), 0.0, 1.0);
      const double weight = ratio(k, t);
      for (size_t r = 0; r < robots_.size(); ++r) {
        interpolate(s.trajectory, r, t, q, qd, qdd);
        const Eigen::MatrixXd& u = s.trajectory.u[r];
        for (int j = 0; j < robots_[r].robot->model->nv(); ++j) {
          const auto iq = static_cast<size_t>(q_index(k, static_cast<int>(r), j));
          x_start[iq] = q[j];
          x_start[iq + static_cast<size_t>(nt_)] = qd[j];
          x_start[iq + 2 * static_cast<size_t>(nt_)] = (1.0 - f) * u(i, j) + f * u(i + 1, j);
        }
      }
      const int kk = nearest(t);
      for (int v = 0; v < block_; ++v) {
        z_L_start_[static_cast<size_t>(k * block_ + v)] =
            weight * s.z_L[static_cast<size_t>(kk * block_ + v)];
        z_U_start_[static_cast<size_t>(k * block_ + v)] =
            weight * s.z_U[static_cast<size_t>(kk * block_ + v)];
      }
    }
    const int old_h0 = (s.K + 1) * block_;
    for (int k = 0; k < K_; ++k) {
      const int i = interval(0.5 * (old_time(k) + old_time(k + 1)));
      x_start[static_cast<size_t>(h_index(k))] = old_time(k + 1) - old_time(k);
      z_L_start_[static_cast<size_t>(h_index(k))] = s.z_L[static_cast<size_t>(old_h0 + i)];
      z_U_start_[static_cast<size_t>(h_index(k))] = s.z_U[static_cast<size_t>(old_h0 + i)];
      for (int row = 0; row < 2 * nt_; ++row)
        lambda_start_[static_cast<size_t>(k * 2 * nt_ + row)] =
            s.lambda[static_cast<size_t>(i * 2 * nt_ + row)];
    }
    // The rows keeping a phase's intervals equal: the first phase's are its last ones. Their
    // multipliers telescope along the phase (the stationarity of h_k is
    // df/dh_k + lambda_k - lambda_(k-1) = 0): cut after j intervals, the chain restarts at 0.
    for (int p = 0; p < P_ && !refine; ++p) {  // refining: they start at 0
      const size_t op = static_cast<size_t>(p + dropped);
      const int j = opk[op + 1] - opk[op] - intervals(p);
      const int row0 = s.K * 2 * nt_ + opk[op] - static_cast<int>(op);
      const double cut = j > 0 ? s.lambda[static_cast<size_t>(row0 + j - 1)] : 0.0;
      for (int i = 0; i + 1 < intervals(p); ++i)
        lambda_start_[static_cast<size_t>(duration_row(p, i))] =
            s.lambda[static_cast<size_t>(row0 + i + j)] - cut;
    }
    for (const Target& t : targets_)
      for (const auto& o : s.targets)
        if (o.robot == t.robot && o.frame == t.target->frame &&
            o.waypoint == t.target->waypoint + dropped)
          for (int i = 0; i < t.size; ++i)
            lambda_start_[static_cast<size_t>(t.row + i)] =
                s.lambda[static_cast<size_t>(o.row + i)];
    std::vector<CollisionRow> rows;
    warm_row_lambda_.clear();
    for (int k = 1; k <= K_; ++k) {
      const double t = old_time(k);
      const int kk = std::max(1, nearest(t));
      const double weight = ratio(k, t);
      for (int i = 0; i < link_rows_; ++i)
        lambda_start_[static_cast<size_t>(grasp_row0_ + (k - 1) * link_rows_ + i)] =
            weight * s.lambda[static_cast<size_t>(s.grasp_row0 + (kk - 1) * link_rows_ + i)];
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
    start_u_.assign(x_start.begin() + 2 * nt_, x_start.begin() + 3 * nt_);
    for (size_t r = 0; r < robots_.size(); ++r)
      for (int j = 0; j < robots_[r].robot->model->nv(); ++j) {
        const double limit = settings_.limit_scale * robots_[r].robot->acceleration_limits[j];
        Number& u = start_u_[static_cast<size_t>(offset_[r] + j)];
        if (!fd() || split_[r].is_platform(j)) u = std::clamp(u, -limit, limit);
      }
    return rows;
  }

  /// After shift_from and with the rows active: prices the first phase's time so that the
  /// shifted solution is stationary in its durations. The accepted plan's intervals were kept
  /// equal with those already run; cut off from them, its rest would want other durations (by
  /// the multiplier of the cut linking row), and Ipopt would spend iterations moving the whole
  /// plan. With the price, a re-solve from a state on the plan returns the plan, as the whole
  /// problem with its past fixed would; the linking rows' multipliers follow from the
  /// stationarity of each duration.
  void price_first_phase() {
    time_price_ = 0.0;
    std::vector<Number> grad(static_cast<size_t>(n_)), values(jac_rows_.size());
    std::vector<Number> lambda(static_cast<size_t>(m_), 0.0);
    std::copy(lambda_start_.begin(), lambda_start_.end(), lambda.begin());
    if (!eval_grad_f(n_, x_start.data(), true, grad.data()) ||
        !eval_jac_g(n_, x_start.data(), true, m_, static_cast<Index>(values.size()), nullptr,
                    nullptr, values.data()))
      return;
    // Each first-phase duration's residual without the linking rows.
    const int n0 = pk(1);
    std::vector<double> r(static_cast<size_t>(n0), 0.0);
    for (int k = 0; k < n0; ++k)
      r[static_cast<size_t>(k)] = grad[static_cast<size_t>(h_index(k))] -
                                  z_L_start_[static_cast<size_t>(h_index(k))] +
                                  z_U_start_[static_cast<size_t>(h_index(k))];
    for (size_t e = 0; e < values.size(); ++e) {
      const int col = jac_cols_[e] - h_index(0), row = jac_rows_[e];
      if (col < 0 || col >= n0 || row >= K_ * 2 * nt_) continue;  // defect rows only
      r[static_cast<size_t>(col)] += values[e] * lambda[static_cast<size_t>(row)];
    }
    double sum = 0.0;
    for (double v : r) sum += v;
    time_price_ = -sum / n0;
    double chain = 0.0;  // h_k: r_k + price + lambda_k - lambda_(k-1) = 0
    for (int k = 0; k + 1 < n0; ++k) {
      chain -= r[static_cast<size_t>(k)] + time_price_;
      lambda_start_[static_cast<size_t>(duration_row(0, k))] = chain;
    }
  }

  /// How many of `rows` are obstacle rows.
  int obstacle_rows(const std::vector<CollisionRow>& rows) const {
    return static_cast<int>(std::count_if(
        rows.begin(), rows.end(), [this](const CollisionRow& r) { return is_obstacle(r); }));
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
    for (int k = 0; k <= K_; ++k) {
      for (size_t r = 0; r < robots_.size(); ++r) {
        const auto& model = *robots_[r].robot->model;
        const Eigen::VectorXd& acc = robots_[r].robot->acceleration_limits;
        for (int j = 0; j < model.nv(); ++j) {
          const auto& joint = model.joint(j);
          const int iq = q_index(k, static_cast<int>(r), j);
          // The start is fixed through its bounds (Ipopt removes fixed variables); the end is
          // at rest; waypoints in between are passed with any velocity.
          const double margin =
              std::min(settings_.position_margin, 0.25 * (joint.upper - joint.lower));
          x_l[iq] = k == 0 ? robots_[r].q0[j] : joint.lower + margin;
          x_u[iq] = k == 0 ? robots_[r].q0[j] : joint.upper - margin;
          const bool fixed = k == 0 || k == K_;
          const double v = k == 0 && robots_[r].qd0.size() > 0 ? robots_[r].qd0[j] : 0.0;
          const double v_max = settings_.limit_scale * joint.velocity_limit;
          x_l[iq + nt_] = fixed ? v : -v_max;
          x_u[iq + nt_] = fixed ? v : v_max;
          // FD drives the arm joints by effort, INT every joint by acceleration.
          const double u_max = fd() && !split_[r].is_platform(j) ? joint.effort_limit
                                                                 : settings_.limit_scale * acc[j];
          // A re-solve starts with the control the plan in force has there (start_u_).
          const bool held = k == 0 && !start_u_.empty();
          x_l[iq + 2 * nt_] = held ? start_u_[static_cast<size_t>(offset_[r] + j)] : -u_max;
          x_u[iq + 2 * nt_] = held ? start_u_[static_cast<size_t>(offset_[r] + j)] : u_max;
        }
      }
    }
    internal::set_shared_bounds(
        settings_, K_, [this](int k) { return h_index(k); }, targets_, collision_row0_, m_, x_l,
        x_u, g_l, g_u);
    for (size_t i = 0; i < active_.size(); ++i)  // obstacles
      if (is_obstacle(active_[i]))
        g_l[collision_row0_ + static_cast<int>(i)] = settings_.obstacle_margin;
    for (int k = 0; hs_ && k < K_; ++k)
      for (size_t r = 0; r < robots_.size(); ++r)
        for (int j = 0; j < robots_[r].robot->model->nv(); ++j) {
          const int im = um_index(k, offset_[r] + j);
          x_l[im] = -robots_[r].robot->acceleration_limits[j];
          x_u[im] = robots_[r].robot->acceleration_limits[j];
        }
    return true;
  }

  bool get_starting_point(Index, bool, Number* x, bool init_z, Number* z_L, Number* z_U, Index,
                          bool init_lambda, Number* lambda) override {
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
    for (int p = 0; p < P_; ++p) {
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
      const int n = intervals(p);
      for (int k = pk(p); k < pk(p + 1); ++k) x[h_index(k)] = T / n;
      for (int k = pk(p); k <= pk(p + 1); ++k) {
        const double s = static_cast<double>(k - pk(p)) / n;
        for (size_t r = 0; r < robots_.size(); ++r) {
          if (tracked_[r].size() > 0) {
            set_tracked_knot(x, r, k, T / n);
            continue;
          }
          const Eigen::VectorXd& a = phase_start(r, p);
          const Eigen::VectorXd& b = q_goal_[r][static_cast<size_t>(p)];
          for (int j = 0; j < robots_[r].robot->model->nv(); ++j) {
            const double dq = b[j] - a[j];
            const int iq = q_index(k, static_cast<int>(r), j);
            x[iq] = a[j] + (3 * s * s - 2 * s * s * s) * dq;
            x[iq + nt_] = (6 * s - 6 * s * s) * dq / T;
            x[iq + 2 * nt_] = (6 - 12 * s) * dq / (T * T);
          }
        }
      }
    }
    for (int k = 0; hs_ && k < K_; ++k)
      for (int j = 0; j < nt_; ++j)
        x[um_index(k, j)] = 0.5 * (x[u_index(k, j)] + x[u_index(k + 1, j)]);
    if (fd()) fd_controls_from_accelerations(x);
    return true;
  }

  // J1 = sum of the interval durations; J2 adds the quadrature of w u^T u over each interval:
  // trapezoidal h_k w (|u_k|^2 + |u_k+1|^2) / 2, Simpson h_k w (|u_k|^2 + 4 |u_m|^2 + |u_k+1|^2)
  // / 6.
  bool eval_f(Index, const Number* x, bool, Number& f) override {
    f = 0.0;
    const bool effort = settings_.cost == Cost::kTimeAndEffort;
    for (int k = 0; k < K_; ++k)
      f += x[h_index(k)] *
           (1.0 + (effort ? interval_effort(x, k) : 0.0) + (k < pk(1) ? time_price_ : 0.0));
    for (size_t r = 0; r < posture_.size(); ++r)
      for (Eigen::Index j = 0; j < posture_[r].size(); ++j) {
        const double d = x[q_index(K_, static_cast<int>(r), static_cast<int>(j))] - posture_[r][j];
        f += 0.5 * posture_weight_[r][j] * d * d;
      }
    return true;
  }

  bool eval_grad_f(Index, const Number* x, bool, Number* grad) override {
    std::fill(grad, grad + n_, 0.0);
    for (size_t r = 0; r < posture_.size(); ++r)
      for (Eigen::Index j = 0; j < posture_[r].size(); ++j) {
        const int i = q_index(K_, static_cast<int>(r), static_cast<int>(j));
        grad[i] = posture_weight_[r][j] * (x[i] - posture_[r][j]);
      }
    const bool effort = settings_.cost == Cost::kTimeAndEffort;
    const double w = settings_.effort_weight;
    for (int k = 0; k < K_; ++k) {
      const double h = x[h_index(k)];
      grad[h_index(k)] =
          1.0 + (effort ? interval_effort(x, k) : 0.0) + (k < pk(1) ? time_price_ : 0.0);
      if (!effort) continue;
      const double c = hs_ ? 1.0 / 3.0 : 1.0;  // 2 x the end knots' quadrature weight
      for (int j = 0; j < nt_; ++j) {
        grad[u_index(k, j)] += c * h * w * x[u_index(k, j)];
        grad[u_index(k + 1, j)] += c * h * w * x[u_index(k + 1, j)];
        if (hs_) grad[um_index(k, j)] += 4.0 / 3.0 * h * w * x[um_index(k, j)];
      }
    }
    return true;
  }

  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    if (fd() && !fd_accelerations(x)) return false;
    for (int k = 0; k < K_; ++k) {
      const double h = x[h_index(k)];
      for (int j = 0; j < nt_; ++j) {
        const int a = k * block_ + j, b = a + block_;
        const int row = k * 2 * nt_ + j;
        g[row] = x[b] - x[a] - 0.5 * h * (x[a + nt_] + x[b + nt_]);
        if (fd()) continue;  // fd_defects below
        if (hs_) {
          // Simpson with the midpoint state of the cubic through both knots; for u = qdd it is
          // the exact integral of a control quadratic on the interval.
          g[row] -= h * h / 12.0 * (x[a + 2 * nt_] - x[b + 2 * nt_]);
          g[row + nt_] = x[b + nt_] - x[a + nt_] -
                         h / 6.0 * (x[a + 2 * nt_] + 4.0 * x[um_index(k, j)] + x[b + 2 * nt_]);
          continue;
        }
        g[row + nt_] = x[b + nt_] - x[a + nt_] - 0.5 * h * (x[a + 2 * nt_] + x[b + 2 * nt_]);
      }
      if (fd()) fd_defects(x, k, g);
    }
    for (int p = 0; p < P_; ++p)
      for (int i = 0; i + 1 < intervals(p); ++i) {
        const int k = pk(p) + i;
        g[duration_row(p, i)] = x[h_index(k)] - x[h_index(k + 1)];
      }
    if (!target_errors(x)) return false;
    for (size_t t = 0; t < targets_.size(); ++t)
      for (int i = 0; i < targets_[t].size; ++i) g[targets_[t].row + i] = errors_[t].value[i];
    for (int k = 1; k <= K_ && !links_.empty(); ++k) {
      if (!set_knot(x, k)) return false;
      for (GraspLink& l : links_) {
        evaluate_link(l);
        for (int i = 0; i < l.rows; ++i) g[link_row(k, l) + i] = l.value[i];
      }
    }
    if (!for_each_collision_pair(x, [&](int row, const Pair& p) { g[row] = separation(p); }))
      return false;
    return for_each_obstacle_row(
        x, [&](int row, const ObstacleRow& o) { g[row] = obstacle_distance(o); });
  }

  bool eval_jac_g(Index, const Number* x, bool, Index, Index nele, Index* rows, Index* cols,
                  Number* values) override {
    if (!values) {
      internal::copy_sparsity(jac_rows_, jac_cols_, nele, rows, cols);
      return true;
    }
    Index e = 0;
    if (fd() && !fd_derivatives(x)) return false;
    for (int k = 0; k < K_; ++k) {
      const double h = x[h_index(k)];
      for (int j = 0; j < nt_; ++j) {
        const int a = k * block_ + j, b = a + block_;
        const double ua = x[a + 2 * nt_], ub = x[b + 2 * nt_];
        // position defect: q_a, q_b, qd_a, qd_b, h_k (Hermite-Simpson: then u_a, u_b)
        values[e++] = -1.0;
        values[e++] = 1.0;
        values[e++] = -0.5 * h;
        values[e++] = -0.5 * h;
        values[e++] = -0.5 * (x[a + nt_] + x[b + nt_]) - (hs_ ? h / 6.0 * (ua - ub) : 0.0);
        if (hs_) {
          values[e++] = -h * h / 12.0;
          values[e++] = h * h / 12.0;
        }
        if (fd()) continue;  // fd_defect_jacobian below
        // velocity defect: qd_a, qd_b, u_a, u_b, h_k (Hermite-Simpson: then u_m)
        const double um = hs_ ? x[um_index(k, j)] : 0.0;
        values[e++] = -1.0;
        values[e++] = 1.0;
        values[e++] = hs_ ? -h / 6.0 : -0.5 * h;
        values[e++] = hs_ ? -h / 6.0 : -0.5 * h;
        values[e++] = hs_ ? -(ua + 4.0 * um + ub) / 6.0 : -0.5 * (ua + ub);
        if (hs_) values[e++] = -4.0 * h / 6.0;
      }
      if (fd()) fd_defect_jacobian(x, k, values, e);
    }
    for (int i = 0; i < K_ - P_; ++i) {  // h_k - h_k+1 within each phase
      values[e++] = 1.0;
      values[e++] = -1.0;
    }
    if (!target_errors(x)) return false;
    for (size_t t = 0; t < targets_.size(); ++t)
      for (int row = 0; row < targets_[t].size; ++row)
        for (int j = 0; j < robots_[static_cast<size_t>(targets_[t].robot)].robot->model->nv(); ++j)
          values[e++] = errors_[t].jacobian(row, j);
    for (int k = 1; k <= K_ && !links_.empty(); ++k) {
      if (!set_knot(x, k)) return false;
      for (GraspLink& l : links_) {
        evaluate_link(l);
        for (int row = 0; row < l.rows; ++row) {
          for (Eigen::Index j = 0; j < l.J_i.cols(); ++j) values[e++] = l.J_i(row, j);
          if (l.ri != l.rj)
            for (Eigen::Index j = 0; j < l.J_j.cols(); ++j) values[e++] = l.J_j(row, j);
        }
      }
    }
    const bool pairs_ok = for_each_collision_pair(x, [&](int, const Pair& p) {
      distance(p);  // gradients into gradient_[p.ra] (and gradient_[p.rb])
      for (int r : {p.ra, p.rb}) {
        for (Eigen::Index j = 0; j < gradient_[static_cast<size_t>(r)].size(); ++j)
          values[e++] = gradient_[static_cast<size_t>(r)][j];
        if (p.ra == p.rb) break;
      }
    });
    return pairs_ok && for_each_obstacle_row(x, [&](int, const ObstacleRow& o) {
             obstacle_distance(o);  // gradient into gradient_[robot]
             const Eigen::VectorXd& grad = gradient_[static_cast<size_t>(o.sphere->robot)];
             for (Eigen::Index j = 0; j < grad.size(); ++j) values[e++] = grad[j];
           });
  }

  // Entries in the order of build_hessian_structure; repeated entries are summed by Ipopt.
  bool eval_h(Index, const Number* x, bool, Number obj_factor, Index, const Number* lambda, bool,
              Index nele, Index* rows, Index* cols, Number* values) override {
    if (!values) {
      internal::copy_sparsity(hess_rows_, hess_cols_, nele, rows, cols);
      return true;
    }
    if (fd()) return false;  // no structure: solve_ocp approximates the FD Hessian
    const bool effort = settings_.cost == Cost::kTimeAndEffort;
    const double w = settings_.effort_weight;
    Index e = 0;
    // Defects are bilinear in h_k and the velocities (position rows) or controls (velocity
    // rows): d^2 / dh_k dv = -1 / 2 for both knots of the interval.
    // Hermite-Simpson adds the h^2 terms of the position rows and the midpoint controls.
    for (int k = 0; k < K_; ++k)
      for (int j = 0; j < nt_; ++j) {
        const double lp = lambda[k * 2 * nt_ + j], lv = lambda[k * 2 * nt_ + nt_ + j];
        values[e++] = -0.5 * lp;  // (h_k, qd_a)
        values[e++] = -0.5 * lp;  // (h_k, qd_b)
        if (!hs_) {
          values[e++] = -0.5 * lv;  // (h_k, u_a)
          values[e++] = -0.5 * lv;  // (h_k, u_b)
          continue;
        }
        const double h = x[h_index(k)];
        const double ua = x[u_index(k, j)], ub = x[u_index(k + 1, j)];
        values[e++] = -h / 6.0 * lp - lv / 6.0;  // (h_k, u_a)
        values[e++] = h / 6.0 * lp - lv / 6.0;   // (h_k, u_b)
        values[e++] = -(ua - ub) / 6.0 * lp;     // (h_k, h_k)
        values[e++] = -4.0 / 6.0 * lv;           // (h_k, u_m)
      }
    // J2: h_k times the interval's effort rate (see eval_f).
    if (effort)
      for (int k = 0; k < K_; ++k)
        for (int j = 0; j < nt_; ++j) {
          const double c = obj_factor * w * (hs_ ? 1.0 / 3.0 : 1.0), h = x[h_index(k)];
          values[e++] = c * x[u_index(k, j)];      // (h_k, u_k)
          values[e++] = c * x[u_index(k + 1, j)];  // (h_k, u_k+1)
          values[e++] = c * h;                     // (u_k, u_k)
          values[e++] = c * h;                     // (u_k+1, u_k+1)
          if (!hs_) continue;
          values[e++] = 4.0 * c * x[um_index(k, j)];  // (h_k, u_m)
          values[e++] = 4.0 * c * h;                  // (u_m, u_m)
        }
    // Per knot with targets, grasps or collision rows: one dense block per robot, then one
    // coupling block per pair of robots.
    size_t next = 0;  // the first active collision row at or after the knot
    for (const int k : hessian_knots_) {
      for (auto& H : block_hessian_) H.setZero();
      for (auto& H : coupling_hessian_) H.setZero();
      if (!set_knot(x, k)) return false;
      if (k == K_)
        for (size_t r = 0; r < posture_.size(); ++r)
          block_hessian_[r].diagonal() += obj_factor * posture_weight_[r];
      for (size_t t = 0; t < targets_.size(); ++t) {
        if (targets_[t].knot != k) continue;
        const auto r = static_cast<size_t>(targets_[t].robot);
        Eigen::Matrix<double, 7, 1> weights = Eigen::Matrix<double, 7, 1>::Zero();
        for (int i = 0; i < targets_[t].size; ++i) weights[i] = lambda[targets_[t].row + i];
        add_pose_error_hessian(*robots_[r].robot->model, ws_[r], targets_[t].target->frame,
                               targets_[t].target->pose, weights, block_hessian_[r]);
      }
      if (k >= 1)
        for (GraspLink& l : links_) add_link_hessian(l, lambda + link_row(k, l));
      while (next < active_.size() && active_[next].knot < k) ++next;
      for (; next < active_.size() && active_[next].knot == k; ++next) {
        const double weight = lambda[collision_row0_ + static_cast<int>(next)];
        if (weight == 0.0) continue;
        if (is_obstacle(active_[next])) {
          add_obstacle_hessian(obstacle_row(active_[next]), weight);
          continue;
        }
        const Pair& pair = pairs_[static_cast<size_t>(active_[next].pair)];
        const auto ra = static_cast<size_t>(pair.ra), rb = static_cast<size_t>(pair.rb);
        if (ra == rb)
          dynamics::add_sphere_distance_hessian(*robots_[ra].robot->model, ws_[ra], pair.a, pair.b,
                                                weight, block_hessian_[ra]);
        else
          dynamics::add_sphere_distance_hessian(
              *robots_[ra].robot->model, ws_[ra], pair.a, *robots_[rb].robot->model, ws_[rb],
              pair.b, weight, block_hessian_[ra], block_hessian_[rb], coupling(ra, rb));
      }
      for (const auto& H : block_hessian_) emit_lower(H, values, e);
      for (const auto& H : coupling_hessian_)
        for (Eigen::Index c = 0; c < H.cols(); ++c)
          for (Eigen::Index r = 0; r < H.rows(); ++r) values[e++] = H(r, c);
    }
    return true;
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Index iteration, Number, Number inf_pr,
                             Number inf_du, Number mu, Number, Number, Number, Number, Index,
                             const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    if (std::chrono::steady_clock::now() >= deadline || (stop && stop->load())) return false;
    // A stall: the optimality error max(inf_pr, inf_du, mu) has not halved in stall_window
    // iterations (Tandem's LDL^T ran 500 and 3000 iterations next to a cooperative optimum
    // where MUMPS converged in 30).
    const double error = std::max({inf_pr, inf_du, mu});
    if (iteration == 0 || error < 0.5 * best_error_) {
      best_error_ = error;
      best_iteration_ = iteration;
    }
    stalled = stall_window > 0 && iteration - best_iteration_ >= stall_window;
    return !stalled;
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* z_L,
                         const Number* z_U, Index m, const Number*, const Number* lambda, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    x_solution.assign(x, x + n);
    z_L_solution_.assign(z_L, z_L + n);
    z_U_solution_.assign(z_U, z_U + n);
    lambda_solution_.assign(lambda, lambda + m);
    solved_active_ = active_;
    solution = trajectory(x);
  }

  /// The knot times and per-robot trajectories of the variables x.
  OcpSolution trajectory(const Number* x) {
    OcpSolution out;
    out.model = settings_.model;
    out.phase_durations.resize(P_);
    out.phase_durations.setZero();
    for (int k = 0; k < K_; ++k)
      out.phase_durations[interval_phase_[static_cast<size_t>(k)]] += x[h_index(k)];
    out.times.resize(K_ + 1);
    out.times[0] = 0.0;
    for (int k = 0; k < K_; ++k) out.times[k + 1] = out.times[k] + x[h_index(k)];
    out.t_opt = out.times[K_];
    out.q.clear();
    out.qd.clear();
    out.qdd.clear();
    out.u.clear();
    for (size_t r = 0; r < robots_.size(); ++r) {
      const int nv = robots_[r].robot->model->nv();
      Eigen::MatrixXd q(K_ + 1, nv), qd(K_ + 1, nv), u(K_ + 1, nv);
      for (int k = 0; k <= K_; ++k)
        for (int j = 0; j < nv; ++j) {
          const int iq = q_index(k, static_cast<int>(r), j);
          q(k, j) = x[iq];
          qd(k, j) = x[iq + nt_];
          u(k, j) = x[iq + 2 * nt_];
        }
      Eigen::MatrixXd qdd = u;
      if (fd())
        for (int k = 0; k <= K_; ++k)
          qdd.row(k) =
              dynamics::hybrid_dynamics(*robots_[r].robot->model, dynamics_ws_[r], split_[r],
                                        q.row(k).transpose(), qd.row(k).transpose(),
                                        u.row(k).transpose(), payload_[r])
                  .transpose();
      out.q.push_back(std::move(q));
      out.qd.push_back(std::move(qd));
      out.qdd.push_back(std::move(qdd));
      out.u.push_back(std::move(u));
      if (!hs_) continue;
      Eigen::MatrixXd mid(K_, nv);
      for (int k = 0; k < K_; ++k)
        for (int j = 0; j < nv; ++j) mid(k, j) = x[um_index(k, offset_[r] + j)];
      out.qdd_mid.push_back(std::move(mid));
    }
    return out;
  }

  /// Empty when the start is collision-free; otherwise the closest pair, in words.
  std::string start_collision(const Number* x) {
    if (!set_knot(x, 0)) return "the start is not finite";
    for (const Pair& p : pairs_) {
      const double d = separation(p);
      if (d >= settings_.collision_margin - settings_.start_overlap - 1e-9) continue;
      std::ostringstream s;
      s << "the start is in collision: robot '" << robots_[static_cast<size_t>(p.ra)].robot->name
        << "' sphere " << p.a.index << " of group '" << p.a.group->name << "' and robot '"
        << robots_[static_cast<size_t>(p.rb)].robot->name << "' sphere " << p.b.index
        << " of group '" << p.b.group->name << "' are " << d << " m apart (margin "
        << settings_.collision_margin << " m)";
      return s.str();
    }
    // ---- obstacles: the self filter removed what the robots touched when the map was taken,
    // so this finds a margin wider than the filter, or robots that moved since ----
    for (const ObstacleSphere& o : obstacle_spheres_) {
      const auto r = static_cast<size_t>(o.robot);
      const double radius = o.sphere.sphere().radius;
      obstacles_->distance(dynamics::sphere_center(*robots_[r].robot->model, ws_[r], o.sphere),
                           radius + settings_.obstacle_margin + 1.0, obstacle_query_);
      const double d = obstacle_query_.distance - radius;
      if (d >= settings_.obstacle_margin - 1e-9) continue;
      const Eigen::Vector3d& c = obstacle_query_.closest;
      std::ostringstream s;
      s << "the start is within the obstacle margin: robot '"
        << robots_[static_cast<size_t>(o.robot)].robot->name << "' sphere " << o.sphere.index
        << " of group '" << o.sphere.group->name << "' is " << d
        << " m from the occupied space at (" << c.x() << ", " << c.y() << ", " << c.z() << ") of "
        << obstacles_->source() << " (obstacle_margin " << settings_.obstacle_margin
        << " m, the map's self_filter " << obstacles_->options().self_filter << " m)";
      return s.str();
    }
    // ---- end obstacles ----
    return "";
  }

 private:
  struct Target {
    int robot;
    const FrameTarget* target;
    int knot;  ///< where it is met: the end of its phase
    int row;   ///< first constraint row
    int size;  ///< 3 (position) or 7 (with orientation and branch)
  };
  /// Two spheres: of one robot (ra == rb, a self pair) or of two (ra < rb, inter-robot).
  struct Pair {
    int ra, rb;
    dynamics::SphereRef a, b;
  };
  /// A grasp's holder j against its first holder i, with the scratch of its evaluation.
  struct GraspLink {
    int ri, fi, rj, fj;
    GraspForm form;
    int rows;                            ///< 6 (rigid) or 4 (paper)
    int row;                             ///< first row within a knot's grasp rows
    dynamics::SE3 offset;                ///< TCP j in TCP i's frame at the start
    double distance;                     ///< |offset.p|, the paper's constant distance
    dynamics::SphereGroup tcp_i, tcp_j;  ///< zero-radius spheres at the TCPs: their distance
    Eigen::Matrix<double, 6, 1> value;
    Eigen::Matrix<double, 6, Eigen::Dynamic> J_i, J_j;  ///< J_i holds the sum on one robot
    Eigen::Matrix3Xd Jp_i, Jp_j, Jo_i, Jo_j;
    Eigen::VectorXd g_i, g_j;
    Eigen::MatrixXd H_ba;  ///< d^2 / dq_j dq_i, nv_j x nv_i
  };

  int link_row(int k, const GraspLink& l) const {
    return grasp_row0_ + (k - 1) * link_rows_ + l.row;
  }

  // Rows of link l with the kinematics of its knot in place: l.value, l.J_i and l.J_j.
  void evaluate_link(GraspLink& l) {
    const auto ri = static_cast<size_t>(l.ri), rj = static_cast<size_t>(l.rj);
    const auto& mi = *robots_[ri].robot->model;
    const auto& mj = *robots_[rj].robot->model;
    int row = 3;
    if (l.form == GraspForm::kRigid) {
      // TCP j at the point of TCP i's frame where the grasp put it: world rows.
      const dynamics::SE3 Ti = dynamics::frame_placement(mi, ws_[ri], l.fi);
      const dynamics::SE3 Tj = dynamics::frame_placement(mj, ws_[rj], l.fj);
      l.value.head<3>() = Tj.p - Ti.p - Ti.R * l.offset.p;
      dynamics::point_jacobian(mi, ws_[ri], l.fi, l.offset.p, l.Jp_i);
      dynamics::point_jacobian(mj, ws_[rj], l.fj, Eigen::Vector3d::Zero(), l.Jp_j);
      l.J_i.topRows<3>() = -l.Jp_i;
      l.J_j.topRows<3>() = l.Jp_j;
    } else {
      const dynamics::SphereRef a{&l.tcp_i, 0}, b{&l.tcp_j, 0};
      if (ri == rj) {
        l.value[0] = dynamics::sphere_distance(mi, ws_[ri], a, b, l.g_i) - l.distance;
        l.g_j.setZero();
      } else {
        l.value[0] =
            dynamics::sphere_distance(mi, ws_[ri], a, mj, ws_[rj], b, l.g_i, l.g_j) - l.distance;
      }
      l.J_i.row(0) = l.g_i.transpose();
      l.J_j.row(0) = l.g_j.transpose();
      row = 1;
    }
    const FramePair f{&mi, &ws_[ri], l.fi, &mj, &ws_[rj], l.fj};
    l.value.segment<3>(row) = relative_orientation_error(f, l.offset.R, l.Jo_i, l.Jo_j);
    l.J_i.middleRows<3>(row) = l.Jo_i;
    l.J_j.middleRows<3>(row) = l.Jo_j;
    if (ri == rj) l.J_i.topRows(l.rows) += l.J_j.topRows(l.rows);
  }

  // weights . (second derivatives of link l's rows) into the knot's blocks.
  void add_link_hessian(GraspLink& l, const Number* weights) {
    const auto ri = static_cast<size_t>(l.ri), rj = static_cast<size_t>(l.rj);
    const auto& mi = *robots_[ri].robot->model;
    const auto& mj = *robots_[rj].robot->model;
    Eigen::MatrixXd& H_ii = block_hessian_[ri];
    Eigen::MatrixXd& H_jj = block_hessian_[rj];
    l.H_ba.setZero();
    int row = 3;
    if (l.form == GraspForm::kRigid) {
      const Eigen::Vector3d w(weights[0], weights[1], weights[2]);
      dynamics::add_point_hessian(mi, ws_[ri], l.fi, l.offset.p, -w, H_ii);
      dynamics::add_point_hessian(mj, ws_[rj], l.fj, Eigen::Vector3d::Zero(), w, H_jj);
    } else {
      const dynamics::SphereRef a{&l.tcp_i, 0}, b{&l.tcp_j, 0};
      if (ri == rj)
        dynamics::add_sphere_distance_hessian(mi, ws_[ri], a, b, weights[0], H_ii);
      else
        dynamics::add_sphere_distance_hessian(mi, ws_[ri], a, mj, ws_[rj], b, weights[0], H_ii,
                                              H_jj, l.H_ba);
      row = 1;
    }
    const FramePair f{&mi, &ws_[ri], l.fi, &mj, &ws_[rj], l.fj};
    const Eigen::Vector3d w(weights[row], weights[row + 1], weights[row + 2]);
    add_relative_orientation_hessian(f, l.offset.R, w, H_ii, H_jj, l.H_ba);
    if (ri == rj)
      H_ii += l.H_ba + l.H_ba.transpose();
    else if (ri < rj)
      coupling(ri, rj) += l.H_ba;
    else
      coupling(rj, ri) += l.H_ba.transpose();
  }

  /// The first knot of phase p (p = P: the last knot) and phase p's intervals.
  int pk(int p) const { return phase_knot_[static_cast<size_t>(p)]; }
  int intervals(int p) const { return pk(p + 1) - pk(p); }
  /// The row keeping intervals i and i + 1 of phase p equal.
  int duration_row(int p, int i) const { return K_ * 2 * nt_ + pk(p) - p + i; }

  int q_index(int k, int r, int j) const {
    return k * block_ + offset_[static_cast<size_t>(r)] + j;
  }
  int u_index(int k, int j) const { return k * block_ + 2 * nt_ + j; }
  /// The duration of interval k: one variable per interval, the intervals of a phase kept equal
  /// by linking rows, rather than one per phase, so that every defect row touches only its own
  /// interval's variables and the KKT matrix stays banded for MUMPS.
  int h_index(int k) const { return (K_ + 1) * block_ + k; }
  /// Hermite-Simpson's control at the middle of interval k (all robots stacked).
  int um_index(int k, int j) const { return (K_ + 1) * block_ + K_ + k * nt_ + j; }
  const Eigen::VectorXd& phase_start(size_t r, int p) const {
    return p == 0 ? robots_[r].q0 : q_goal_[r][static_cast<size_t>(p - 1)];
  }

  // Knot k of a tracked robot: positions as tracked, velocities and accelerations by central
  // differences (h the interval), from and to rest at the ends.
  void set_tracked_knot(Number* x, size_t r, int k, double h) const {
    const Eigen::MatrixXd& Q = tracked_[r];
    for (Eigen::Index j = 0; j < Q.cols(); ++j) {
      const int iq = q_index(k, static_cast<int>(r), static_cast<int>(j));
      x[iq] = Q(k, j);
      if (k == 0 || k == K_) {
        const int inner = k == 0 ? 1 : K_ - 1;
        x[iq + nt_] = 0.0;
        x[iq + 2 * nt_] = 2.0 * (Q(inner, j) - Q(k, j)) / (h * h);
      } else {
        x[iq + nt_] = (Q(k + 1, j) - Q(k - 1, j)) / (2.0 * h);
        x[iq + 2 * nt_] = (Q(k + 1, j) - 2.0 * Q(k, j) + Q(k - 1, j)) / (h * h);
      }
    }
  }

  // The effort rate of interval k: w (|u_k|^2 + |u_k+1|^2) / 2, trapezoidal, or Simpson's
  // w (|u_k|^2 + 4 |u_m|^2 + |u_k+1|^2) / 6.
  double interval_effort(const Number* x, int k) const {
    const Eigen::Map<const Eigen::VectorXd> ua(x + u_index(k, 0), nt_),
        ub(x + u_index(k + 1, 0), nt_);
    if (!hs_) return 0.5 * settings_.effort_weight * (ua.squaredNorm() + ub.squaredNorm());
    const Eigen::Map<const Eigen::VectorXd> um(x + um_index(k, 0), nt_);
    return settings_.effort_weight *
           (ua.squaredNorm() + 4.0 * um.squaredNorm() + ub.squaredNorm()) / 6.0;
  }

  // Distance of a pair with the robots placed at the current knot, without its gradient.
  double separation(const Pair& p) const {
    const auto ra = static_cast<size_t>(p.ra), rb = static_cast<size_t>(p.rb);
    return dynamics::sphere_distance(*robots_[ra].robot->model, ws_[ra], p.a,
                                     *robots_[rb].robot->model, ws_[rb], p.b);
  }
  // Distance of a pair with the robots placed at the current knot; gradients into gradient_.
  double distance(const Pair& p) {
    const auto ra = static_cast<size_t>(p.ra), rb = static_cast<size_t>(p.rb);
    if (ra == rb)
      return dynamics::sphere_distance(*robots_[ra].robot->model, ws_[ra], p.a, p.b, gradient_[ra]);
    return dynamics::sphere_distance(*robots_[ra].robot->model, ws_[ra], p.a,
                                     *robots_[rb].robot->model, ws_[rb], p.b, gradient_[ra],
                                     gradient_[rb]);
  }
  // The coupling block d^2 / dq_rb dq_ra (ra < rb) of the per-knot collision Hessian.
  Eigen::MatrixXd& coupling(size_t ra, size_t rb) {
    size_t index = 0;
    for (size_t i = 0; i < ra; ++i) index += robots_.size() - 1 - i;
    return coupling_hessian_[index + (rb - ra - 1)];
  }

  static void emit_lower(const Eigen::MatrixXd& H, Number* values, Index& e) {
    for (Eigen::Index b = 0; b < H.rows(); ++b)
      for (Eigen::Index a = 0; a <= b; ++a) values[e++] = H(b, a);
  }

  // Forward kinematics of robot r at knot k; false on a non-finite iterate.
  bool set_robot_knot(const Number* x, size_t r, int k) {
    const Eigen::Map<const Eigen::VectorXd> q(x + q_index(k, static_cast<int>(r), 0),
                                              robots_[r].robot->model->nq());
    if (!q.allFinite()) return false;
    dynamics::forward_kinematics(*robots_[r].robot->model, ws_[r], q);
    return true;
  }
  bool set_knot(const Number* x, int k) {
    for (size_t r = 0; r < robots_.size(); ++r)
      if (!set_robot_knot(x, r, k)) return false;
    return true;
  }

  // Calls f(row, pair) for every active collision row, with the kinematics of its knot in place.
  template <typename F>
  bool for_each_collision_pair(const Number* x, F f) {
    int knot = -1;
    for (size_t i = 0; i < active_.size(); ++i) {
      if (is_obstacle(active_[i])) continue;  // for_each_obstacle_row
      if (active_[i].knot != knot) {
        knot = active_[i].knot;
        if (!set_knot(x, knot)) return false;
      }
      f(collision_row0_ + static_cast<int>(i), pairs_[static_cast<size_t>(active_[i].pair)]);
    }
    return true;
  }

  // ---- obstacles ----
  bool is_obstacle(const CollisionRow& row) const {
    return row.pair >= static_cast<int>(pairs_.size());
  }
  /// An obstacle row's sphere and box.
  struct ObstacleRow {
    const ObstacleSphere* sphere;
    const ObstacleBox* box;
  };
  ObstacleRow obstacle_row(const CollisionRow& row) const {
    const auto c = static_cast<size_t>(row.pair) - pairs_.size();
    const auto B = static_cast<size_t>(obstacle_boxes_);
    return {&obstacle_spheres_[c / B], &obstacles_->boxes()[c % B]};
  }

  // As for_each_collision_pair, for the obstacle rows: f(row, obstacle row).
  template <typename F>
  bool for_each_obstacle_row(const Number* x, F f) {
    int knot = -1;
    for (size_t i = 0; i < active_.size(); ++i) {
      if (!is_obstacle(active_[i])) continue;
      if (active_[i].knot != knot) {
        knot = active_[i].knot;
        if (!set_knot(x, knot)) return false;
      }
      f(collision_row0_ + static_cast<int>(i), obstacle_row(active_[i]));
    }
    return true;
  }

  // Signed distance between the row's sphere surface and its box with the robots placed at the
  // current knot; the gradient into gradient_[robot], the centre's query into obstacle_query_.
  double obstacle_distance(const ObstacleRow& o) {
    const auto r = static_cast<size_t>(o.sphere->robot);
    const auto& model = *robots_[r].robot->model;
    const dynamics::Sphere& sphere = o.sphere->sphere.sphere();
    box_signed_distance(*o.box, dynamics::sphere_center(model, ws_[r], o.sphere->sphere),
                        obstacle_query_);
    dynamics::point_jacobian(model, ws_[r], o.sphere->sphere.group->frame, sphere.center,
                             ws_[r].Jp_a);
    gradient_[r].noalias() = ws_[r].Jp_a.transpose() * obstacle_query_.gradient;
    return obstacle_query_.distance - sphere.radius;
  }

  // weight * d^2 / dq^2 of obstacle_distance(o) into its robot's block: J^T phi'' J + phi' . c''
  // for phi the distance of the centre c(q) (J its point Jacobian).
  void add_obstacle_hessian(const ObstacleRow& o, double weight) {
    obstacle_distance(o);  // the query and J in Jp_a
    const auto r = static_cast<size_t>(o.sphere->robot);
    dynamics::Workspace& ws = ws_[r];
    const Eigen::Matrix3d W = weight * obstacle_query_.hessian;
    ws.Jp_b.noalias() = W * ws.Jp_a;
    block_hessian_[r].noalias() += ws.Jp_a.transpose() * ws.Jp_b;
    dynamics::add_point_hessian(*robots_[r].robot->model, ws, o.sphere->sphere.group->frame,
                                o.sphere->sphere.sphere().center, weight * obstacle_query_.gradient,
                                block_hessian_[r]);
  }
  // ---- end obstacles ----

  // Pose errors of every target at its knot into errors_; false on a non-finite iterate.
  bool target_errors(const Number* x) {
    for (size_t t = 0; t < targets_.size(); ++t) {
      const auto r = static_cast<size_t>(targets_[t].robot);
      if (!set_robot_knot(x, r, targets_[t].knot)) return false;
      pose_error(*robots_[r].robot->model, ws_[r], targets_[t].target->frame,
                 targets_[t].target->pose, errors_[t]);
    }
    return true;
  }

  bool fd() const { return settings_.model == DynamicsModel::kForwardDynamics; }

  // Robot r's positions, velocities and controls at knot k.
  struct KnotState {
    Eigen::Map<const Eigen::VectorXd> q, qd, u;
    bool finite() const { return q.allFinite() && qd.allFinite() && u.allFinite(); }
  };
  KnotState knot_state(const Number* x, size_t r, int k) const {
    const int nv = robots_[r].robot->model->nv();
    const Number* q = x + q_index(k, static_cast<int>(r), 0);
    return {Eigen::Map<const Eigen::VectorXd>(q, nv),
            Eigen::Map<const Eigen::VectorXd>(q + nt_, nv),
            Eigen::Map<const Eigen::VectorXd>(q + 2 * nt_, nv)};
  }

  // FD: the accelerations of every robot at every knot into fd_qdd_; false on a non-finite
  // iterate.
  bool fd_accelerations(const Number* x) {
    for (int k = 0; k <= K_; ++k)
      for (size_t r = 0; r < robots_.size(); ++r) {
        const KnotState s = knot_state(x, r, k);
        if (!s.finite()) return false;
        fd_qdd_.segment(k * nt_ + offset_[r], s.q.size()) = dynamics::hybrid_dynamics(
            *robots_[r].robot->model, dynamics_ws_[r], split_[r], s.q, s.qd, s.u, payload_[r]);
      }
    return fd_qdd_.allFinite();
  }

  // FD: as fd_accelerations, and the accelerations' derivatives [d/dq, d/dqd, d/du] of every
  // robot at every knot into fd_jacobian_.
  bool fd_derivatives(const Number* x) {
    for (int k = 0; k <= K_; ++k)
      for (size_t r = 0; r < robots_.size(); ++r) {
        const KnotState s = knot_state(x, r, k);
        if (!s.finite()) return false;
        dynamics::Workspace& ws = dynamics_ws_[r];
        dynamics::hybrid_dynamics_derivatives(*robots_[r].robot->model, ws, split_[r], s.q, s.qd,
                                              s.u, payload_[r]);
        const Eigen::Index nv = s.q.size();
        fd_qdd_.segment(k * nt_ + offset_[r], nv) = ws.qdd;
        Eigen::MatrixXd& D = fd_jacobian_[static_cast<size_t>(k) * robots_.size() + r];
        D.leftCols(nv) = ws.dqdd_dq;
        D.middleCols(nv, nv) = ws.dqdd_dqd;
        D.rightCols(nv) = ws.dqdd_du;
      }
    return fd_qdd_.allFinite();
  }

  // FD velocity defects of interval k, qd_k+1 - qd_k - h_k / 2 (a(x_k, u_k) + a(x_k+1, u_k+1)),
  // from fd_qdd_.
  void fd_defects(const Number* x, int k, Number* g) const {
    const double h = x[h_index(k)];
    for (int j = 0; j < nt_; ++j) {
      const int a = k * block_ + nt_ + j, b = a + block_;
      g[k * 2 * nt_ + nt_ + j] =
          x[b] - x[a] - 0.5 * h * (fd_qdd_[k * nt_ + j] + fd_qdd_[(k + 1) * nt_ + j]);
    }
  }

  // The Jacobian of fd_defects(k) from fd_jacobian_, in fd_structure's order.
  void fd_defect_jacobian(const Number* x, int k, Number* values, Index& e) const {
    const double h = x[h_index(k)];
    for (size_t r = 0; r < robots_.size(); ++r) {
      const int nv = robots_[r].robot->model->nv();
      for (int i = 0; i < nv; ++i) {
        for (int knot : {k, k + 1}) {
          const Eigen::MatrixXd& D = fd_jacobian_[static_cast<size_t>(knot) * robots_.size() + r];
          const double sign = knot == k ? -1.0 : 1.0;
          for (int c = 0; c < 3 * nv; ++c)
            values[e++] = -0.5 * h * D(i, c) + (c == nv + i ? sign : 0.0);
        }
        const int j = offset_[r] + i;
        values[e++] = -0.5 * (fd_qdd_[k * nt_ + j] + fd_qdd_[(k + 1) * nt_ + j]);
      }
    }
  }

  // FD velocity defect rows of interval k: per robot and joint, the robot's q, qd, u at knot k,
  // then at knot k + 1, then h_k.
  void fd_structure(int k) {
    for (size_t r = 0; r < robots_.size(); ++r) {
      const int nv = robots_[r].robot->model->nv();
      for (int i = 0; i < nv; ++i) {
        const int row = k * 2 * nt_ + nt_ + offset_[r] + i;
        for (int knot : {k, k + 1})
          for (int part = 0; part < 3; ++part)
            for (int c = 0; c < nv; ++c) {
              jac_rows_.push_back(row);
              jac_cols_.push_back(q_index(knot, static_cast<int>(r), c) + part * nt_);
            }
        jac_rows_.push_back(row);
        jac_cols_.push_back(h_index(k));
      }
    }
  }

  // FD guess: the controls that give the guess's accelerations (held in the u slots).
  void fd_controls_from_accelerations(Number* x) {
    for (int k = 0; k <= K_; ++k)
      for (size_t r = 0; r < robots_.size(); ++r) {
        const KnotState s = knot_state(x, r, k);
        const Eigen::VectorXd& u = dynamics::hybrid_inverse_dynamics(
            *robots_[r].robot->model, dynamics_ws_[r], split_[r], s.q, s.qd, s.u, payload_[r]);
        std::copy(u.data(), u.data() + u.size(), x + q_index(k, static_cast<int>(r), 0) + 2 * nt_);
      }
  }

  void build_jacobian_structure() {
    auto add = [this](int row, int col) {
      jac_rows_.push_back(row);
      jac_cols_.push_back(col);
    };
    for (int k = 0; k < K_; ++k) {
      const int T = h_index(k);
      for (int j = 0; j < nt_; ++j) {
        const int a = k * block_ + j, b = a + block_;
        const int row = k * 2 * nt_ + j;
        for (int col : {a, b, a + nt_, b + nt_, T}) add(row, col);
        if (hs_)
          for (int col : {a + 2 * nt_, b + 2 * nt_}) add(row, col);
        if (fd()) continue;  // fd_structure below
        for (int col : {a + nt_, b + nt_, a + 2 * nt_, b + 2 * nt_, T}) add(row + nt_, col);
        if (hs_) add(row + nt_, um_index(k, j));
      }
      if (fd()) fd_structure(k);
    }
    for (int p = 0; p < P_; ++p)
      for (int i = 0; i + 1 < intervals(p); ++i) {
        const int k = pk(p) + i, row = duration_row(p, i);
        add(row, h_index(k));
        add(row, h_index(k + 1));
      }
    for (const auto& t : targets_)
      for (int row = 0; row < t.size; ++row)
        for (int j = 0; j < robots_[static_cast<size_t>(t.robot)].robot->model->nv(); ++j)
          add(t.row + row, q_index(t.knot, t.robot, j));
    for (int k = 1; k <= K_ && !links_.empty(); ++k)
      for (const GraspLink& l : links_)
        for (int row = 0; row < l.rows; ++row)
          for (int r : {l.ri, l.rj}) {
            for (int j = 0; j < robots_[static_cast<size_t>(r)].robot->model->nv(); ++j)
              add(link_row(k, l) + row, q_index(k, r, j));
            if (l.ri == l.rj) break;
          }
    for (size_t i = 0; i < active_.size(); ++i) {
      if (is_obstacle(active_[i])) continue;  // below
      const Pair& pair = pairs_[static_cast<size_t>(active_[i].pair)];
      for (int r : {pair.ra, pair.rb}) {
        for (int j = 0; j < robots_[static_cast<size_t>(r)].robot->model->nv(); ++j)
          add(collision_row0_ + static_cast<int>(i), q_index(active_[i].knot, r, j));
        if (pair.ra == pair.rb) break;
      }
    }
    for (size_t i = 0; i < active_.size(); ++i) {  // obstacles: one sphere's robot at the knot
      if (!is_obstacle(active_[i])) continue;
      const int r = obstacle_row(active_[i]).sphere->robot;
      for (int j = 0; j < robots_[static_cast<size_t>(r)].robot->model->nv(); ++j)
        add(collision_row0_ + static_cast<int>(i), q_index(active_[i].knot, r, j));
    }
  }

  // Lower triangle (row >= column), in eval_h's order; none for FD, whose Hessian Ipopt
  // approximates.
  void build_hessian_structure() {
    if (fd()) return;
    auto add = [this](int row, int col) {
      hess_rows_.push_back(std::max(row, col));
      hess_cols_.push_back(std::min(row, col));
    };
    auto add_block = [&](size_t r, int k) {
      for (int b = 0; b < robots_[r].robot->model->nv(); ++b)
        for (int a = 0; a <= b; ++a)
          add(q_index(k, static_cast<int>(r), b), q_index(k, static_cast<int>(r), a));
    };
    for (int k = 0; k < K_; ++k) {
      const int T = h_index(k);
      for (int j = 0; j < nt_; ++j) {
        const int qda = k * block_ + nt_ + j, qdb = qda + block_;
        add(T, qda);
        add(T, qdb);
        add(T, qda + nt_);
        add(T, qdb + nt_);
        if (hs_) {
          add(T, T);
          add(T, um_index(k, j));
        }
      }
    }
    if (settings_.cost == Cost::kTimeAndEffort)
      for (int k = 0; k < K_; ++k)
        for (int j = 0; j < nt_; ++j) {
          add(h_index(k), u_index(k, j));
          add(h_index(k), u_index(k + 1, j));
          add(u_index(k, j), u_index(k, j));
          add(u_index(k + 1, j), u_index(k + 1, j));
          if (hs_) {
            add(h_index(k), um_index(k, j));
            add(um_index(k, j), um_index(k, j));
          }
        }
    hessian_knots_.clear();
    for (const auto& t : targets_) hessian_knots_.push_back(t.knot);
    for (const auto& row : active_) hessian_knots_.push_back(row.knot);
    for (int k = 1; k <= K_ && !links_.empty(); ++k) hessian_knots_.push_back(k);
    std::sort(hessian_knots_.begin(), hessian_knots_.end());
    hessian_knots_.erase(std::unique(hessian_knots_.begin(), hessian_knots_.end()),
                         hessian_knots_.end());
    for (const int k : hessian_knots_) {
      for (size_t r = 0; r < robots_.size(); ++r) add_block(r, k);
      // Coupling blocks, column-major, in coupling()'s order; robot rb's variables come after
      // robot ra's within a knot, so they lie in the lower triangle.
      for (size_t ra = 0; ra < robots_.size(); ++ra)
        for (size_t rb = ra + 1; rb < robots_.size(); ++rb)
          for (int c = 0; c < robots_[ra].robot->model->nv(); ++c)
            for (int r = 0; r < robots_[rb].robot->model->nv(); ++r)
              add(q_index(k, static_cast<int>(rb), r), q_index(k, static_cast<int>(ra), c));
    }
  }

  const std::vector<OcpRobot>& robots_;
  const OcpSettings& settings_;
  const std::vector<std::vector<Eigen::VectorXd>> q_goal_;
  const std::vector<Eigen::MatrixXd> tracked_;
  const int P_, K_;
  std::vector<int> phase_knot_;      ///< the first knot of each phase, then K
  std::vector<int> interval_phase_;  ///< the phase of each interval
  int nt_ = 0, block_ = 0, n_ = 0, m_ = 0, pose_rows_ = 0;
  int defect_rows_ = 0;  ///< defects, then the rows linking the intervals of each phase
  bool hs_ = false;      ///< Hermite-Simpson (else trapezoidal)
  std::vector<int> offset_;
  std::vector<dynamics::Workspace> ws_;
  std::vector<dynamics::Workspace> dynamics_ws_;  ///< FD: per robot, for the hybrid dynamics
  std::vector<dynamics::HybridSplit> split_;      ///< per robot, its platform joints
  /// FD: per robot, the weight of the workpieces it holds (world-aligned forces at its TCPs).
  std::vector<std::vector<dynamics::FrameWrench>> payload_;
  Eigen::VectorXd fd_qdd_;  ///< FD: accelerations at every knot, (K + 1) nt, scratch
  /// FD: per knot and robot (index k R + r), [d qdd/dq, d qdd/dqd, d qdd/du], nv x 3 nv, scratch.
  std::vector<Eigen::MatrixXd> fd_jacobian_;
  std::vector<Target> targets_;
  std::vector<PoseError> errors_;
  std::vector<Index> jac_rows_, jac_cols_;
  std::vector<Index> hess_rows_, hess_cols_;
  std::vector<Pair> pairs_;           ///< candidate pairs
  std::vector<CollisionRow> active_;  ///< sorted by knot
  std::vector<GraspLink> links_;
  int grasp_row0_ = 0, link_rows_ = 0;  ///< link_rows_: grasp rows per knot
  int collision_row0_ = 0;
  std::vector<int> hessian_knots_;  ///< knots with dense Hessian blocks, ascending
  std::vector<Number> z_L_solution_, z_U_solution_, lambda_solution_;  ///< of the last solve
  std::vector<CollisionRow> solved_active_;  ///< the collision rows of the last solve
  /// Where a warm start begins (with x_start): bound multipliers, the multipliers of the rows
  /// before the collision rows, and collision rows with theirs.
  std::vector<Number> z_L_start_, z_U_start_, lambda_start_;
  std::vector<CollisionRow> warm_rows_;
  std::vector<Number> warm_row_lambda_;
  /// Re-solves: the controls at knot 0, fixed, and the price of the first phase's time.
  std::vector<Number> start_u_;
  double time_price_ = 0.0;
  /// The posture term (OcpSettings::posture_weight): per robot, the configuration its last knot
  /// is drawn to and each joint's weight; empty without.
  std::vector<Eigen::VectorXd> posture_, posture_weight_;
  double best_error_ = 0.0;  ///< the stall watch: the least optimality error so far, and when
  Index best_iteration_ = 0;
  std::vector<Eigen::MatrixXd> block_hessian_;     ///< per robot, scratch of eval_h
  std::vector<Eigen::MatrixXd> coupling_hessian_;  ///< per pair of robots, scratch of eval_h
  std::vector<Eigen::VectorXd> gradient_;          ///< per robot, scratch
  // ---- obstacles ----
  std::shared_ptr<const ObstacleMap> obstacles_;
  std::vector<ObstacleSphere> obstacle_spheres_;
  int obstacle_boxes_ = 0;                 ///< B, boxes of the map
  ObstacleDistance obstacle_query_;        ///< scratch
  std::vector<std::uint32_t> near_boxes_;  ///< scratch of the screening
  // ---- end obstacles ----
};

// Empty when the robot's start and targets make a problem; otherwise what is wrong, in words.
// `targets` are the robot's own and those its grasps derive.
std::string describe_start_problem(const OcpRobot& r, const std::vector<FrameTarget>& targets,
                                   int phases) {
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
  if (r.qd0.size() > 0 && r.qd0.size() != model.nv())
    return "robot '" + r.robot->name + "': start has " + std::to_string(r.qd0.size()) +
           " velocities, expected " + std::to_string(model.nv());
  for (int j = 0; j < r.qd0.size(); ++j) {
    const auto& joint = model.joint(j);
    if (!std::isfinite(r.qd0[j]) || std::abs(r.qd0[j]) > joint.velocity_limit) {
      std::ostringstream s;
      s << "robot '" << r.robot->name << "': start velocity of joint '" << joint.name
        << "' = " << r.qd0[j] << " is beyond its limit " << joint.velocity_limit;
      return s.str();
    }
  }
  for (int w = 0; w < phases; ++w) {
    bool has = false;
    for (const auto& t : targets) has |= t.waypoint == w;
    if (!has) return "robot '" + r.robot->name + "': no target at waypoint " + std::to_string(w);
  }
  return "";
}

// Empty when grasp g is well formed: holders are TCPs of the problem's robots, each holding one
// workpiece, the first holder's targets have orientations and the others have none.
std::string describe_grasp_problem(const OcpProblem& problem, size_t g,
                                   std::vector<std::pair<int, int>>& held) {
  const Grasp& grasp = problem.grasps[g];
  const std::string name = "grasp " + std::to_string(g);
  if (grasp.holders.size() < 2) return name + ": needs at least two holders";
  if (!std::isfinite(grasp.mass) || grasp.mass < 0.0) return name + ": mass must be >= 0";
  if (!grasp.offsets.empty() && grasp.offsets.size() + 1 != grasp.holders.size())
    return name + ": " + std::to_string(grasp.offsets.size()) + " offsets for " +
           std::to_string(grasp.holders.size()) + " holders";
  for (size_t h = 0; h < grasp.holders.size(); ++h) {
    const GraspHolder& holder = grasp.holders[h];
    if (holder.robot < 0 || holder.robot >= static_cast<int>(problem.robots.size()))
      return name + ": holder " + std::to_string(h) + " names robot " +
             std::to_string(holder.robot) + " of " + std::to_string(problem.robots.size());
    const auto& robot = *problem.robots[static_cast<size_t>(holder.robot)].robot;
    if (holder.frame < 0 || holder.frame >= static_cast<int>(robot.model->frames().size()))
      return name + ": holder " + std::to_string(h) + " has no valid frame";
    const std::pair<int, int> key{holder.robot, holder.frame};
    if (std::find(held.begin(), held.end(), key) != held.end())
      return name + ": robot '" + robot.name + "' frame '" + robot.model->frame(holder.frame).name +
             "' already holds a workpiece";
    held.push_back(key);
    for (const auto& t : problem.robots[static_cast<size_t>(holder.robot)].targets) {
      if (t.frame != holder.frame) continue;
      if (h > 0)
        return name + ": robot '" + robot.name + "' frame '" +
               robot.model->frame(holder.frame).name +
               "' has targets of its own; only the first holder's are given, the grasp places "
               "the others";
      if (!t.orientation)
        return name +
               ": the first holder's targets need an orientation, which places the other "
               "holders";
    }
  }
  return "";
}

}  // namespace

dynamics::SE3 grasp_offset(const OcpProblem& problem, const Grasp& grasp, size_t holder) {
  if (holder == 0 || holder >= grasp.holders.size()) throw Error("grasp holder index out of range");
  if (!grasp.offsets.empty()) {
    if (grasp.offsets.size() + 1 != grasp.holders.size())
      throw Error("grasp offsets do not match its holders");
    return grasp.offsets[holder - 1];
  }
  auto start_pose = [&](const GraspHolder& h) {
    if (h.robot < 0 || h.robot >= static_cast<int>(problem.robots.size()))
      throw Error("grasp holder names robot " + std::to_string(h.robot) + " of " +
                  std::to_string(problem.robots.size()));
    const OcpRobot& r = problem.robots[static_cast<size_t>(h.robot)];
    dynamics::Workspace ws(*r.robot->model);
    dynamics::forward_kinematics(*r.robot->model, ws, r.q0);
    return dynamics::frame_placement(*r.robot->model, ws, h.frame);
  };
  const dynamics::SE3 Ti = start_pose(grasp.holders.front());
  const dynamics::SE3 Tj = start_pose(grasp.holders[holder]);
  dynamics::SE3 offset;
  offset.R = Ti.R.transpose() * Tj.R;
  offset.p = Ti.R.transpose() * (Tj.p - Ti.p);
  return offset;
}

std::vector<std::vector<FrameTarget>> inverse_kinematics_targets(const OcpProblem& problem) {
  const auto& robots = problem.robots;
  std::vector<std::vector<FrameTarget>> targets(robots.size());
  for (size_t i = 0; i < robots.size(); ++i) targets[i] = robots[i].targets;
  for (const Grasp& grasp : problem.grasps) {
    const GraspHolder& first = grasp.holders.front();
    for (size_t h = 1; h < grasp.holders.size(); ++h) {
      const dynamics::SE3 offset = grasp_offset(problem, grasp, h);
      for (const auto& t : robots[static_cast<size_t>(first.robot)].targets) {
        if (t.frame != first.frame) continue;
        FrameTarget derived = t;
        derived.frame = grasp.holders[h].frame;
        derived.pose.p = t.pose.p + t.pose.R * offset.p;
        derived.pose.R = t.pose.R * offset.R;
        targets[static_cast<size_t>(grasp.holders[h].robot)].push_back(derived);
      }
    }
  }
  return targets;
}

namespace {

// m, rad: how far from its targets the guess's inverse kinematics may end.
constexpr double kGuessPositionError = 1e-4;
constexpr double kGuessOrientationError = 1e-3;

// With grasps, a joint-space blend would tear the workpiece apart: the holding robots follow
// instead each first holder's TCP along a smooth pose blend (positions on a line, rotations on
// the geodesic, both timed by 3 s^2 - 2 s^3), the other holders where the grasp puts them, by
// inverse kinematics at every knot from the previous knot. Robots that hold nothing: empty.
std::vector<Eigen::MatrixXd> track_grasps(const OcpProblem& problem, int intervals, int phases) {
  const auto& robots = problem.robots;
  std::vector<Eigen::MatrixXd> tracked(robots.size());
  if (problem.grasps.empty()) return tracked;
  struct Follower {
    GraspHolder holder;
    GraspHolder first;
    dynamics::SE3 offset;
  };
  std::vector<Follower> followers;
  std::vector<bool> holds(robots.size(), false);
  for (const Grasp& g : problem.grasps) {
    for (size_t h = 0; h < g.holders.size(); ++h) {
      holds[static_cast<size_t>(g.holders[h].robot)] = true;
      if (h > 0)
        followers.push_back({g.holders[h], g.holders.front(), grasp_offset(problem, g, h)});
    }
  }
  std::vector<dynamics::Workspace> ws;
  for (const auto& r : robots) ws.emplace_back(*r.robot->model);
  const int K = intervals * phases;
  for (size_t r = 0; r < robots.size(); ++r)
    if (holds[r]) {
      tracked[r].resize(K + 1, robots[r].robot->model->nv());
      tracked[r].row(0) = robots[r].q0.transpose();
    }
  std::vector<IkOptions> local;
  for (const auto& r : robots) {
    local.push_back(guess_ik_options(*r.robot));
    local.back().restarts = 0;  // stay on the branch of the previous knot
  }
  for (int p = 0; p < phases; ++p) {
    // Every own target of a holding robot, from its pose at the phase start.
    std::vector<std::pair<size_t, FrameTarget>> from, to;
    for (size_t r = 0; r < robots.size(); ++r) {
      if (!holds[r]) continue;
      const auto& model = *robots[r].robot->model;
      dynamics::forward_kinematics(model, ws[r], tracked[r].row(p * intervals).transpose());
      for (const auto& t : robots[r].targets)
        if (t.waypoint == p) {
          FrameTarget start = t;
          start.pose = dynamics::frame_placement(model, ws[r], t.frame);
          from.push_back({r, start});
          to.push_back({r, t});
        }
    }
    for (int k = p * intervals + 1; k <= (p + 1) * intervals; ++k) {
      const double u = static_cast<double>(k - p * intervals) / intervals;
      const double s = 3 * u * u - 2 * u * u * u;
      std::vector<std::vector<FrameTarget>> at(robots.size());
      for (size_t i = 0; i < from.size(); ++i) {
        FrameTarget t = to[i].second;
        const dynamics::SE3& a = from[i].second.pose;
        t.pose.p = a.p + s * (t.pose.p - a.p);
        const Eigen::AngleAxisd turn(a.R.transpose() * to[i].second.pose.R);
        t.pose.R = a.R * Eigen::AngleAxisd(s * turn.angle(), turn.axis()).toRotationMatrix();
        at[from[i].first].push_back(t);
      }
      for (const Follower& f : followers)
        for (const auto& t : at[static_cast<size_t>(f.first.robot)])
          if (t.frame == f.first.frame) {
            FrameTarget derived = t;
            derived.frame = f.holder.frame;
            derived.pose.p = t.pose.p + t.pose.R * f.offset.p;
            derived.pose.R = t.pose.R * f.offset.R;
            at[static_cast<size_t>(f.holder.robot)].push_back(derived);
          }
      for (size_t r = 0; r < robots.size(); ++r) {
        if (!holds[r]) continue;
        const Eigen::VectorXd seed = tracked[r].row(k - 1).transpose();
        tracked[r].row(k) =
            (at[r].empty() ? seed
                           : solve_ik(*robots[r].robot->model, ws[r], at[r], seed, local[r]).q)
                .transpose();
      }
    }
  }
  return tracked;
}

// The NLP of a problem with its guess, or null with `failed` saying why (checks, then inverse
// kinematics of every waypoint).
Ipopt::SmartPtr<IntTrapezoidalNlp> prepare_nlp(const OcpProblem& problem,
                                               const OcpSettings& settings,
                                               std::vector<Number>& guess, OcpSolution& failed) {
  const auto& robots = problem.robots;
  failed.status = OcpStatus::kInvalidStart;
  if (robots.empty() || settings.intervals < 2) {
    failed.message = robots.empty() ? "no robot" : "intervals must be >= 2";
    return nullptr;
  }
  failed.message = internal::describe_transcription_problem(problem, settings);
  if (!failed.message.empty()) return nullptr;
  if (problem.obstacles && settings.transcription == Transcription::kMultipleShooting) {
    failed.message = "multiple shooting does not check obstacle maps: use collocation";
    return nullptr;
  }
  int phases = 0;
  for (const auto& r : robots)
    for (const auto& t : r.targets) {
      if (t.waypoint < 0) {
        failed.message = "robot '" + r.robot->name + "': negative waypoint index";
        return nullptr;
      }
      phases = std::max(phases, t.waypoint + 1);
    }
  if (phases == 0) {
    failed.message = "no target";
    return nullptr;
  }
  std::vector<std::pair<int, int>> held;
  for (size_t g = 0; g < problem.grasps.size(); ++g) {
    failed.message = describe_grasp_problem(problem, g, held);
    if (!failed.message.empty()) return nullptr;
  }
  const std::vector<std::vector<FrameTarget>> ik_targets = inverse_kinematics_targets(problem);
  std::vector<std::vector<Eigen::VectorXd>> q_goal(robots.size());
  for (size_t i = 0; i < robots.size(); ++i) {
    const auto& r = robots[i];
    const std::string start_problem = describe_start_problem(r, ik_targets[i], phases);
    if (!start_problem.empty()) {
      failed.message = start_problem;
      return nullptr;
    }
    // Each waypoint's configuration from the previous one, so the guess moves the least.
    dynamics::Workspace ws(*r.robot->model);
    Eigen::VectorXd seed = r.guess_seed.size() == r.q0.size() ? r.guess_seed : r.q0;
    for (int w = 0; w < phases; ++w) {
      std::vector<FrameTarget> at_w;
      for (const auto& t : ik_targets[i])
        if (t.waypoint == w) at_w.push_back(t);
      std::vector<dynamics::Sphere> world;
      if (settings.inter_robot_collision)
        for (size_t before = 0; before < i; ++before)
          add_world_spheres(*robots[before].robot, q_goal[before][static_cast<size_t>(w)], world);
      const IkResult ik =
          guess_ik(*r.robot, settings, problem.obstacles.get(), ws, at_w, seed, std::move(world));
      // A guess need not be exact (the OCP's terminal constraints are): inverse kinematics
      // that ends 2 um short of its 1 um tolerance is no reason to call a goal unreachable.
      if (!ik.converged && (ik.position_error > kGuessPositionError ||
                            ik.orientation_error > kGuessOrientationError)) {
        std::ostringstream s;
        s << "robot '" << r.robot->name << "': waypoint " << w
          << " is out of reach (closest pose found is " << ik.position_error << " m and "
          << ik.orientation_error << " rad away)";
        failed.status = OcpStatus::kUnreachable;
        failed.message = s.str();
        return nullptr;
      }
      q_goal[i].push_back(ik.q);
      seed = ik.q;
    }
  }

  Ipopt::SmartPtr<IntTrapezoidalNlp> nlp = new IntTrapezoidalNlp(
      problem, settings, q_goal, track_grasps(problem, settings.intervals, phases),
      std::vector<int>(static_cast<size_t>(phases), settings.intervals));
  guess = nlp->guess();
  failed.message = nlp->start_collision(guess.data());
  if (!failed.message.empty()) return nullptr;
  return nlp;
}

}  // namespace

Ipopt::SmartPtr<Ipopt::TNLP> make_ocp_nlp(const OcpProblem& problem, const OcpSettings& settings,
                                          std::vector<double>& guess, std::string& error,
                                          double screening) {
  OcpSolution failed;
  Ipopt::SmartPtr<IntTrapezoidalNlp> nlp = prepare_nlp(problem, settings, guess, failed);
  error = failed.message;
  if (!Ipopt::IsValid(nlp)) return nullptr;
  if (settings.transcription == Transcription::kMultipleShooting)
    return internal::make_shooting_nlp(problem, settings, nlp->trajectory(guess.data()), guess);
  nlp->set_active(nlp->close_pairs(guess.data(), screening));
  return nlp;
}

namespace {

using Row = IntTrapezoidalNlp::CollisionRow;

std::chrono::steady_clock::time_point deadline_after(std::chrono::steady_clock::time_point start,
                                                     double budget) {
  if (budget <= 0.0) return std::chrono::steady_clock::time_point::max();
  return start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                     std::chrono::duration<double>(budget));
}

bool succeeded(Ipopt::ApplicationReturnStatus status) {
  return status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
}

// A start at a previous solution with its multipliers (warm), or at the guess: Ipopt's pushes
// away from the bounds and a large barrier parameter would throw a warm start away.
void set_start_options(Ipopt::IpoptApplication& app, const OcpSettings& settings, bool warm,
                       int max_iterations, double warm_mu) {
  app.Options()->SetStringValue("warm_start_init_point", warm ? "yes" : "no");
  app.Options()->SetNumericValue("warm_start_bound_push", 1e-9);
  app.Options()->SetNumericValue("warm_start_slack_bound_push", 1e-9);
  app.Options()->SetNumericValue("warm_start_mult_bound_push", 1e-9);
  app.Options()->SetNumericValue("mu_init", warm ? warm_mu : settings.barrier_init);
  app.Options()->SetIntegerValue("max_iter", max_iterations);
}

// Tandem's LDL^T with the exact Hessian, MUMPS with the quasi-Newton one (FD, multiple
// shooting: shooting_nlp.cpp), unless told.
bool uses_ldlt(const OcpSettings& settings) {
  const bool exact = settings.exact_hessian && settings.model != DynamicsModel::kForwardDynamics;
  const bool quasi_newton = !exact || settings.transcription == Transcription::kMultipleShooting;
  return settings.linear_solver == LinearSolver::kLdlt ||
         (settings.linear_solver == LinearSolver::kAuto && !quasi_newton);
}

Ipopt::SmartPtr<Ipopt::IpoptApplication> make_application(const OcpSettings& settings) {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetIntegerValue("print_level", settings.print_level);
  app->Options()->SetNumericValue("tol", settings.tolerance);
  app->Options()->SetIntegerValue("mumps_pivot_order", settings.mumps_pivot_order);
  // Iterative refinement only when a solve's residual asks for it (Ipopt's default is at least
  // one step, i.e. an extra back-solve every time): robot A's Table I targets took 20 % less
  // CPU with the same iterations and t_opt, and so did the other scenarios.
  app->Options()->SetIntegerValue("min_refinement_steps", 0);
  // FD has no exact Hessian (second derivatives of the dynamics): always limited-memory.
  const bool exact = settings.exact_hessian && settings.model != DynamicsModel::kForwardDynamics;
  app->Options()->SetStringValue("hessian_approximation", exact ? "exact" : "limited-memory");
  // Multiple shooting's limited-memory Hessian can stall on a plateau just above tol: Table I's
  // SA+INT+J1 target 5 sat at dual infeasibility 3.8e-6 (tol 1e-6) with the objective moving by
  // 1e-8 per 200 iterations until max_iter 3000. Ten times tol, held for Ipopt's 15 acceptable
  // iterations, ends it there (55 iterations, the same t_opt); the other nine are unchanged.
  if (settings.transcription == Transcription::kMultipleShooting)
    app->Options()->SetNumericValue("acceptable_tol", 10.0 * settings.tolerance);
  const bool ldlt = uses_ldlt(settings);
  app->Options()->SetStringValue("linear_solver", ldlt ? kkt::ipopt_linear_solver() : "mumps");
  // With Tandem's factorization, the constraint rows regularized (-delta_c) in every iteration,
  // not only once a singular matrix is found: the cooperative grasps' constraint Jacobian is of
  // lower rank (redundant rows), which static pivoting leaves to perturbed pivots of the wrong
  // sign and Ipopt then to Hessian regularization, iteration after iteration (the panel: 91
  // iterations, 1.6 s; with this, 24-25 iterations, 0.25-0.4 s; robot A's the same).
  app->Options()->SetStringValue("perturb_always_cd", ldlt ? "yes" : "no");
  // By default MUMPS's analysis permutes the KKT matrix by a maximum-weight matching (MC64); on
  // these (INT, exact Hessian) it cost time and bought nothing. Without it (tandem bench table1,
  // casadi/compare.py): the cooperative panel's cold solve 732 -> 513 ms and its analysis
  // 20 -> 3 ms, the same iterations; robot A's rows alike (+-5 %). The FD rows were mixed.
  if (exact) app->Options()->SetIntegerValue("mumps_permuting_scaling", 0);
  if (app->Initialize() != Ipopt::Solve_Succeeded) throw Error("Ipopt could not be initialised");
  return app;
}

// MUMPS (Debian's sequential build) keeps global state: two factorizations at once, on two
// threads' solvers, ended the process in DMUMPS_LOAD_INIT. Every Ipopt run that may factorize
// with it holds this.
std::mutex& mumps_mutex() {
  static std::mutex m;
  return m;
}

}  // namespace

struct OcpSolver::Impl {
  OcpSettings settings;
  OcpProblem problem;  ///< the NLP refers to it
  Ipopt::SmartPtr<IntTrapezoidalNlp> nlp;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  /// With Tandem's LDL^T: MUMPS, made at the first stall, to go on from where it stalled.
  Ipopt::SmartPtr<Ipopt::IpoptApplication> fallback;
  bool ldlt = false;    ///< app factorizes with Tandem's LDL^T
  bool solved = false;  ///< the last solve succeeded
  bool seen = false;    ///< Ipopt has solved the NLP object with its current rows
  // The accepted solve: where re-solves start, its problem and IK configurations, and how many
  // of its phases the current NLP has dropped.
  std::unique_ptr<const IntTrapezoidalNlp::Snapshot> accepted;
  OcpProblem accepted_problem;
  std::vector<std::vector<Eigen::VectorXd>> accepted_q_goal;
  int dropped = 0;
  int stalls = 0;                           ///< of the last solve, each continued by MUMPS
  const std::atomic<bool>* stop = nullptr;  ///< set_stop

  // One Ipopt run of the NLP as it is; a stall of Tandem's LDL^T goes on with MUMPS from the
  // iterate it stalled at, with its multipliers.
  Ipopt::ApplicationReturnStatus optimize(bool reuse, int max_iterations, int& iterations) {
    nlp->stall_window = ldlt ? settings.stall_window : 0;
    nlp->stalled = false;
    Ipopt::ApplicationReturnStatus status;
    {
      std::unique_lock<std::mutex> lock(mumps_mutex(), std::defer_lock);
      if (!ldlt) lock.lock();
      status = reuse ? app->ReOptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(nlp))
                     : app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(nlp));
    }
    iterations += Ipopt::IsValid(app->Statistics()) ? app->Statistics()->IterationCount() : 0;
    if (status != Ipopt::User_Requested_Stop || !nlp->stalled) return status;
    ++stalls;
    if (!Ipopt::IsValid(fallback)) {
      OcpSettings mumps = settings;
      mumps.linear_solver = LinearSolver::kMumps;
      fallback = make_application(mumps);
    }
    nlp->start_from_last_solve();
    nlp->stall_window = 0;
    set_start_options(*fallback, settings, true, max_iterations, settings.warm_barrier_init);
    {
      const std::lock_guard<std::mutex> lock(mumps_mutex());
      status = fallback->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(nlp));
    }
    iterations +=
        Ipopt::IsValid(fallback->Statistics()) ? fallback->Statistics()->IterationCount() : 0;
    // The next screening round or re-solve starts on app again, which has not seen these rows.
    seen = false;
    return status;
  }

  // Collision screening: solves with the rows `active` (the NLP's already), then adds every pair
  // the solution brings close and solves again from there, until no pair is missing. `reuse`:
  // Ipopt has seen the NLP with these rows, so it re-solves the same object without rebuilding
  // its structures.
  Ipopt::ApplicationReturnStatus solve_screened(std::vector<Row>& active, bool reuse,
                                                int max_iterations, int& iterations, int& rounds) {
    Ipopt::ApplicationReturnStatus status = Ipopt::Internal_Error;
    iterations = 0;
    for (rounds = 0;; ++rounds) {
      if (rounds > 0) nlp->set_active(active);
      status = optimize(rounds == 0 && reuse, max_iterations, iterations);
      if (!succeeded(status) || rounds >= settings.max_screening_rounds) break;
      std::vector<Row> close = nlp->close_pairs(
          nlp->x_solution.data(), settings.collision_margin + 0.5 * settings.screening_distance);
      std::vector<Row> missing;
      std::set_difference(close.begin(), close.end(), active.begin(), active.end(),
                          std::back_inserter(missing));
      if (missing.empty()) break;
      // Pairs the solution passes through (robot A's wrist 0.16 m into its shoulder: from the
      // solution with its multipliers and a barrier of 1e-6, 470 iterations of restoration)
      // are solved for from the solution afresh, at the cold barrier; pairs it only came near,
      // warm.
      const bool through = nlp->least_clearance(missing, nlp->x_solution.data()) < -1e-3;
      std::vector<Row> merged;
      std::set_union(active.begin(), active.end(), missing.begin(), missing.end(),
                     std::back_inserter(merged));
      active = std::move(merged);
      nlp->start_from_last_solve();
      set_start_options(*app, settings, !through, max_iterations, settings.warm_barrier_init);
    }
    return status;
  }

  // A solved cold solve verified between its knots; where the grid is too coarse for the motion
  // (an interval longer than max_interval, or a violation between knots), solved again on a
  // finer one from the solution, until it verifies or max_refinements are spent. A solution
  // that does not verify is not solved.
  void verify_and_refine(OcpSolution& solution, std::chrono::steady_clock::time_point start) {
    double last_excess = std::numeric_limits<double>::infinity();
    for (int round = 0;; ++round) {
      const Verification v = verify(problem, solution, 10, fd());
      const std::string failure = verification_failure(problem, settings, v, settings.acceptance);
      const std::vector<int> intervals = nlp->phase_intervals();
      std::vector<int> wanted = intervals;
      // Refined where it helps: velocities that ring between knots do not shrink with the
      // intervals, so a refinement that did not cut the rate excess by a quarter is the last.
      // Not FD: its torque-driven joints ring at any grid (robot A's wrist at J1: 25 % beyond its
      // velocity limit on 160 intervals) and its quasi-Newton solves grow with the grid (the
      // panel on 40 intervals: 500 iterations, 49 s); nor Hermite-Simpson, whose midpoint
      // controls are not carried to a finer grid.
      const bool ringing =
          v.max_rate_excess > settings.acceptance.rate && v.max_rate_excess > 0.75 * last_excess;
      last_excess = v.max_rate_excess;
      for (size_t p = 0; p < wanted.size() && !ringing && !hs() && !fd(); ++p) {
        const double duration = solution.phase_durations[static_cast<Eigen::Index>(p)];
        if (settings.max_interval > 0.0)
          wanted[p] = std::max(
              wanted[p], static_cast<int>(std::ceil(duration / settings.max_interval - 1e-9)));
        if (!failure.empty()) wanted[p] = std::max(wanted[p], 2 * intervals[p]);
        wanted[p] = std::min(wanted[p], std::max(intervals[p], settings.max_phase_intervals));
      }
      if (wanted == intervals || round >= settings.max_refinements) {
        if (!failure.empty()) reject(solution, failure);
        return;
      }
      const IntTrapezoidalNlp::Snapshot coarse = nlp->snapshot();
      Ipopt::SmartPtr<IntTrapezoidalNlp> coarse_nlp = nlp;
      nlp = new IntTrapezoidalNlp(problem, settings, coarse_nlp->q_goal(),
                                  std::vector<Eigen::MatrixXd>(problem.robots.size()), wanted);
      nlp->deadline = coarse_nlp->deadline;
      nlp->stop = stop;
      std::vector<Row> active = nlp->shift_from(coarse, 0.0, 0, /*refine=*/true);
      std::vector<Row> close = nlp->close_pairs(nlp->x_start.data(), settings.screening_distance);
      std::vector<Row> merged;
      std::set_union(active.begin(), active.end(), close.begin(), close.end(),
                     std::back_inserter(merged));
      nlp->set_active(merged);
      set_start_options(*app, settings, true, settings.max_iterations, settings.warm_barrier_init);
      int iterations = 0, rounds = 0;
      const Ipopt::ApplicationReturnStatus status =
          solve_screened(merged, false, settings.max_iterations, iterations, rounds);
      OcpSolution fine = finish(status, start, solution.iterations + iterations, rounds);
      if (fine.status != OcpStatus::kSolved) {
        // The coarse solution stays, solved if it verified.
        nlp = coarse_nlp;
        seen = false;
        solved = failure.empty();
        if (!solved) reject(solution, failure + "; on a finer grid: " + fine.message);
        return;
      }
      fine.setup_time = solution.setup_time;
      fine.guess = solution.guess;
      fine.refinements = round + 1;
      solution = std::move(fine);
    }
  }

  void reject(OcpSolution& solution, const std::string& why) {
    solved = false;
    solution.status = OcpStatus::kNotVerified;
    solution.message = why;
  }

  bool fd() const { return settings.model == DynamicsModel::kForwardDynamics; }
  bool hs() const { return settings.transcription == Transcription::kHermiteSimpson; }

  OcpSolution finish(Ipopt::ApplicationReturnStatus status,
                     std::chrono::steady_clock::time_point start, int iterations, int rounds) {
    OcpSolution solution = nlp->solution;
    solution.solve_time =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    solution.ipopt_status = static_cast<int>(status);
    solution.iterations = iterations;
    solution.collision_rows = static_cast<int>(nlp->active().size());
    solution.obstacle_rows = nlp->obstacle_rows(nlp->active());
    solution.screening_rounds = rounds + 1;
    solution.stalls = stalls;
    solved = succeeded(status);
    seen = true;
    solution.status = solved ? OcpStatus::kSolved : OcpStatus::kSolverFailed;
    if (status == Ipopt::User_Requested_Stop)
      solution.message = stop && stop->load() ? "stopped (the planner is stopping)"
                                              : "out of time (Ipopt stopped at the deadline)";
    else if (!solved)
      solution.message = "Ipopt returned status " + std::to_string(static_cast<int>(status));
    return solution;
  }
};

OcpSolver::OcpSolver(const OcpSettings& settings) : impl_(std::make_unique<Impl>()) {
  impl_->settings = settings;
  impl_->app = make_application(settings);
  impl_->ldlt = uses_ldlt(settings);
}

// Ipopt frees its MUMPS instances with the application, which touches MUMPS's global state.
OcpSolver::~OcpSolver() {
  const std::lock_guard<std::mutex> lock(mumps_mutex());
  impl_.reset();
}

void OcpSolver::set_stop(const std::atomic<bool>* stop) {
  impl_->stop = stop;
}

OcpSolution OcpSolver::solve(const OcpProblem& problem, double time_budget) {
  Impl& s = *impl_;
  s.accepted.reset();
  s.solved = s.seen = false;
  s.nlp = nullptr;
  s.problem = problem;
  OcpSolution failed;
  std::vector<Number> guess;
  const auto setup = std::chrono::steady_clock::now();
  s.nlp = prepare_nlp(s.problem, s.settings, guess, failed);
  if (!Ipopt::IsValid(s.nlp)) return failed;
  for (Grasp& g : s.problem.grasps)
    if (g.offsets.empty())
      for (size_t h = 1; h < g.holders.size(); ++h)
        g.offsets.push_back(grasp_offset(s.problem, g, h));
  set_start_options(*s.app, s.settings, false, s.settings.max_iterations, 0.0);
  const double setup_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - setup).count();
  // The budget covers the setup too: a goal of many waypoints spends it on inverse kinematics.
  if (time_budget > 0.0 && setup_time >= time_budget) {
    failed.status = OcpStatus::kSolverFailed;
    failed.message = "out of time: the setup (inverse kinematics, the NLP) took " +
                     std::to_string(setup_time) + " s of the " + std::to_string(time_budget) +
                     " s budget";
    failed.setup_time = setup_time;
    return failed;
  }
  // The collocation NLP above gave the checks, the inverse kinematics and the guess.
  if (s.settings.transcription == Transcription::kMultipleShooting) {
    std::unique_lock<std::mutex> lock(mumps_mutex(), std::defer_lock);
    if (!s.ldlt) lock.lock();
    OcpSolution solution =
        internal::solve_shooting(s.problem, s.settings, s.nlp->trajectory(guess.data()), *s.app);
    solution.setup_time = setup_time;
    return solution;
  }
  const auto start = std::chrono::steady_clock::now();
  std::vector<Row> active = s.nlp->close_pairs(guess.data(), s.settings.screening_distance);
  s.nlp->set_active(active);
  int iterations = 0, rounds = 0;
  s.nlp->deadline = deadline_after(setup, time_budget);
  s.nlp->stop = s.stop;
  s.stalls = 0;
  const Ipopt::ApplicationReturnStatus status =
      s.solve_screened(active, false, s.settings.max_iterations, iterations, rounds);
  OcpSolution solution = s.finish(status, start, iterations, rounds);
  solution.setup_time = setup_time;
  solution.guess = std::make_shared<const OcpSolution>(s.nlp->trajectory(guess.data()));
  if (solution.status == OcpStatus::kSolved) s.verify_and_refine(solution, start);
  // A failure is said as unreachable when no collision-free configuration at the targets is
  // found at all: no solver could do better.
  if (solution.status == OcpStatus::kSolverFailed) {
    const std::string why = unreachable_reason(s.problem, s.settings);
    if (!why.empty()) {
      solution.status = OcpStatus::kUnreachable;
      solution.message = why + " (" + solution.message + ")";
    }
  }
  // From the first Ipopt run to here: refinement, verification and the reachability check too.
  solution.solve_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return solution;
}

void OcpSolver::accept() {
  Impl& s = *impl_;
  if (!s.solved || s.settings.transcription != Transcription::kTrapezoidal)
    throw Error("OcpSolver::accept: no solved trapezoidal-collocation solution to accept");
  s.accepted = std::make_unique<const IntTrapezoidalNlp::Snapshot>(s.nlp->snapshot());
  s.accepted_problem = s.problem;
  s.accepted_q_goal = s.nlp->q_goal();
  s.dropped = 0;
}

bool OcpSolver::has_accepted() const {
  return impl_->accepted != nullptr;
}

const OcpProblem& OcpSolver::problem() const {
  return impl_->problem;
}

OcpSolution OcpSolver::resolve(const std::vector<Eigen::VectorXd>& q0,
                               const std::vector<Eigen::VectorXd>& qd0, double elapsed,
                               double time_budget) {
  Impl& s = *impl_;
  OcpSolution failed;
  failed.status = OcpStatus::kInvalidStart;
  if (!s.accepted) {
    failed.message = "no accepted solution to start from";
    return failed;
  }
  const size_t R = s.accepted_problem.robots.size();
  if (q0.size() != R || qd0.size() != R) {
    failed.message =
        "starts for " + std::to_string(q0.size()) + " robots, the problem has " + std::to_string(R);
    return failed;
  }
  // The phases done by `elapsed`, and what remains of the first one left.
  const Eigen::VectorXd& durations = s.accepted->trajectory.phase_durations;
  int dropped = 0;
  double phase_end = durations[0];
  while (dropped + 1 < durations.size() && phase_end <= elapsed) phase_end += durations[++dropped];
  if (!(elapsed >= 0.0) || phase_end - elapsed < 1e-3) {
    failed.message = "elapsed time " + std::to_string(elapsed) +
                     " s is not within the accepted plan of " +
                     std::to_string(s.accepted->trajectory.t_opt) + " s";
    return failed;
  }
  // The first phase keeps the accepted plan's knots ahead of `elapsed`: starting on one of them,
  // the shifted solution is the accepted one on its own grid, exactly.
  const Eigen::VectorXd& T = s.accepted->trajectory.times;
  const auto& opk = s.accepted->phase_knot;
  int first_intervals = 0;
  for (int k = opk[static_cast<size_t>(dropped)] + 1; k <= opk[static_cast<size_t>(dropped) + 1];
       ++k)
    first_intervals += T[k] > elapsed + 1e-9 ? 1 : 0;
  if (first_intervals < 2) {
    failed.message = "elapsed time " + std::to_string(elapsed) +
                     " s leaves less than two intervals of the phase it is in";
    return failed;
  }
  const bool rebuild =
      dropped != s.dropped || !Ipopt::IsValid(s.nlp) || first_intervals != s.nlp->first_intervals();
  if (rebuild) {
    s.nlp = nullptr;
    s.seen = false;
    s.problem = s.accepted_problem;
    for (OcpRobot& r : s.problem.robots) {
      std::vector<FrameTarget> left;
      for (FrameTarget t : r.targets)
        if (t.waypoint >= dropped) {
          t.waypoint -= dropped;
          left.push_back(t);
        }
      r.targets = std::move(left);
    }
  }
  for (size_t r = 0; r < R; ++r) {
    s.problem.robots[r].q0 = q0[r];
    s.problem.robots[r].qd0 = qd0[r];
  }
  // Measured states never close a grasp exactly, and the grasp holds from knot 1 on: each
  // follower's start moves onto it, by the smallest inverse-kinematics step from the state given.
  std::vector<std::vector<FrameTarget>> onto(R);
  for (const Grasp& g : s.problem.grasps) {
    const OcpRobot& first = s.problem.robots[static_cast<size_t>(g.holders[0].robot)];
    dynamics::Workspace ws(*first.robot->model);
    dynamics::forward_kinematics(*first.robot->model, ws, first.q0);
    const dynamics::SE3 held =
        dynamics::frame_placement(*first.robot->model, ws, g.holders[0].frame);
    for (size_t h = 1; h < g.holders.size(); ++h) {
      onto[static_cast<size_t>(g.holders[h].robot)].push_back(
          {g.holders[h].frame, held * g.offsets[h - 1], true, 0});
    }
  }
  for (size_t r = 0; r < R; ++r) {
    if (onto[r].empty()) continue;
    OcpRobot& robot = s.problem.robots[r];
    dynamics::Workspace ws(*robot.robot->model);
    IkOptions options = guess_ik_options(*robot.robot);
    options.restarts = 0;
    const IkResult ik = solve_ik(*robot.robot->model, ws, onto[r], robot.q0, options);
    if (ik.converged) robot.q0 = ik.q;
  }
  for (size_t r = 0; r < R; ++r) {
    // The targets were checked by the first solve: only the start is new.
    failed.message = describe_start_problem(s.problem.robots[r], {}, 0);
    if (!failed.message.empty()) return failed;
  }
  if (rebuild) {
    std::vector<std::vector<Eigen::VectorXd>> q_goal;
    for (const auto& goals : s.accepted_q_goal)
      q_goal.emplace_back(goals.begin() + dropped, goals.end());
    // The phases after the first keep the accepted grid's intervals (refined or not).
    std::vector<int> intervals{first_intervals};
    for (size_t p = static_cast<size_t>(dropped) + 1; p + 1 < opk.size(); ++p)
      intervals.push_back(opk[p + 1] - opk[p]);
    s.nlp = new IntTrapezoidalNlp(s.problem, s.settings, q_goal,
                                  std::vector<Eigen::MatrixXd>(s.problem.robots.size()), intervals);
    s.dropped = dropped;
  }
  std::vector<Row> active = s.nlp->shift_from(*s.accepted, elapsed, dropped);
  s.nlp->set_start_knot();
  failed.message = s.nlp->start_collision(s.nlp->x_start.data());
  if (!failed.message.empty()) return failed;
  std::vector<Row> close = s.nlp->close_pairs(s.nlp->x_start.data(), s.settings.screening_distance);
  std::vector<Row> merged;
  std::set_union(active.begin(), active.end(), close.begin(), close.end(),
                 std::back_inserter(merged));
  const bool reuse = s.seen && merged == s.nlp->active();
  if (!reuse) s.nlp->set_active(merged);
  s.nlp->price_first_phase();
  set_start_options(*s.app, s.settings, true, s.settings.warm_max_iterations,
                    s.settings.resolve_barrier_init);
  const auto start = std::chrono::steady_clock::now();
  s.nlp->deadline = deadline_after(start, time_budget);
  s.nlp->stop = s.stop;
  int iterations = 0, rounds = 0;
  s.stalls = 0;
  const Ipopt::ApplicationReturnStatus status =
      s.solve_screened(merged, reuse, s.settings.warm_max_iterations, iterations, rounds);
  OcpSolution solution = s.finish(status, start, iterations, rounds);
  solution.warm = true;
  solution.reused_nlp = reuse;
  return solution;
}

void keep_solver_memory_on_heap() {
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  // Fault the heap in now, a byte a page: freed below the trim threshold, it stays the
  // process's, and the solves' allocations then take pages already mapped.
  constexpr std::size_t kHeap = 32u << 20;
  if (auto* block = static_cast<volatile char*>(std::malloc(kHeap))) {
    for (std::size_t i = 0; i < kHeap; i += 4096) block[i] = 0;
    std::free(const_cast<char*>(block));
  }
}

OcpSolution solve_ocp(const OcpProblem& problem, const OcpSettings& settings) {
  try {
    OcpSolver solver(settings);
    return solver.solve(problem);
  } catch (const Error& e) {
    OcpSolution failed;
    failed.message = e.what();
    return failed;
  }
}

}  // namespace tandem::planner
