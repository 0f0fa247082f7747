#include "ocp/sphere_pair_rows.hpp"

#include <algorithm>

namespace tandem::planner::internal {

SpherePairRows::SpherePairRows(Kinematics& kinematics, const OcpSettings& settings)
    : Term("sphere pairs"),
      kin_(kinematics),
      settings_(settings),
      pairs_(sphere_pairs(kinematics.robots(), settings.self_collision,
                          settings.inter_robot_collision)) {
  for (const int nv : kin_.layout().nv) gradient_.push_back(Eigen::VectorXd::Zero(nv));
}

double SpherePairRows::separation(const SpherePair& p) {
  const auto ra = static_cast<size_t>(p.ra), rb = static_cast<size_t>(p.rb);
  return dynamics::sphere_distance(kin_.model(ra), kin_.ws(ra), p.a, kin_.model(rb), kin_.ws(rb),
                                   p.b);
}

double SpherePairRows::distance(const SpherePair& p) {
  const auto ra = static_cast<size_t>(p.ra), rb = static_cast<size_t>(p.rb);
  if (ra == rb)
    return dynamics::sphere_distance(kin_.model(ra), kin_.ws(ra), p.a, p.b, gradient_[ra]);
  return dynamics::sphere_distance(kin_.model(ra), kin_.ws(ra), p.a, kin_.model(rb), kin_.ws(rb),
                                   p.b, gradient_[ra], gradient_[rb]);
}

void SpherePairRows::declare_rows(std::vector<Index>& rows) const {
  for (const Row& r : rows_) rows.push_back(r.row);
}

void SpherePairRows::bounds(Number* g_l, Number* g_u) const {
  for (const Row& r : rows_) {
    g_l[r.row] = settings_.collision_margin;
    g_u[r.row] = kNoBound;
  }
}

bool SpherePairRows::value(const Number* x, Number* g) {
  int knot = -1;
  for (const Row& r : rows_) {
    if (r.knot != knot && !kin_.set(x, knot = r.knot)) return false;
    g[r.row] = separation(pairs_[static_cast<size_t>(r.pair)]);
  }
  return true;
}

void SpherePairRows::declare_jacobian(Sparsity& s) const {
  const Layout& L = kin_.layout();
  for (const Row& row : rows_) {
    const SpherePair& p = pairs_[static_cast<size_t>(row.pair)];
    for (const int r : {p.ra, p.rb}) {
      for (int j = 0; j < L.nv[static_cast<size_t>(r)]; ++j) s.add(row.row, L.q(row.knot, r, j));
      if (p.ra == p.rb) break;
    }
  }
}

bool SpherePairRows::jacobian(const Number* x, Entries& e) {
  const Layout& L = kin_.layout();
  int knot = -1;
  for (const Row& row : rows_) {
    if (row.knot != knot && !kin_.set(x, knot = row.knot)) return false;
    const SpherePair& p = pairs_[static_cast<size_t>(row.pair)];
    distance(p);
    for (const int r : {p.ra, p.rb}) {
      const Eigen::VectorXd& g = gradient_[static_cast<size_t>(r)];
      for (Eigen::Index j = 0; j < g.size(); ++j)
        e.put(row.row, L.q(row.knot, r, static_cast<int>(j)), g[j]);
      if (p.ra == p.rb) break;
    }
  }
  return true;
}

void SpherePairRows::hessian_knots(std::vector<int>& knots) const {
  for (const Row& r : rows_) knots.push_back(r.knot);
}

void SpherePairRows::knot_hessian(int k, double, const Number* lambda, KnotHessian& H) {
  auto row = std::lower_bound(rows_.begin(), rows_.end(), k,
                              [](const Row& r, int knot) { return r.knot < knot; });
  for (; row != rows_.end() && row->knot == k; ++row) {
    const double weight = lambda[row->row];
    if (weight == 0.0) continue;
    const SpherePair& p = pairs_[static_cast<size_t>(row->pair)];
    const auto ra = static_cast<size_t>(p.ra), rb = static_cast<size_t>(p.rb);
    if (ra == rb)
      dynamics::add_sphere_distance_hessian(kin_.model(ra), kin_.ws(ra), p.a, p.b, weight,
                                            H.block(ra));
    else
      dynamics::add_sphere_distance_hessian(kin_.model(ra), kin_.ws(ra), p.a, kin_.model(rb),
                                            kin_.ws(rb), p.b, weight, H.block(ra), H.block(rb),
                                            H.coupling(ra, rb));
  }
}

}  // namespace tandem::planner::internal
