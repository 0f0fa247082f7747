#pragma once
// Obstacle occupancy from OctoMap: an octree (a .bt/.ot file or an octomap_t message) becomes an
// immutable ObstacleMap, its finest occupied voxels merged into disjoint axis-aligned boxes, each
// an obstacle the OCP keeps every robot sphere away from, by the exact signed distance between
// the sphere's centre and the box (with its gradient and Hessian).
//
// Why boxes, and one constraint per (knot, sphere, box) near it. Measured, in this order:
// - One row per (knot, sphere) on the distance to the union of the occupied voxels (the nearest
//   voxel box, found through buckets) is exact, but the union's distance is the minimum over its
//   surfaces: where a sphere passes between two obstacles (a platform squeezing between a wall
//   and a post) or sits in a concave corner, the optimum lies on its kink. Ipopt oscillated there
//   with a stalled dual infeasibility of 3e-2 and gave up after 500 iterations
//   (test_ocp_obstacles.cpp, the wall and the post).
// - dynamicEDT3D's distance field (not built, as it shares that kink) is a distance between
//   voxel centres, constant over each voxel, so its gradient would have to be invented
//   (discontinuous at every cell face, no Hessian); it under-reports clearance by up to half a
//   voxel diagonal against the voxels verification checks, and stores a cell for every voxel of
//   the map's bounding box.
// - A box per voxel would make hundreds of nearly parallel rows per sphere near a wall.
// Merged boxes (runs of voxels along x, then rectangles along y, then boxes along z) make a wall
// one box, a table five, and the signed distance to a box is C1 outside it and pushes a centre
// that got inside out through the nearest face. Each constraint is then smooth where it is
// active, a squeeze is two constraints, and a row costs the same whatever the map's size: one
// sphere-box distance. Finding the boxes near a sphere (screening) goes through buckets of
// about 0.2 m, local too.
#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "tandem/octomap_t.hpp"

namespace octomap {
class OcTree;
}

namespace tandem::planner {

/// An axis-aligned box, m, world.
struct ObstacleBox {
  Eigen::Vector3d lo, hi;
};

/// Squared distance (m^2) from p to the box [lo, lo + edge]; 0 inside.
inline double box_distance_squared(const Eigen::Vector3d& p, const Eigen::Vector3d& lo,
                                   const Eigen::Vector3d& edge) {
  double d2 = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double below = lo[a] - p[a], above = p[a] - lo[a] - edge[a];
    const double e = below > 0.0 ? below : (above > 0.0 ? above : 0.0);
    d2 += e * e;
  }
  return d2;
}

/// Balls (world centre, radius, m) whose occupied voxels are not obstacles: the robots and the
/// workpiece they hold as a sensor saw them (obstacle_filter.hpp makes them from a problem).
struct SelfFilter {
  std::vector<std::pair<Eigen::Vector3d, double>> balls;
  /// True for a voxel (lower corner, edge, m) that comes within a ball.
  bool excludes(const Eigen::Vector3d& voxel_min, double edge) const;
};

/// How a map's occupied voxels become obstacles.
struct ObstacleMapOptions {
  /// m, world z: occupied voxels whose top is at or below it are the floor the robots stand on
  /// (the platform spheres bulge below it by design), not obstacles.
  double floor = 0.0;
  /// m: occupied voxels within this distance of a robot sphere, or of the segment between a
  /// grasp's holders' TCPs, where the robots stood when the map was taken (the start of a
  /// scenario) are the robots' and their workpiece's, not obstacles (obstacle_filter.hpp).
  double self_filter = 0.05;
  /// Largest number of finest occupied voxels a map may expand to (a pruned octree node of edge
  /// 2^k voxels holds 8^k of them); larger maps are rejected.
  std::size_t max_voxels = 20'000'000;
  /// Largest number of buckets (of about 0.2 m) the occupied voxels' bounding box may span.
  std::size_t max_buckets = 1u << 26;
  /// Once set, a build throws tandem::Error ("stopped") at its next leaf (a stopping daemon
  /// builds maps on a worker thread); null: never.
  const std::atomic<bool>* stop = nullptr;
};

/// The signed distance from a point to an obstacle, with its derivatives with respect to the
/// point.
struct ObstacleDistance {
  /// m; negative inside the box: minus the depth below its nearest face.
  double distance = 0.0;
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();  ///< unit
  Eigen::Matrix3d hessian = Eigen::Matrix3d::Zero();
  Eigen::Vector3d closest = Eigen::Vector3d::Zero();  ///< the box's closest point, m, world
  int box = -1;                                       ///< which box, -1 for none
};

/// Signed distance from p (m, world) to `box`: outside |p - q| (q the closest point of the box),
/// gradient (p - q) / |p - q|, Hessian (D - n n^T) / |p - q| with D selecting the axes on which p
/// lies outside the box's slab (zero facing a face, a cylinder's curvature at an edge, a
/// sphere's at a corner); inside minus the depth below the nearest face, gradient that face's
/// outward normal (it continues the outside distance across the face), Hessian zero.
void box_signed_distance(const ObstacleBox& box, const Eigen::Vector3d& p, ObstacleDistance& out);

class ObstacleMap {
 public:
  /// The occupied leaves of `tree` above options.floor and outside `filter`, expanded to the
  /// finest voxels and merged into boxes. Throws tandem::Error (naming `source`, a file or
  /// message) for maps beyond the options' limits.
  ObstacleMap(std::unique_ptr<octomap::OcTree> tree, const ObstacleMapOptions& options,
              std::string source, SelfFilter filter = {});
  ~ObstacleMap();
  ObstacleMap(const ObstacleMap&) = delete;
  ObstacleMap& operator=(const ObstacleMap&) = delete;

  double resolution() const { return resolution_; }
  const ObstacleMapOptions& options() const { return options_; }
  const SelfFilter& filter() const { return filter_; }
  const std::string& source() const { return source_; }
  /// The octree as read, floor and filtered voxels included (verification checks against it).
  const octomap::OcTree& octree() const { return *tree_; }
  /// Occupied voxels that are obstacles (finest resolution).
  std::size_t size() const { return voxels_; }
  /// Those voxels as disjoint boxes whose union they are.
  const std::vector<ObstacleBox>& boxes() const { return boxes_; }

  /// The boxes within `radius` (m) of p (m, world), ascending, into `out` (cleared first).
  void boxes_near(const Eigen::Vector3d& p, double radius, std::vector<std::uint32_t>& out) const;

  /// The nearest box within max_distance of p into out (box -1 and distance max_distance if
  /// none). Screening and tests; allocates.
  void distance(const Eigen::Vector3d& p, double max_distance, ObstacleDistance& out) const;

 private:
  std::unique_ptr<octomap::OcTree> tree_;
  ObstacleMapOptions options_;
  std::string source_;
  SelfFilter filter_;
  double resolution_ = 0.0;
  std::size_t voxels_ = 0;
  std::vector<ObstacleBox> boxes_;
  double bucket_ = 0.0;           ///< m, bucket edge
  Eigen::Vector3d origin_;        ///< m, lower corner of bucket (0, 0, 0)
  Eigen::Array3i dims_{0, 0, 0};  ///< buckets per axis
  /// The boxes overlapping bucket b: bucket_boxes_[bucket_start_[b] .. bucket_start_[b + 1]).
  std::vector<std::uint32_t> bucket_start_, bucket_boxes_;
};

/// Reads a .bt (binary) or .ot (full) OctoMap file of an OcTree. Throws tandem::Error naming the
/// file and what is wrong (unreadable, not a regular file of at most 512 MiB, not an OcTree,
/// corrupt data, beyond the options' limits).
std::shared_ptr<const ObstacleMap> load_obstacle_map(const std::string& file,
                                                     const ObstacleMapOptions& options = {},
                                                     const SelfFilter& filter = {});

/// The map an octomap_t carries (the whole map; it replaces the previous one). Throws
/// tandem::Error naming the field: frame other than "world", id other than "OcTree", binary not
/// 0 or 1, num_bytes disagreeing with data, a resolution field that is not the tree's, corrupt
/// or truncated tree data, a map beyond the options' limits.
std::shared_ptr<const ObstacleMap> obstacle_map_from_message(const tandem::octomap_t& msg,
                                                             const ObstacleMapOptions& options = {},
                                                             const SelfFilter& filter = {});

/// A map of a copy of `tree` (tests, tools, benchmarks).
std::shared_ptr<const ObstacleMap> make_obstacle_map(const octomap::OcTree& tree,
                                                     const ObstacleMapOptions& options = {},
                                                     const std::string& source = "octree",
                                                     const SelfFilter& filter = {});

/// An octomap_t holding `tree` (binary: writeBinary's format, else write's), frame "world".
tandem::octomap_t octomap_message(const octomap::OcTree& tree, bool binary, int64_t utime);

}  // namespace tandem::planner
