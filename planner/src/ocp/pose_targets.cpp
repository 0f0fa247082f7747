#include "ocp/pose_targets.hpp"

namespace tandem::planner::internal {

PoseTargets::PoseTargets(Kinematics& kinematics, int row0)
    : Term("pose targets"), kin_(kinematics) {
  const auto& robots = kin_.robots();
  for (size_t r = 0; r < robots.size(); ++r)
    for (const auto& t : robots[r].targets) {
      targets_.push_back({static_cast<int>(r), &t, kin_.layout().pk(t.waypoint + 1), row0 + rows_,
                          t.orientation ? 7 : 3});
      rows_ += targets_.back().size;
    }
  errors_.resize(targets_.size());
}

void PoseTargets::declare_rows(std::vector<Index>& rows) const {
  for (const Target& t : targets_)
    for (int i = 0; i < t.size; ++i) rows.push_back(t.row + i);
}

void PoseTargets::bounds(Number* g_l, Number* g_u) const {
  Term::bounds(g_l, g_u);
  for (const Target& t : targets_) {
    if (t.size < 7) continue;
    g_l[t.row + 6] = kOrientationBranchBound;
    g_u[t.row + 6] = kNoBound;
  }
}

bool PoseTargets::errors(const Number* x) {
  for (size_t t = 0; t < targets_.size(); ++t) {
    const auto r = static_cast<size_t>(targets_[t].robot);
    if (!kin_.set_robot(x, r, targets_[t].knot)) return false;
    pose_error(kin_.model(r), kin_.ws(r), targets_[t].target->frame, targets_[t].target->pose,
               errors_[t]);
  }
  return true;
}

bool PoseTargets::value(const Number* x, Number* g) {
  if (!errors(x)) return false;
  for (size_t t = 0; t < targets_.size(); ++t)
    for (int i = 0; i < targets_[t].size; ++i) g[targets_[t].row + i] = errors_[t].value[i];
  return true;
}

void PoseTargets::declare_jacobian(Sparsity& s) const {
  for (const Target& t : targets_)
    for (int row = 0; row < t.size; ++row)
      for (int j = 0; j < kin_.layout().nv[static_cast<size_t>(t.robot)]; ++j)
        s.add(t.row + row, kin_.layout().q(t.knot, t.robot, j));
}

bool PoseTargets::jacobian(const Number* x, Entries& e) {
  if (!errors(x)) return false;
  for (size_t t = 0; t < targets_.size(); ++t) {
    const Target& target = targets_[t];
    for (int row = 0; row < target.size; ++row)
      for (int j = 0; j < kin_.layout().nv[static_cast<size_t>(target.robot)]; ++j)
        e.put(target.row + row, kin_.layout().q(target.knot, target.robot, j),
              errors_[t].jacobian(row, j));
  }
  return true;
}

void PoseTargets::hessian_knots(std::vector<int>& knots) const {
  for (const Target& t : targets_) knots.push_back(t.knot);
}

void PoseTargets::knot_hessian(int k, double, const Number* lambda, KnotHessian& H) {
  for (const Target& t : targets_) {
    if (t.knot != k) continue;
    const auto r = static_cast<size_t>(t.robot);
    Eigen::Matrix<double, 7, 1> weights = Eigen::Matrix<double, 7, 1>::Zero();
    for (int i = 0; i < t.size; ++i) weights[i] = lambda[t.row + i];
    add_pose_error_hessian(kin_.model(r), kin_.ws(r), t.target->frame, t.target->pose, weights,
                           H.block(r));
  }
}

}  // namespace tandem::planner::internal
