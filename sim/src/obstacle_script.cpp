#include "tandem/sim/obstacle_script.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "tandem/dynamics/error.hpp"
#include "tandem/messaging/checked.hpp"
#include "tandem/planner/obstacle_map.hpp"
#include "tandem/sim/command_line.hpp"

namespace tandem::sim {
namespace {

std::string num(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", x);
  return text;
}

}  // namespace

MovingBox parse_moving_box(const std::vector<std::string>& args, size_t& i,
                           const std::string& option) {
  double v[9];
  for (double& x : v) {
    if (++i >= args.size()) throw Error(option + " needs nine numbers: CX CY CZ SX SY SZ VX VY VZ");
    x = parse_number(args[i], option);
  }
  MovingBox box;
  box.center = {v[0], v[1], v[2]};
  box.size = {v[3], v[4], v[5]};
  box.velocity = {v[6], v[7], v[8]};
  return box;
}

std::shared_ptr<const octomap::OcTree> load_octree(const std::string& file) {
  return std::make_shared<const octomap::OcTree>(planner::load_obstacle_map(file)->octree());
}

octomap::OcTree ObstacleScript::tree(double t) const {
  octomap::OcTree tree = map ? octomap::OcTree(*map) : octomap::OcTree(resolution);
  if (!box || t < box->appear) return tree;
  // As tools/make_room_map.cpp: every voxel whose centre (k + 1/2) res lies in the box, occupied;
  // by integer k, within the keys an OcTree has (16 bits an axis): a box far out, or moved out,
  // costs nothing.
  const double res = tree.getResolution();
  const Eigen::Vector3d c = box->center + (t - box->appear) * box->velocity;
  const Eigen::Vector3d lo = c - 0.5 * box->size, hi = c + 0.5 * box->size;
  if (!lo.allFinite() || !hi.allFinite()) return tree;
  constexpr double kKeys = 32768.0;  // octomap's tree_max_val at depth 16
  Eigen::Array3i first, last;
  for (int a = 0; a < 3; ++a) {
    first[a] = static_cast<int>(std::clamp(std::floor(lo[a] / res), -kKeys, kKeys));
    last[a] = static_cast<int>(std::clamp(std::ceil(hi[a] / res), -kKeys, kKeys - 1.0));
  }
  const auto centre = [res](int k) { return (k + 0.5) * res; };
  for (int i = first.x(); i <= last.x(); ++i)
    for (int j = first.y(); j <= last.y(); ++j)
      for (int k = first.z(); k <= last.z(); ++k) {
        const double x = centre(i), y = centre(j), z = centre(k);
        if (x > lo.x() && y > lo.y() && z > lo.z() && x < hi.x() && y < hi.y() && z < hi.z())
          tree.updateNode(
              octomap::point3d(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)),
              true, true);
      }
  tree.updateInnerOccupancy();
  tree.prune();
  return tree;
}

MapPublisher::MapPublisher(lcm::LCM& lcm, ObstacleScript script, int64_t start_utime)
    : lcm_(lcm), script_(std::move(script)), start_utime_(start_utime) {
  if (!(script_.rate >= 0.0 && script_.rate <= kMaxMapRate))
    throw Error("obstacle script: the map rate is " + num(script_.rate) + " Hz, expected [0, " +
                num(kMaxMapRate) + "]");
  if (!(script_.resolution >= kMinResolution && script_.resolution <= kMaxResolution))
    throw Error("obstacle script: the resolution is " + num(script_.resolution) + " m, expected [" +
                num(kMinResolution) + ", " + num(kMaxResolution) + "]");
  if (!script_.box) return;
  const MovingBox& box = *script_.box;
  if (!(box.size.array() >= 0.0).all() || !box.size.allFinite() || !box.center.allFinite() ||
      !box.velocity.allFinite() || !std::isfinite(box.appear))
    throw Error(
        "obstacle script: the moving box needs a finite centre, velocity and start time "
        "and a finite size >= 0");
  const double res = script_.map ? script_.map->getResolution() : script_.resolution;
  double voxels = 1.0;
  for (int a = 0; a < 3; ++a) voxels *= std::ceil(box.size[a] / res) + 1.0;
  if (!(voxels <= kMaxBoxVoxels))
    throw Error("obstacle script: the moving box of " + num(box.size.x()) + " x " +
                num(box.size.y()) + " x " + num(box.size.z()) + " m spans up to " + num(voxels) +
                " voxels of " + num(res) + " m, more than the " + std::to_string(kMaxBoxVoxels) +
                " allowed");
}

bool MapPublisher::publish_due(double t) {
  if (!script_.active()) return false;
  const bool appears = script_.box && !box_shown_ && t >= script_.box->appear;
  const bool scheduled = t + 1e-9 >= next_;  // the clock's steps land near, not on, due times
  if (!appears && !scheduled) return false;
  box_shown_ = box_shown_ || appears;
  // The box's appearance is a map more, off the schedule.
  if (scheduled && script_.rate > 0.0)
    while (next_ <= t + 1e-9) next_ += 1.0 / script_.rate;
  else if (scheduled)
    next_ = std::numeric_limits<double>::infinity();
  auto tree = std::make_shared<const octomap::OcTree>(script_.tree(t));
  const tandem::octomap_t msg = planner::octomap_message(
      *tree, true, start_utime_ + static_cast<int64_t>(std::llround(t * 1e6)));
  const std::vector<std::uint8_t> bytes = messaging::encode_to_vector(msg);
  lcm_.publish(script_.channel, bytes.data(), static_cast<unsigned>(bytes.size()));
  last_ = std::move(tree);
  ++published_;
  return true;
}

}  // namespace tandem::sim
