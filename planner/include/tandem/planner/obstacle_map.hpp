#pragma once
// Obstacle occupancy from OctoMap: an octree (a .bt/.ot file or an octomap_t message) becomes an
// immutable ObstacleMap, the finest occupied voxels in buckets, which answers "how far is this
// point from the occupied space" exactly, with the gradient and Hessian of that distance.
//
// The distance is to the union of the occupied voxel boxes (axis-aligned cubes of the map's
// resolution), the same thing verification measures against the octree. It is piecewise smooth:
// outside the union it is the distance to its nearest box, whose gradient is the unit vector
// from the box's closest point and whose Hessian is (D - n n^T) / d, D selecting the axes on
// which the point lies outside the box's slab (zero on a face, a cylinder's curvature along an
// edge, a sphere's at a corner). Chosen over dynamicEDT3D's distance field: the EDT is a distance
// between voxel centres, constant over each voxel, so its gradient has to be invented
// (differences or interpolation, discontinuous at every cell face, no Hessian) and it
// under-reports clearance by up to half a voxel diagonal against the boxes verification checks;
// it also stores a cell for every voxel of the map's bounding box (the whole volume, not the
// occupied surface). Here the query is exact, and its cost does not grow with the map: buckets
// of about 0.1 m hold the voxels, a coarse Chebyshev distance over the buckets answers "nothing
// within reach" in one lookup, and otherwise only the rings of buckets around the point that
// can hold something nearer than the best so far are visited (bench/bench_obstacles.cpp).
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "tandem/octomap_t.hpp"

namespace octomap {
class OcTree;
}

namespace tandem::planner {

/// Squared distance (m^2) from p to the cube [lo, lo + edge]^3; 0 inside.
inline double box_distance_squared(const Eigen::Vector3d& p, const Eigen::Vector3d& lo,
                                   double edge) {
  double d2 = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double below = lo[a] - p[a], above = p[a] - lo[a] - edge;
    const double e = below > 0.0 ? below : (above > 0.0 ? above : 0.0);
    d2 += e * e;
  }
  return d2;
}

/// How a map's occupied voxels become obstacles.
struct ObstacleMapOptions {
  /// m, world z: occupied voxels whose top is at or below it are the floor the robots stand on
  /// (the platform spheres bulge below it by design), not obstacles.
  double floor = 0.0;
  /// m: occupied voxels within this distance of a robot's sphere at the start of a problem, or of
  /// the segment between a grasp's holders' TCPs, are the robots' own bodies and the held
  /// workpiece as a sensor saw them, not obstacles (obstacle_filter.hpp).
  double self_filter = 0.05;
  /// Largest number of finest occupied voxels a map may expand to (a pruned octree node of edge
  /// 2^k voxels holds 8^k of them); larger maps are rejected.
  std::size_t max_voxels = 20'000'000;
  /// Largest number of buckets (of about 0.1 m) the occupied voxels' bounding box may span.
  std::size_t max_buckets = 1u << 27;
};

/// The distance from a point to the occupied space, with its derivatives with respect to the
/// point.
struct ObstacleDistance {
  /// m, to the nearest occupied voxel; negative inside one (minus the depth below its nearest
  /// face); at most the query's max_distance.
  double distance = 0.0;
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();  ///< unit; zero where clamped
  Eigen::Matrix3d hessian = Eigen::Matrix3d::Zero();
  Eigen::Vector3d closest = Eigen::Vector3d::Zero();  ///< closest point of that voxel, m, world
  int voxel = -1;                                     ///< its index, -1 where clamped
};

class ObstacleMap {
 public:
  /// The occupied leaves of `tree` above options.floor, expanded to the finest voxels. Throws
  /// tandem::Error (naming `source`, a file or message) for maps beyond the options' limits.
  ObstacleMap(std::unique_ptr<octomap::OcTree> tree, const ObstacleMapOptions& options,
              std::string source);
  ~ObstacleMap();
  ObstacleMap(const ObstacleMap&) = delete;
  ObstacleMap& operator=(const ObstacleMap&) = delete;

  double resolution() const { return resolution_; }
  const ObstacleMapOptions& options() const { return options_; }
  const std::string& source() const { return source_; }
  /// The octree as read, floor included (verification checks against it).
  const octomap::OcTree& octree() const { return *tree_; }
  /// Occupied voxels that are obstacles (finest resolution, above the floor).
  std::size_t size() const { return voxel_min_.size(); }
  /// Lower corner of voxel i (m, world); the voxel is that corner plus [0, resolution]^3.
  const Eigen::Vector3d& voxel_min(std::size_t i) const { return voxel_min_[i]; }

  /// Distance from p (m, world) to the nearest occupied voxel, clamped at max_distance (m, > 0);
  /// voxels i with excluded[i] != 0 are skipped (excluded: empty, or size()). Allocates nothing.
  void distance(const Eigen::Vector3d& p, double max_distance, ObstacleDistance& out,
                const std::vector<std::uint8_t>& excluded = {}) const;

  /// Calls f(i) for every voxel whose box comes within `radius` (m) of p.
  template <typename F>
  void for_each_voxel_near(const Eigen::Vector3d& p, double radius, F f) const;

 private:
  struct Range {
    Eigen::Array3i lo, hi;  // bucket indices, inclusive, within the grid
  };
  bool bucket_range(const Eigen::Vector3d& p, double radius, Range& r) const;
  std::size_t bucket_index(int x, int y, int z) const {
    return (static_cast<std::size_t>(z) * static_cast<std::size_t>(dims_[1]) +
            static_cast<std::size_t>(y)) *
               static_cast<std::size_t>(dims_[0]) +
           static_cast<std::size_t>(x);
  }

  std::unique_ptr<octomap::OcTree> tree_;
  ObstacleMapOptions options_;
  std::string source_;
  double resolution_ = 0.0;
  double bucket_ = 0.0;                      ///< m, bucket edge: a whole number of voxels
  Eigen::Vector3d origin_;                   ///< m, lower corner of bucket (0, 0, 0)
  Eigen::Array3i dims_{0, 0, 0};             ///< buckets per axis
  std::vector<Eigen::Vector3d> voxel_min_;   ///< sorted by bucket
  std::vector<std::uint32_t> bucket_start_;  ///< voxels of bucket b: [start[b], start[b + 1])
  /// Chebyshev distance (in buckets, saturated at 255) from each bucket to the nearest bucket
  /// that holds a voxel: nothing is nearer than (value - 1) buckets.
  std::vector<std::uint8_t> clearance_;
};

/// Reads a .bt (binary) or .ot (full) OctoMap file of an OcTree. Throws tandem::Error naming the
/// file and what is wrong (unreadable, not an OcTree, corrupt data, beyond the options' limits).
std::shared_ptr<const ObstacleMap> load_obstacle_map(const std::string& file,
                                                     const ObstacleMapOptions& options = {});

/// The map an octomap_t carries (the whole map; it replaces the previous one). Throws
/// tandem::Error naming the field: frame other than "world", id other than "OcTree", binary not
/// 0 or 1, num_bytes disagreeing with data, a resolution field that is not the tree's, corrupt
/// or truncated tree data, a map beyond the options' limits.
std::shared_ptr<const ObstacleMap> obstacle_map_from_message(
    const tandem::octomap_t& msg, const ObstacleMapOptions& options = {});

/// A map of a copy of `tree` (tests, tools, benchmarks).
std::shared_ptr<const ObstacleMap> make_obstacle_map(const octomap::OcTree& tree,
                                                     const ObstacleMapOptions& options = {},
                                                     const std::string& source = "octree");

/// An octomap_t holding `tree` (binary: writeBinary, else write), frame "world".
tandem::octomap_t octomap_message(const octomap::OcTree& tree, bool binary, int64_t utime);

template <typename F>
void ObstacleMap::for_each_voxel_near(const Eigen::Vector3d& p, double radius, F f) const {
  Range r;
  if (!bucket_range(p, radius, r)) return;
  for (int z = r.lo[2]; z <= r.hi[2]; ++z)
    for (int y = r.lo[1]; y <= r.hi[1]; ++y)
      for (int x = r.lo[0]; x <= r.hi[0]; ++x) {
        const std::size_t b = bucket_index(x, y, z);
        for (std::uint32_t i = bucket_start_[b]; i < bucket_start_[b + 1]; ++i)
          if (box_distance_squared(p, voxel_min_[i], resolution_) <= radius * radius) f(i);
      }
}

}  // namespace tandem::planner
