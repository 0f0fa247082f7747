#include "tandem/dynamics/workspace.hpp"

namespace tandem::dynamics {

Workspace::Workspace(const Model& model) {
  const auto n = static_cast<size_t>(model.nq());
  liMi.assign(n, SE3::identity());
  oMi.assign(n, SE3::identity());
  S.assign(n, Vector6::Zero());
  v.assign(n, Vector6::Zero());
  a.assign(n, Vector6::Zero());
  f.assign(n, Vector6::Zero());
  f_ext.assign(n, Vector6::Zero());
  I6.assign(n, Matrix6::Zero());
  IA.assign(n, Matrix6::Zero());
  pA.assign(n, Vector6::Zero());
  U.assign(n, Vector6::Zero());
  c.assign(n, Vector6::Zero());
  D.assign(n, 0.0);
  for (auto* vec : {&oS, &ov, &oa, &oF, &oc, &opsi}) vec->assign(n, Vector6::Zero());
  oIo.assign(n, OriginInertia{});
  oIb.assign(n, OriginInertia{});
  of0.assign(n, Vector6::Zero());
  oBc.assign(n, CompositeCoriolis{});
  oe.assign(n, Eigen::Vector3d::Zero());
  oEc.assign(n, Eigen::Matrix<double, 6, 3>::Zero());
  u.assign(n, 0.0);
  chain.assign(n, -1);
  for (size_t i = 0; i < n; ++i) {
    const Joint& j = model.joints()[i];
    if (j.type == JointType::kRevolute)
      S[i].tail<3>() = j.axis;
    else
      S[i].head<3>() = j.axis;
    I6[i] = model.inertias()[i].matrix();
  }
  tau = Eigen::VectorXd::Zero(model.nv());
  qdd = Eigen::VectorXd::Zero(model.nv());
  u_vec = Eigen::VectorXd::Zero(model.nv());
  M = Eigen::MatrixXd::Zero(model.nv(), model.nv());
  J = Matrix6X::Zero(6, model.nv());
  Jp_a = Eigen::Matrix3Xd::Zero(3, model.nv());
  Jp_b = Eigen::Matrix3Xd::Zero(3, model.nv());
  control = Eigen::VectorXd::Zero(model.nv());
  for (auto* m : {&dtau_dq, &dtau_dqd, &dqdd_dq, &dqdd_dqd, &Minv, &dqdd_du, &Hinv})
    *m = Eigen::MatrixXd::Zero(model.nv(), model.nv());
  // Sized by factorizing the identity: an LLT only constructed leaves its `info` unset, which
  // copying a workspace then reads (UBSan: an invalid enum value).
  llt.compute(Eigen::MatrixXd::Identity(model.nv(), model.nv()));
}

}  // namespace tandem::dynamics
