#pragma once
// What of an obstacle map a problem checks, and against what: the robots' self-collision spheres
// (the detailed body model; the inter-robot hulls are coarser envelopes) against the occupied
// voxels that are not the robots themselves. A map from a sensor holds the robots and the
// workpiece they carry: voxels near the robots' spheres at the start, and near the segment
// between each grasp's holders' TCPs (the workpiece's grip line; Tandem has no workpiece
// geometry), are theirs. A workpiece reaching farther than ObstacleMapOptions::self_filter from
// its grip line must be removed from the map by its sender. The workpiece itself is not checked
// against the map (it has no spheres).
#include <cstdint>
#include <utility>
#include <vector>

#include "tandem/dynamics/collision.hpp"
#include "tandem/planner/obstacle_map.hpp"
#include "tandem/planner/ocp.hpp"

namespace tandem::planner {

/// A robot sphere checked against obstacles.
struct ObstacleSphere {
  int robot = 0;  ///< index into OcpProblem::robots
  dynamics::SphereRef sphere;
};

/// Every self-collision sphere of every robot of the problem.
std::vector<ObstacleSphere> obstacle_spheres(const OcpProblem& problem);

/// Balls (world centre, radius, m) whose occupied voxels are the robots' and their workpieces':
/// each obstacle sphere at the start grown by the map's self_filter, and balls of radius
/// self_filter along each grasp's segments from the first holder's TCP to the others', at most
/// half a voxel (and half the filter) apart.
struct SelfFilter {
  std::vector<std::pair<Eigen::Vector3d, double>> balls;
  /// True for a voxel (lower corner, edge, m) that comes within a ball.
  bool excludes(const Eigen::Vector3d& voxel_min, double edge) const;
};

/// The self filter of a problem with obstacles (empty without).
SelfFilter self_filter(const OcpProblem& problem);

/// The mask of the voxels of `map` that `filter` excludes (ObstacleMap::distance's `excluded`).
std::vector<std::uint8_t> obstacle_exclusions(const ObstacleMap& map, const SelfFilter& filter);

}  // namespace tandem::planner
