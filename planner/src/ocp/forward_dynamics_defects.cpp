#include "ocp/collocation_defects.hpp"

#include "tandem/dynamics/hybrid_dynamics_derivatives.hpp"

namespace tandem::planner::internal {

// Positions by the trapezoid as with INT; velocities qd_k+1 - qd_k - h_k / 2 (a(x_k, u_k) +
// a(x_k+1, u_k+1)) with a the hybrid dynamics (platform accelerations, arm efforts).
ForwardDynamicsDefects::ForwardDynamicsDefects(const OcpProblem& problem, const Layout& layout)
    : Term("forward-dynamics defects"), robots_(problem.robots), L_(layout) {
  payload_.resize(robots_.size());
  for (const auto& r : robots_) {
    ws_.emplace_back(*r.robot->model);
    split_.emplace_back(*r.robot->model, r.robot->platform_joints);
  }
  for (const Grasp& grasp : problem.grasps)
    for (const GraspHolder& h : grasp.holders) {
      const auto& model = *robots_[static_cast<size_t>(h.robot)].robot->model;
      dynamics::FrameWrench w{h.frame, dynamics::Vector6::Zero()};
      w.wrench.head<3>() = grasp.mass / static_cast<double>(grasp.holders.size()) * model.gravity();
      if (grasp.mass > 0.0) payload_[static_cast<size_t>(h.robot)].push_back(w);
    }
  qdd_.setZero((L_.K + 1) * L_.nt);
  for (int k = 0; k <= L_.K; ++k)
    for (const int nv : L_.nv) jacobian_.push_back(Eigen::MatrixXd::Zero(nv, 3 * nv));
}

struct ForwardDynamicsDefects::KnotState {
  Eigen::Map<const Eigen::VectorXd> q, qd, u;
  bool finite() const { return q.allFinite() && qd.allFinite() && u.allFinite(); }
};

ForwardDynamicsDefects::KnotState ForwardDynamicsDefects::knot_state(const Number* x, size_t r,
                                                                     int k) const {
  const int nv = L_.nv[r];
  const Number* q = x + L_.q(k, static_cast<int>(r), 0);
  return {Eigen::Map<const Eigen::VectorXd>(q, nv),
          Eigen::Map<const Eigen::VectorXd>(q + L_.nt, nv),
          Eigen::Map<const Eigen::VectorXd>(q + 2 * L_.nt, nv)};
}

const Eigen::VectorXd& ForwardDynamicsDefects::dynamics(size_t r, const Eigen::VectorXd& q,
                                                        const Eigen::VectorXd& qd,
                                                        const Eigen::VectorXd& u) {
  return dynamics::hybrid_dynamics(*robots_[r].robot->model, ws_[r], split_[r], q, qd, u,
                                   payload_[r]);
}

bool ForwardDynamicsDefects::accelerations(const Number* x) {
  for (int k = 0; k <= L_.K; ++k)
    for (size_t r = 0; r < robots_.size(); ++r) {
      const KnotState s = knot_state(x, r, k);
      if (!s.finite()) return false;
      qdd_.segment(k * L_.nt + L_.offset[r], s.q.size()) = dynamics::hybrid_dynamics(
          *robots_[r].robot->model, ws_[r], split_[r], s.q, s.qd, s.u, payload_[r]);
    }
  return qdd_.allFinite();
}

bool ForwardDynamicsDefects::derivatives(const Number* x) {
  for (int k = 0; k <= L_.K; ++k)
    for (size_t r = 0; r < robots_.size(); ++r) {
      const KnotState s = knot_state(x, r, k);
      if (!s.finite()) return false;
      dynamics::Workspace& ws = ws_[r];
      dynamics::hybrid_dynamics_derivatives(*robots_[r].robot->model, ws, split_[r], s.q, s.qd, s.u,
                                            payload_[r]);
      const Eigen::Index nv = s.q.size();
      qdd_.segment(k * L_.nt + L_.offset[r], nv) = ws.qdd;
      Eigen::MatrixXd& D = jacobian_[static_cast<size_t>(k) * robots_.size() + r];
      D.leftCols(nv) = ws.dqdd_dq;
      D.middleCols(nv, nv) = ws.dqdd_dqd;
      D.rightCols(nv) = ws.dqdd_du;
    }
  return qdd_.allFinite();
}

void ForwardDynamicsDefects::declare_rows(std::vector<Index>& rows) const {
  for (int row = 0; row < L_.K * 2 * L_.nt; ++row) rows.push_back(row);
}

bool ForwardDynamicsDefects::value(const Number* x, Number* g) {
  if (!accelerations(x)) return false;
  for (int k = 0; k < L_.K; ++k) {
    const double h = x[L_.h(k)];
    for (int j = 0; j < L_.nt; ++j) {
      const int row = k * 2 * L_.nt + j;
      g[row] = Trapezoid::value(L_, x, k, L_.q(k, j));
      g[row + L_.nt] = x[L_.qd(k + 1, j)] - x[L_.qd(k, j)] -
                       0.5 * h * (qdd_[k * L_.nt + j] + qdd_[(k + 1) * L_.nt + j]);
    }
  }
  return true;
}

// Per interval: the position rows, then per robot and joint the velocity row's entries: the
// robot's q, qd, u at knot k, then at knot k + 1, then h_k.
void ForwardDynamicsDefects::declare_jacobian(Sparsity& s) const {
  for (int k = 0; k < L_.K; ++k) {
    for (int j = 0; j < L_.nt; ++j) Trapezoid::declare(L_, k * 2 * L_.nt + j, k, L_.q(k, j), s);
    for (int r = 0; r < L_.robots(); ++r) {
      const int nv = L_.nv[static_cast<size_t>(r)];
      for (int i = 0; i < nv; ++i) {
        const int row = k * 2 * L_.nt + L_.nt + L_.offset[static_cast<size_t>(r)] + i;
        for (const int knot : {k, k + 1})
          for (int part = 0; part < 3; ++part)
            for (int c = 0; c < nv; ++c) s.add(row, L_.q(knot, r, c) + part * L_.nt);
        s.add(row, L_.h(k));
      }
    }
  }
}

bool ForwardDynamicsDefects::jacobian(const Number* x, Entries& e) {
  if (!derivatives(x)) return false;
  for (int k = 0; k < L_.K; ++k) {
    for (int j = 0; j < L_.nt; ++j) Trapezoid::jacobian(L_, x, k * 2 * L_.nt + j, k, L_.q(k, j), e);
    const double h = x[L_.h(k)];
    for (size_t r = 0; r < robots_.size(); ++r) {
      const int nv = L_.nv[r];
      for (int i = 0; i < nv; ++i) {
        const int row = k * 2 * L_.nt + L_.nt + L_.offset[r] + i;
        for (const int knot : {k, k + 1}) {
          const Eigen::MatrixXd& D = jacobian_[static_cast<size_t>(knot) * robots_.size() + r];
          const double sign = knot == k ? -1.0 : 1.0;
          for (int c = 0; c < 3 * nv; ++c)
            e.put(row, L_.q(knot, static_cast<int>(r), c % nv) + c / nv * L_.nt,
                  -0.5 * h * D(i, c) + (c == nv + i ? sign : 0.0));
        }
        const int j = L_.offset[r] + i;
        e.put(row, L_.h(k), -0.5 * (qdd_[k * L_.nt + j] + qdd_[(k + 1) * L_.nt + j]));
      }
    }
  }
  return true;
}

void ForwardDynamicsDefects::controls_from_accelerations(Number* x) {
  for (int k = 0; k <= L_.K; ++k)
    for (size_t r = 0; r < robots_.size(); ++r) {
      const KnotState s = knot_state(x, r, k);
      const Eigen::VectorXd& u = dynamics::hybrid_inverse_dynamics(
          *robots_[r].robot->model, ws_[r], split_[r], s.q, s.qd, s.u, payload_[r]);
      std::copy(u.data(), u.data() + u.size(), x + L_.u(k, static_cast<int>(r), 0));
    }
}

}  // namespace tandem::planner::internal
