#include "ocp/grasp_links.hpp"

#include "tandem/dynamics/kinematics.hpp"
#include "tandem/planner/pose_error.hpp"

namespace tandem::planner::internal {

GraspLinks::GraspLinks(const OcpProblem& problem, Kinematics& kinematics, int row0)
    : Term("grasp links"), kin_(kinematics), row0_(row0) {
  for (const Grasp& grasp : problem.grasps)
    for (size_t h = 1; h < grasp.holders.size(); ++h) {
      const GraspHolder& first = grasp.holders.front();
      const GraspHolder& other = grasp.holders[h];
      Link l;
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
      const int ni = kin_.layout().nv[static_cast<size_t>(l.ri)];
      const int nj = kin_.layout().nv[static_cast<size_t>(l.rj)];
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
}

void GraspLinks::declare_rows(std::vector<Index>& rows) const {
  for (int k = 1; k <= kin_.layout().K; ++k)
    for (const Link& l : links_)
      for (int i = 0; i < l.rows; ++i) rows.push_back(row(k, l) + i);
}

void GraspLinks::evaluate(Link& l) {
  const auto ri = static_cast<size_t>(l.ri), rj = static_cast<size_t>(l.rj);
  const auto& mi = kin_.model(ri);
  const auto& mj = kin_.model(rj);
  dynamics::Workspace& wi = kin_.ws(ri);
  dynamics::Workspace& wj = kin_.ws(rj);
  int row = 3;
  if (l.form == GraspForm::kRigid) {
    const dynamics::SE3 Ti = dynamics::frame_placement(mi, wi, l.fi);
    const dynamics::SE3 Tj = dynamics::frame_placement(mj, wj, l.fj);
    l.value.head<3>() = Tj.p - Ti.p - Ti.R * l.offset.p;
    dynamics::point_jacobian(mi, wi, l.fi, l.offset.p, l.Jp_i);
    dynamics::point_jacobian(mj, wj, l.fj, Eigen::Vector3d::Zero(), l.Jp_j);
    l.J_i.topRows<3>() = -l.Jp_i;
    l.J_j.topRows<3>() = l.Jp_j;
  } else {
    const dynamics::SphereRef a{&l.tcp_i, 0}, b{&l.tcp_j, 0};
    if (ri == rj) {
      l.value[0] = dynamics::sphere_distance(mi, wi, a, b, l.g_i) - l.distance;
      l.g_j.setZero();
    } else {
      l.value[0] = dynamics::sphere_distance(mi, wi, a, mj, wj, b, l.g_i, l.g_j) - l.distance;
    }
    l.J_i.row(0) = l.g_i.transpose();
    l.J_j.row(0) = l.g_j.transpose();
    row = 1;
  }
  const FramePair f{&mi, &wi, l.fi, &mj, &wj, l.fj};
  l.value.segment<3>(row) = relative_orientation_error(f, l.offset.R, l.Jo_i, l.Jo_j);
  l.J_i.middleRows<3>(row) = l.Jo_i;
  l.J_j.middleRows<3>(row) = l.Jo_j;
  if (ri == rj) l.J_i.topRows(l.rows) += l.J_j.topRows(l.rows);
}

bool GraspLinks::value(const Number* x, Number* g) {
  for (int k = 1; k <= kin_.layout().K && !links_.empty(); ++k) {
    if (!kin_.set(x, k)) return false;
    for (Link& l : links_) {
      evaluate(l);
      for (int i = 0; i < l.rows; ++i) g[row(k, l) + i] = l.value[i];
    }
  }
  return true;
}

void GraspLinks::declare_jacobian(Sparsity& s) const {
  const Layout& L = kin_.layout();
  for (int k = 1; k <= L.K && !links_.empty(); ++k)
    for (const Link& l : links_)
      for (int i = 0; i < l.rows; ++i)
        for (const int r : {l.ri, l.rj}) {
          for (int j = 0; j < L.nv[static_cast<size_t>(r)]; ++j) s.add(row(k, l) + i, L.q(k, r, j));
          if (l.ri == l.rj) break;
        }
}

bool GraspLinks::jacobian(const Number* x, Entries& e) {
  const Layout& L = kin_.layout();
  for (int k = 1; k <= L.K && !links_.empty(); ++k) {
    if (!kin_.set(x, k)) return false;
    for (Link& l : links_) {
      evaluate(l);
      for (int i = 0; i < l.rows; ++i) {
        for (Eigen::Index j = 0; j < l.J_i.cols(); ++j)
          e.put(row(k, l) + i, L.q(k, l.ri, static_cast<int>(j)), l.J_i(i, j));
        if (l.ri != l.rj)
          for (Eigen::Index j = 0; j < l.J_j.cols(); ++j)
            e.put(row(k, l) + i, L.q(k, l.rj, static_cast<int>(j)), l.J_j(i, j));
      }
    }
  }
  return true;
}

void GraspLinks::hessian_knots(std::vector<int>& knots) const {
  for (int k = 1; k <= kin_.layout().K && !links_.empty(); ++k) knots.push_back(k);
}

void GraspLinks::knot_hessian(int k, double, const Number* lambda, KnotHessian& H) {
  for (Link& l : links_) add_hessian(l, lambda + row(k, l), H);
}

// weights . (second derivatives of link l's rows) into the knot's blocks.
void GraspLinks::add_hessian(Link& l, const Number* weights, KnotHessian& H) {
  const auto ri = static_cast<size_t>(l.ri), rj = static_cast<size_t>(l.rj);
  const auto& mi = kin_.model(ri);
  const auto& mj = kin_.model(rj);
  dynamics::Workspace& wi = kin_.ws(ri);
  dynamics::Workspace& wj = kin_.ws(rj);
  Eigen::MatrixXd& H_ii = H.block(ri);
  Eigen::MatrixXd& H_jj = H.block(rj);
  l.H_ba.setZero();
  int row = 3;
  if (l.form == GraspForm::kRigid) {
    const Eigen::Vector3d w(weights[0], weights[1], weights[2]);
    dynamics::add_point_hessian(mi, wi, l.fi, l.offset.p, -w, H_ii);
    dynamics::add_point_hessian(mj, wj, l.fj, Eigen::Vector3d::Zero(), w, H_jj);
  } else {
    const dynamics::SphereRef a{&l.tcp_i, 0}, b{&l.tcp_j, 0};
    if (ri == rj)
      dynamics::add_sphere_distance_hessian(mi, wi, a, b, weights[0], H_ii);
    else
      dynamics::add_sphere_distance_hessian(mi, wi, a, mj, wj, b, weights[0], H_ii, H_jj, l.H_ba);
    row = 1;
  }
  const FramePair f{&mi, &wi, l.fi, &mj, &wj, l.fj};
  const Eigen::Vector3d w(weights[row], weights[row + 1], weights[row + 2]);
  add_relative_orientation_hessian(f, l.offset.R, w, H_ii, H_jj, l.H_ba);
  if (ri == rj)
    H_ii += l.H_ba + l.H_ba.transpose();
  else if (ri < rj)
    H.coupling(ri, rj) += l.H_ba;
  else
    H.coupling(rj, ri) += l.H_ba.transpose();
}

}  // namespace tandem::planner::internal
