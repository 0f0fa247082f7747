#pragma once
// Collision spheres: groups of spheres rigidly attached to frames (the paper's Fig. 3 and 4).
#include <string>
#include <utility>
#include <vector>

#include "tandem/dynamics/model.hpp"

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

/// True when two frames sit on the same body or on bodies joined by one joint: their spheres
/// touch by construction, so such pairs are never checked.
bool same_or_adjacent_bodies(const Model& model, int frame_a, int frame_b);

}  // namespace tandem::dynamics
