#include "ocp/obstacle_box_rows.hpp"

#include <algorithm>
#include <sstream>

#include "tandem/dynamics/kinematics.hpp"

namespace tandem::planner::internal {

ObstacleBoxRows::ObstacleBoxRows(const OcpProblem& problem, Kinematics& kinematics,
                                 const OcpSettings& settings)
    : Term("obstacle boxes"), kin_(kinematics), settings_(settings), map_(problem.obstacles) {
  for (const int nv : kin_.layout().nv) gradient_.push_back(Eigen::VectorXd::Zero(nv));
  if (!map_) return;
  spheres_ = obstacle_spheres(problem);
  boxes_ = static_cast<int>(map_->boxes().size());
}

Eigen::Vector3d ObstacleBoxRows::center(size_t s) {
  const auto r = static_cast<size_t>(spheres_[s].robot);
  return dynamics::sphere_center(kin_.model(r), kin_.ws(r), spheres_[s].sphere);
}

void ObstacleBoxRows::boxes_near(size_t s, double threshold, std::vector<std::uint32_t>& out) {
  const double reach = spheres_[s].sphere.sphere().radius + settings_.obstacle_margin + threshold -
                       settings_.collision_margin;
  map_->boxes_near(center(s), std::min(reach, 1e6), out);
}

double ObstacleBoxRows::clearance(size_t s, int b) {
  box_signed_distance(map_->boxes()[static_cast<size_t>(b)], center(s), query_);
  return query_.distance - spheres_[s].sphere.sphere().radius - settings_.obstacle_margin;
}

// The self filter removed what the robots touched when the map was taken, so this finds a
// margin wider than the filter, or robots that moved since.
std::string ObstacleBoxRows::start_problem() {
  for (size_t s = 0; s < spheres_.size(); ++s) {
    const ObstacleSphere& o = spheres_[s];
    const double radius = o.sphere.sphere().radius;
    map_->distance(center(s), radius + settings_.obstacle_margin + 1.0, query_);
    const double d = query_.distance - radius;
    if (d >= settings_.obstacle_margin - 1e-9) continue;
    const Eigen::Vector3d& c = query_.closest;
    std::ostringstream out;
    out << "the start is within the obstacle margin: robot '"
        << kin_.robots()[static_cast<size_t>(o.robot)].robot->name << "' sphere " << o.sphere.index
        << " of group '" << o.sphere.group->name << "' is " << d
        << " m from the occupied space at (" << c.x() << ", " << c.y() << ", " << c.z() << ") of "
        << map_->source() << " (obstacle_margin " << settings_.obstacle_margin
        << " m, the map's self_filter " << map_->options().self_filter << " m)";
    return out.str();
  }
  return "";
}

double ObstacleBoxRows::distance(const Row& row) {
  const ObstacleSphere& o = spheres_[static_cast<size_t>(row.sphere)];
  const auto r = static_cast<size_t>(o.robot);
  const auto& model = kin_.model(r);
  dynamics::Workspace& ws = kin_.ws(r);
  const dynamics::Sphere& sphere = o.sphere.sphere();
  box_signed_distance(map_->boxes()[static_cast<size_t>(row.box)],
                      dynamics::sphere_center(model, ws, o.sphere), query_);
  dynamics::point_jacobian(model, ws, o.sphere.group->frame, sphere.center, ws.Jp_a);
  gradient_[r].noalias() = ws.Jp_a.transpose() * query_.gradient;
  return query_.distance - sphere.radius;
}

void ObstacleBoxRows::declare_rows(std::vector<Index>& rows) const {
  for (const Row& r : rows_) rows.push_back(r.row);
}

void ObstacleBoxRows::bounds(Number* g_l, Number* g_u) const {
  for (const Row& r : rows_) {
    g_l[r.row] = settings_.obstacle_margin;
    g_u[r.row] = kNoBound;
  }
}

bool ObstacleBoxRows::value(const Number* x, Number* g) {
  int knot = -1;
  for (const Row& r : rows_) {
    if (r.knot != knot && !kin_.set(x, knot = r.knot)) return false;
    g[r.row] = distance(r);
  }
  return true;
}

void ObstacleBoxRows::declare_jacobian(Sparsity& s) const {
  const Layout& L = kin_.layout();
  for (const Row& row : rows_) {
    const int r = spheres_[static_cast<size_t>(row.sphere)].robot;
    for (int j = 0; j < L.nv[static_cast<size_t>(r)]; ++j) s.add(row.row, L.q(row.knot, r, j));
  }
}

bool ObstacleBoxRows::jacobian(const Number* x, Entries& e) {
  const Layout& L = kin_.layout();
  int knot = -1;
  for (const Row& row : rows_) {
    if (row.knot != knot && !kin_.set(x, knot = row.knot)) return false;
    distance(row);
    const int r = spheres_[static_cast<size_t>(row.sphere)].robot;
    const Eigen::VectorXd& g = gradient_[static_cast<size_t>(r)];
    for (Eigen::Index j = 0; j < g.size(); ++j)
      e.put(row.row, L.q(row.knot, r, static_cast<int>(j)), g[j]);
  }
  return true;
}

void ObstacleBoxRows::hessian_knots(std::vector<int>& knots) const {
  for (const Row& r : rows_) knots.push_back(r.knot);
}

// weight * d^2 / dq^2 of the distance into its robot's block: J^T phi'' J + phi' . c'' for phi
// the distance of the centre c(q) (J its point Jacobian).
void ObstacleBoxRows::knot_hessian(int k, double, const Number* lambda, KnotHessian& H) {
  auto row = std::lower_bound(rows_.begin(), rows_.end(), k,
                              [](const Row& r, int knot) { return r.knot < knot; });
  for (; row != rows_.end() && row->knot == k; ++row) {
    const double weight = lambda[row->row];
    if (weight == 0.0) continue;
    distance(*row);  // the query and J in Jp_a
    const ObstacleSphere& o = spheres_[static_cast<size_t>(row->sphere)];
    const auto r = static_cast<size_t>(o.robot);
    dynamics::Workspace& ws = kin_.ws(r);
    const Eigen::Matrix3d W = weight * query_.hessian;
    ws.Jp_b.noalias() = W * ws.Jp_a;
    H.block(r).noalias() += ws.Jp_a.transpose() * ws.Jp_b;
    dynamics::add_point_hessian(kin_.model(r), ws, o.sphere.group->frame, o.sphere.sphere().center,
                                weight * query_.gradient, H.block(r));
  }
}

}  // namespace tandem::planner::internal
