#pragma once
// Collision spheres: groups of spheres rigidly attached to frames (the paper's Fig. 3 and 4).
#include <string>
#include <utility>
#include <vector>

#include "tandem/dynamics/model.hpp"
#include "tandem/dynamics/workspace.hpp"

namespace tandem::dynamics {

struct Sphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< in the group's frame, m
  double radius = 0.0;                               ///< m
};

/// Spheres fixed to one frame; collision pairs are formed between groups.
struct SphereGroup {
  std::string name;
  int frame = -1;
  std::vector<Sphere> spheres;
};

/// The sphere model of one robot: groups for self-collision with the group pairs that are
/// checked, and groups checked against other robots.
struct CollisionModel {
  std::vector<SphereGroup> self_groups;
  std::vector<std::pair<int, int>> self_pairs;  ///< indices into self_groups, first < second
  std::vector<SphereGroup> inter_robot_groups;
};

/// One sphere of a robot, for distance queries: the group it belongs to and its index there.
struct SphereRef {
  const SphereGroup* group = nullptr;
  int index = 0;
  const Sphere& sphere() const { return group->spheres[static_cast<size_t>(index)]; }
};

/// World position of a sphere's centre. Needs forward_kinematics.
Eigen::Vector3d sphere_center(const Model& model, const Workspace& ws, const SphereRef& s);

/// Signed distance between the surfaces of two spheres, m (negative: overlap), without its
/// gradient: what screening needs. a and b may be of one robot (its model and workspace given
/// twice) or of two; each workspace needs forward_kinematics of its own model.
double sphere_distance(const Model& model_a, const Workspace& ws_a, const SphereRef& a,
                       const Model& model_b, const Workspace& ws_b, const SphereRef& b);

/// Signed distance between the surfaces of two spheres of one robot, m (negative: overlap), and
/// its gradient with respect to q (size nv): n^T (Jp_a - Jp_b), n the unit vector from b to a.
/// Uses ws.Jp_a, ws.Jp_b. Needs forward_kinematics.
double sphere_distance(const Model& model, Workspace& ws, const SphereRef& a, const SphereRef& b,
                       Eigen::Ref<Eigen::VectorXd> gradient);

/// Adds weight * d^2 distance / dq^2 of the same pair to H (nv x nv). Needs forward_kinematics.
void add_sphere_distance_hessian(const Model& model, Workspace& ws, const SphereRef& a,
                                 const SphereRef& b, double weight, Eigen::Ref<Eigen::MatrixXd> H);

/// Distance between spheres of two robots (inter-robot pairs): the same distance, with the
/// gradient with respect to each robot's q (sizes nv_a, nv_b). Each workspace needs
/// forward_kinematics of its own model.
double sphere_distance(const Model& model_a, Workspace& ws_a, const SphereRef& a,
                       const Model& model_b, Workspace& ws_b, const SphereRef& b,
                       Eigen::Ref<Eigen::VectorXd> gradient_a,
                       Eigen::Ref<Eigen::VectorXd> gradient_b);

/// Adds weight * the second derivatives of the inter-robot distance above: H_aa (nv_a x nv_a),
/// H_bb (nv_b x nv_b) and the coupling H_ba = d^2 / dq_b dq_a (nv_b x nv_a).
void add_sphere_distance_hessian(const Model& model_a, Workspace& ws_a, const SphereRef& a,
                                 const Model& model_b, Workspace& ws_b, const SphereRef& b,
                                 double weight, Eigen::Ref<Eigen::MatrixXd> H_aa,
                                 Eigen::Ref<Eigen::MatrixXd> H_bb,
                                 Eigen::Ref<Eigen::MatrixXd> H_ba);

/// True when two frames sit on the same body or on bodies joined by one joint: their spheres
/// touch by construction, so such pairs are never checked.
bool same_or_adjacent_bodies(const Model& model, int frame_a, int frame_b);

}  // namespace tandem::dynamics
