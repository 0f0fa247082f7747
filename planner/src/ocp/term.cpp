#include "ocp/term.hpp"

#include <stdexcept>

#include "tandem/dynamics/kinematics.hpp"

namespace tandem::planner::internal {

void Entries::expect(Index row, Index col) const {
  const auto e = static_cast<size_t>(next_);
  if (e < declared_->size() && declared_->rows[e] == row && declared_->cols[e] == col) return;
  const std::string at =
      e < declared_->size()
          ? "(" + std::to_string(declared_->rows[e]) + ", " + std::to_string(declared_->cols[e]) +
                ")"
          : "nothing (past the " + std::to_string(declared_->size()) + " declared)";
  throw std::logic_error("term '" + (term_ ? *term_ : std::string("?")) + "' wrote entry " +
                         std::to_string(next_) + " at (" + std::to_string(row) + ", " +
                         std::to_string(col) + ") where it declared " + at);
}

Kinematics::Kinematics(const std::vector<OcpRobot>& robots, const Layout& layout)
    : robots_(robots), layout_(layout) {
  for (const auto& r : robots_) ws_.emplace_back(*r.robot->model);
}

bool Kinematics::set_robot(const Number* x, size_t r, int k) {
  const Eigen::Map<const Eigen::VectorXd> q(x + layout_.q(k, static_cast<int>(r), 0),
                                            model(r).nq());
  if (!q.allFinite()) return false;
  dynamics::forward_kinematics(model(r), ws_[r], q);
  return true;
}

bool Kinematics::set(const Number* x, int k) {
  for (size_t r = 0; r < robots_.size(); ++r)
    if (!set_robot(x, r, k)) return false;
  return true;
}

KnotHessian::KnotHessian(const Layout& layout) : layout_(layout) {
  const auto& nv = layout.nv;
  for (const int n : nv) block_.push_back(Eigen::MatrixXd::Zero(n, n));
  for (size_t ra = 0; ra < nv.size(); ++ra)
    for (size_t rb = ra + 1; rb < nv.size(); ++rb)
      coupling_.push_back(Eigen::MatrixXd::Zero(nv[rb], nv[ra]));
}

Eigen::MatrixXd& KnotHessian::coupling(size_t ra, size_t rb) {
  size_t index = 0;
  for (size_t i = 0; i < ra; ++i) index += block_.size() - 1 - i;
  return coupling_[index + (rb - ra - 1)];
}

void KnotHessian::zero() {
  for (auto& H : block_) H.setZero();
  for (auto& H : coupling_) H.setZero();
}

void KnotHessian::declare(const Layout& layout, int k, Sparsity& s) {
  const int R = layout.robots();
  for (int r = 0; r < R; ++r)
    for (int b = 0; b < layout.nv[static_cast<size_t>(r)]; ++b)
      for (int a = 0; a <= b; ++a) s.add(layout.q(k, r, b), layout.q(k, r, a));
  // Robot rb's variables come after robot ra's within a knot: the couplings are lower.
  for (int ra = 0; ra < R; ++ra)
    for (int rb = ra + 1; rb < R; ++rb)
      for (int c = 0; c < layout.nv[static_cast<size_t>(ra)]; ++c)
        for (int r = 0; r < layout.nv[static_cast<size_t>(rb)]; ++r)
          s.add(layout.q(k, rb, r), layout.q(k, ra, c));
}

void KnotHessian::emit(Entries& e, int k) const {
  const int R = layout_.robots();
  for (int r = 0; r < R; ++r) {
    const Eigen::MatrixXd& H = block_[static_cast<size_t>(r)];
    for (Eigen::Index b = 0; b < H.rows(); ++b)
      for (Eigen::Index a = 0; a <= b; ++a)
        e.put(layout_.q(k, r, static_cast<int>(b)), layout_.q(k, r, static_cast<int>(a)), H(b, a));
  }
  size_t i = 0;
  for (int ra = 0; ra < R; ++ra)
    for (int rb = ra + 1; rb < R; ++rb, ++i) {
      const Eigen::MatrixXd& H = coupling_[i];
      for (Eigen::Index c = 0; c < H.cols(); ++c)
        for (Eigen::Index r = 0; r < H.rows(); ++r)
          e.put(layout_.q(k, rb, static_cast<int>(r)), layout_.q(k, ra, static_cast<int>(c)),
                H(r, c));
    }
}

void Term::bounds(Number* g_l, Number* g_u) const {
  std::vector<Index> rows;
  declare_rows(rows);
  for (const Index row : rows) g_l[row] = g_u[row] = 0.0;
}

}  // namespace tandem::planner::internal
