#pragma once
// The collocation NLP behind OcpSolver: it stacks the terms (defects, phase durations, pose
// targets, grasp links, sphere pairs, obstacle boxes; time, effort and posture costs) for Ipopt,
// screens the collision rows, and carries a solve over to the next (warm starts, re-solves,
// refined grids).
//
// Constraint rows: the defects (2 nt per interval), the rows keeping each phase's intervals
// equal, the targets, the grasp links at knots 1..K, then the collision rows of the active set,
// (knot, candidate) sorted: candidates are the sphere pairs, then each obstacle sphere s against
// each box b of the map (candidate pairs + s B + b).
#include <IpTNLP.hpp>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ocp/collocation_defects.hpp"
#include "ocp/costs.hpp"
#include "ocp/grasp_links.hpp"
#include "ocp/layout.hpp"
#include "ocp/obstacle_box_rows.hpp"
#include "ocp/phase_durations.hpp"
#include "ocp/pose_targets.hpp"
#include "ocp/sphere_pair_rows.hpp"
#include "ocp/term.hpp"

namespace tandem::planner::internal {

class CollocationNlp : public Ipopt::TNLP {
 public:
  /// q_goal[r][w]: robot r's configuration at waypoint w (inverse kinematics), for the guess.
  /// tracked[r]: robot r's knot positions when it holds a workpiece (else empty), for the guess.
  /// intervals[p]: phase p's intervals (a re-solve's first phase has what remains of it, a
  /// refined grid more than settings.intervals).
  CollocationNlp(const OcpProblem& problem, const OcpSettings& settings,
                 const std::vector<std::vector<Eigen::VectorXd>>& q_goal,
                 std::vector<Eigen::MatrixXd> tracked, const std::vector<int>& intervals);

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
  /// And at the first iteration after this steady-clock time (ticks), if not null
  /// (OcpSolver::set_cutoff).
  const std::atomic<std::int64_t>* cutoff = nullptr;
  /// The cutoff has passed.
  bool cut_off() const {
    return cutoff && std::chrono::steady_clock::now().time_since_epoch().count() >= cutoff->load();
  }
  /// Every term's writes are compared with its declaration (Entries); on in debug builds.
  bool check_terms = kCheckTerms;

  /// A collision constraint: candidate `pair` at knot k.
  struct CollisionRow {
    int knot;
    int pair;
    bool operator<(const CollisionRow& o) const {
      return knot != o.knot ? knot < o.knot : pair < o.pair;
    }
    bool operator==(const CollisionRow& o) const { return knot == o.knot && pair == o.pair; }
  };

  /// Replaces the active collision rows (sorted, unique) and rebuilds the sparsity.
  void set_active(std::vector<CollisionRow> rows);
  const std::vector<CollisionRow>& active() const { return active_; }
  /// How many of `rows` are obstacle rows.
  int obstacle_rows(const std::vector<CollisionRow>& rows) const;
  /// The candidate rows whose distance along trajectory x is below `threshold` (m).
  std::vector<CollisionRow> close_pairs(const Number* x, double threshold);
  /// The least of rows' distances along trajectory x beyond what they must keep (m; negative:
  /// violated), rows sorted by knot; +infinity for none.
  double least_clearance(const std::vector<CollisionRow>& rows, const Number* x);

  int first_intervals() const { return L_.pk(1); }
  std::vector<int> phase_intervals() const;
  /// Robot r's configuration at each waypoint, from inverse kinematics.
  const std::vector<std::vector<Eigen::VectorXd>>& q_goal() const { return q_goal_; }
  /// The initial guess (see get_starting_point) as a vector.
  std::vector<Number> guess();
  /// Puts the problem's starts into knot 0 of x_start.
  void set_start_knot();
  /// Empty when the start is collision-free; otherwise the closest pair, in words.
  std::string start_collision(const Number* x);
  /// The knot times and per-robot trajectories of the variables x.
  OcpSolution trajectory(const Number* x);

  /// The next solve starts at the last solution with its multipliers.
  void start_from_last_solve();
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
  Snapshot snapshot() const;
  /// The next solve starts from snapshot s, `elapsed` s into it, its first `dropped` phases done
  /// (this NLP has the others and the same robots): the first remaining phase is squeezed
  /// into what remains of it, the others keep their times. Primal values are the snapshot's
  /// interpolant at the old times of the new knots, multipliers those of the nearest old knot
  /// or interval. `refine`: this NLP is the snapshot's problem on a finer grid (elapsed 0, none
  /// dropped): the multipliers of per-knot rows and bounds, a quadrature's weights of the
  /// continuous multipliers, shrink with the intervals, and the first control is not held.
  /// Returns the collision rows so carried over; the caller activates them.
  std::vector<CollisionRow> shift_from(const Snapshot& s, double elapsed, int dropped,
                                       bool refine = false);
  /// After shift_from and with the rows active: prices the first phase's time so that the
  /// shifted solution is stationary in its durations (see collocation_warm_start.cpp).
  void price_first_phase();

  /// The terms, constraints in row order then costs (the tests check each).
  std::vector<Term*> terms() const;
  const Layout& layout() const { return L_; }
  Kinematics& kinematics() { return kin_; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override;
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override;
  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U,
                          Index m, bool init_lambda, Number* lambda) override;
  bool eval_f(Index n, const Number* x, bool new_x, Number& f) override;
  bool eval_grad_f(Index n, const Number* x, bool new_x, Number* grad) override;
  bool eval_g(Index n, const Number* x, bool new_x, Index m, Number* g) override;
  bool eval_jac_g(Index n, const Number* x, bool new_x, Index m, Index nele, Index* rows,
                  Index* cols, Number* values) override;
  bool eval_h(Index n, const Number* x, bool new_x, Number obj_factor, Index m,
              const Number* lambda, bool new_lambda, Index nele, Index* rows, Index* cols,
              Number* values) override;
  bool intermediate_callback(Ipopt::AlgorithmMode mode, Index iteration, Number obj_value,
                             Number inf_pr, Number inf_du, Number mu, Number d_norm,
                             Number regularization_size, Number alpha_du, Number alpha_pr,
                             Index ls_trials, const Ipopt::IpoptData* ip_data,
                             Ipopt::IpoptCalculatedQuantities* ip_cq) override;
  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number* z_L,
                         const Number* z_U, Index m, const Number* g, const Number* lambda,
                         Number obj_value, const Ipopt::IpoptData* ip_data,
                         Ipopt::IpoptCalculatedQuantities* ip_cq) override;

#ifdef NDEBUG
  static constexpr bool kCheckTerms = false;
#else
  static constexpr bool kCheckTerms = true;
#endif

 private:
  void build_structure();
  bool fd() const {
    return fd_ != nullptr;
  }
  bool is_obstacle(const CollisionRow& row) const {
    return row.pair >= static_cast<int>(pairs_->pairs().size());
  }
  /// An obstacle row's candidate as (sphere, box) and back.
  std::pair<int, int> obstacle_candidate(int pair) const {
    const int c = pair - static_cast<int>(pairs_->pairs().size());
    return {c / obstacles_->boxes(), c % obstacles_->boxes()};
  }
  int obstacle_candidate(size_t sphere, std::uint32_t box) const {
    return static_cast<int>(pairs_->pairs().size() +
                            sphere * static_cast<size_t>(obstacles_->boxes()) + box);
  }
  const Eigen::VectorXd& phase_start(size_t r, int p) const {
    return p == 0 ? robots_[r].q0 : q_goal_[r][static_cast<size_t>(p - 1)];
  }
  void set_tracked_knot(Number* x, size_t r, int k, double h) const;
  int phase_of(int k) const {
    return k == L_.K ? L_.phases() - 1 : interval_phase_[static_cast<size_t>(k)];
  }

  const std::vector<OcpRobot>& robots_;
  const OcpSettings& settings_;
  const std::vector<std::vector<Eigen::VectorXd>> q_goal_;
  const std::vector<Eigen::MatrixXd> tracked_;
  Layout L_;
  std::vector<int> interval_phase_;  ///< the phase of each interval
  int n_ = 0, m_ = 0, grasp_row0_ = 0, collision_row0_ = 0;
  Kinematics kin_;
  KnotHessian knot_hessian_;
  // The terms.
  std::unique_ptr<Term> defects_;
  ForwardDynamicsDefects* fd_ = nullptr;  ///< defects_ with the FD model
  std::unique_ptr<PhaseDurations> durations_;
  std::unique_ptr<PoseTargets> targets_;
  std::unique_ptr<GraspLinks> grasps_;
  std::unique_ptr<SpherePairRows> pairs_;
  std::unique_ptr<ObstacleBoxRows> obstacles_;
  std::unique_ptr<TimeCost> time_;
  std::unique_ptr<EffortCost> effort_;
  std::unique_ptr<PostureCost> posture_;
  std::vector<Term*> constraints_, costs_;
  // Their sparsity: the Jacobian's entries term after term (jac_first_[t] the first of
  // constraint t), the Hessian's elementwise entries (constraints then costs), then the dense
  // blocks of hessian_knots_ (knot_terms_[k]: the terms adding to knot hessian_knots_[k], costs
  // first).
  Sparsity jac_, hess_;
  std::vector<Index> jac_first_, hess_first_;
  std::vector<int> hessian_knots_;
  std::vector<std::vector<Term*>> knot_terms_;
  std::vector<Term*> hessian_terms_;

  std::vector<CollisionRow> active_;                                   ///< sorted by knot
  std::vector<Number> z_L_solution_, z_U_solution_, lambda_solution_;  ///< of the last solve
  std::vector<CollisionRow> solved_active_;  ///< the collision rows of the last solve
  /// Where a warm start begins (with x_start): bound multipliers, the multipliers of the rows
  /// before the collision rows, and collision rows with theirs.
  std::vector<Number> z_L_start_, z_U_start_, lambda_start_;
  std::vector<CollisionRow> warm_rows_;
  std::vector<Number> warm_row_lambda_;
  /// Re-solves: the controls at knot 0, fixed.
  std::vector<Number> start_u_;
  double best_error_ = 0.0;  ///< the stall watch: the least optimality error so far, and when
  Index best_iteration_ = 0;
  std::vector<std::uint32_t> near_boxes_;  ///< scratch of the screening
};

}  // namespace tandem::planner::internal
