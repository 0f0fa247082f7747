#pragma once
// What of an obstacle map a problem checks, and against what: the robots' self-collision spheres
// (the detailed body model; the inter-robot hulls are coarser envelopes) against the occupied
// voxels that are not the robots themselves. A map from a sensor holds the robots and the
// workpiece they carry: the voxels near the robots' spheres where they stood when the map was
// taken, and near the segment between each grasp's holders' TCPs (the workpiece's grip line;
// Tandem has no workpiece geometry), are theirs, removed when the map is built. A workpiece
// reaching farther than ObstacleMapOptions::self_filter from its grip line must be removed from
// the map by its sender. The workpiece itself is not checked against the map (it has no
// spheres).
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

/// The self filter of the problem's robots at their start (q0) and its grasps: each obstacle
/// sphere grown by `pad` (m), and balls of radius pad along each grasp's segments from the first
/// holder's TCP to the others', a quarter of pad apart (they cover the segment's pad to 1 %).
/// `problem.obstacles` is not used: the daemon makes the filter of a new map from the robots'
/// states when it arrives.
SelfFilter self_filter(const OcpProblem& problem, double pad);

}  // namespace tandem::planner
