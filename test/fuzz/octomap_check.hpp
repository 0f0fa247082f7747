#pragma once
// What every harness that builds an ObstacleMap checks of it: its boxes are its voxels (their
// volumes add up to the voxel count), and the bucket lookup the OCP screens with finds a box from
// its own centre (a spread of up to 16 of them).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "tandem/planner/obstacle_map.hpp"

namespace tandem::fuzz {

inline void check_obstacle_map(const planner::ObstacleMap& map) {
  const auto& boxes = map.boxes();
  double voxels = 0.0;
  for (const auto& b : boxes) {
    const Eigen::Vector3d edge = (b.hi - b.lo) / map.resolution();
    if ((edge.array() < 0.5).any()) std::abort();  // an empty or inverted box
    voxels += std::round(edge.x()) * std::round(edge.y()) * std::round(edge.z());
  }
  if (voxels != static_cast<double>(map.size())) std::abort();
  std::vector<std::uint32_t> near;
  planner::ObstacleDistance d;
  const std::size_t step = std::max<std::size_t>(1, boxes.size() / 16);
  for (std::size_t i = 0; i < boxes.size(); i += step) {
    const Eigen::Vector3d centre = 0.5 * (boxes[i].lo + boxes[i].hi);
    map.boxes_near(centre, 0.0, near);
    if (std::find(near.begin(), near.end(), static_cast<std::uint32_t>(i)) == near.end())
      std::abort();
    map.distance(centre, 0.1, d);
    if (d.box < 0 || !(d.distance < 0.0)) std::abort();  // a centre is inside its box
  }
}

}  // namespace tandem::fuzz
