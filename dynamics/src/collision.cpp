#include "tandem/dynamics/collision.hpp"

#include "tandem/dynamics/check.hpp"
#include "tandem/dynamics/kinematics.hpp"

namespace tandem::dynamics {

bool same_or_adjacent_bodies(const Model& model, int frame_a, int frame_b) {
  const int a = model.frame(frame_a).body, b = model.frame(frame_b).body;
  if (a == b) return true;
  if (a >= 0 && model.joint(a).parent == b) return true;
  return b >= 0 && model.joint(b).parent == a;
}

Eigen::Vector3d sphere_center(const Model& model, const Workspace& ws, const SphereRef& s) {
  return frame_placement(model, ws, s.group->frame).act_point(s.sphere().center);
}

namespace {
// Unit direction from b to a; any unit vector when the centres coincide (the distance is then
// not differentiable; a fixed direction keeps the gradient finite).
Eigen::Vector3d direction(const Eigen::Vector3d& ca, const Eigen::Vector3d& cb, double& norm) {
  const Eigen::Vector3d d = ca - cb;
  norm = d.norm();
  return norm > 1e-12 ? Eigen::Vector3d(d / norm) : Eigen::Vector3d::UnitZ();
}
// Direction from b to a, the centre distance, and both centres' point Jacobians (into Ja, Jb);
// a and b may belong to one robot or to two.
Eigen::Vector3d pair_geometry(const Model& model_a, const Workspace& ws_a, const SphereRef& a,
                              Eigen::Matrix3Xd& Ja, const Model& model_b, const Workspace& ws_b,
                              const SphereRef& b, Eigen::Matrix3Xd& Jb, double& norm) {
  point_jacobian(model_a, ws_a, a.group->frame, a.sphere().center, Ja);
  point_jacobian(model_b, ws_b, b.group->frame, b.sphere().center, Jb);
  return direction(sphere_center(model_a, ws_a, a), sphere_center(model_b, ws_b, b), norm);
}
}  // namespace

double sphere_distance(const Model& model_a, const Workspace& ws_a, const SphereRef& a,
                       const Model& model_b, const Workspace& ws_b, const SphereRef& b) {
  return (sphere_center(model_a, ws_a, a) - sphere_center(model_b, ws_b, b)).norm() -
         a.sphere().radius - b.sphere().radius;
}

double sphere_distance(const Model& model, Workspace& ws, const SphereRef& a, const SphereRef& b,
                       Eigen::Ref<Eigen::VectorXd> gradient) {
  check_size("sphere_distance", "gradient", gradient.size(), model.nv());
  double norm = 0.0;
  const Eigen::Vector3d n = pair_geometry(model, ws, a, ws.Jp_a, model, ws, b, ws.Jp_b, norm);
  // Two products rather than (Jp_a - Jp_b)^T n, whose difference Eigen would put in a heap
  // temporary: this runs in every NLP evaluation.
  gradient.noalias() = ws.Jp_a.transpose() * n;
  gradient.noalias() -= ws.Jp_b.transpose() * n;
  return norm - a.sphere().radius - b.sphere().radius;
}

void add_sphere_distance_hessian(const Model& model, Workspace& ws, const SphereRef& a,
                                 const SphereRef& b, double weight, Eigen::Ref<Eigen::MatrixXd> H) {
  double norm = 0.0;
  const Eigen::Vector3d n = pair_geometry(model, ws, a, ws.Jp_a, model, ws, b, ws.Jp_b, norm);
  // d^2 |d| = J^T (I - n n^T) J / |d| + n . d^2 d, with d = c_a - c_b and J = Jp_a - Jp_b.
  // P J goes into Jp_b (free once J is formed): a triple product would allocate its temporary.
  ws.Jp_a -= ws.Jp_b;
  if (norm > 1e-12) {
    const Eigen::Matrix3d P = (Eigen::Matrix3d::Identity() - n * n.transpose()) * (weight / norm);
    ws.Jp_b.noalias() = P * ws.Jp_a;
    H.noalias() += ws.Jp_a.transpose() * ws.Jp_b;
  }
  add_point_hessian(model, ws, a.group->frame, a.sphere().center, weight * n, H);
  add_point_hessian(model, ws, b.group->frame, b.sphere().center, -weight * n, H);
}

double sphere_distance(const Model& model_a, Workspace& ws_a, const SphereRef& a,
                       const Model& model_b, Workspace& ws_b, const SphereRef& b,
                       Eigen::Ref<Eigen::VectorXd> gradient_a,
                       Eigen::Ref<Eigen::VectorXd> gradient_b) {
  check_size("sphere_distance", "gradient_a", gradient_a.size(), model_a.nv());
  check_size("sphere_distance", "gradient_b", gradient_b.size(), model_b.nv());
  double norm = 0.0;
  const Eigen::Vector3d n =
      pair_geometry(model_a, ws_a, a, ws_a.Jp_a, model_b, ws_b, b, ws_b.Jp_a, norm);
  gradient_a.noalias() = ws_a.Jp_a.transpose() * n;
  gradient_b.noalias() = ws_b.Jp_a.transpose() * (-n);
  return norm - a.sphere().radius - b.sphere().radius;
}

void add_sphere_distance_hessian(const Model& model_a, Workspace& ws_a, const SphereRef& a,
                                 const Model& model_b, Workspace& ws_b, const SphereRef& b,
                                 double weight, Eigen::Ref<Eigen::MatrixXd> H_aa,
                                 Eigen::Ref<Eigen::MatrixXd> H_bb,
                                 Eigen::Ref<Eigen::MatrixXd> H_ba) {
  check_size("add_sphere_distance_hessian", "H_ba.rows", H_ba.rows(), model_b.nv());
  check_size("add_sphere_distance_hessian", "H_ba.cols", H_ba.cols(), model_a.nv());
  double norm = 0.0;
  const Eigen::Vector3d n =
      pair_geometry(model_a, ws_a, a, ws_a.Jp_a, model_b, ws_b, b, ws_b.Jp_a, norm);
  // As for one robot, with J = [Jp_a, -Jp_b] over the stacked (q_a, q_b).
  // P J of each robot goes into its Jp_b, so that no product needs a heap temporary.
  if (norm > 1e-12) {
    const Eigen::Matrix3d P = (Eigen::Matrix3d::Identity() - n * n.transpose()) * (weight / norm);
    ws_a.Jp_b.noalias() = P * ws_a.Jp_a;
    ws_b.Jp_b.noalias() = P * ws_b.Jp_a;
    H_aa.noalias() += ws_a.Jp_a.transpose() * ws_a.Jp_b;
    H_bb.noalias() += ws_b.Jp_a.transpose() * ws_b.Jp_b;
    H_ba.noalias() -= ws_b.Jp_a.transpose() * ws_a.Jp_b;
  }
  add_point_hessian(model_a, ws_a, a.group->frame, a.sphere().center, weight * n, H_aa);
  add_point_hessian(model_b, ws_b, b.group->frame, b.sphere().center, -weight * n, H_bb);
}

}  // namespace tandem::dynamics
