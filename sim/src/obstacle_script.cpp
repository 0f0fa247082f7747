#include "tandem/sim/obstacle_script.hpp"

#include <octomap/OcTree.h>

#include <cmath>
#include <cstdlib>
#include <limits>

#include "tandem/dynamics/error.hpp"
#include "tandem/messaging/checked.hpp"
#include "tandem/planner/obstacle_map.hpp"

namespace tandem::sim {

double parse_number(const std::string& text, const std::string& option) {
  char* end = nullptr;
  const double x = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !std::isfinite(x))
    throw Error(option + ": '" + text + "' is not a number");
  return x;
}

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
  // As tools/make_room_map.cpp: every voxel whose centre lies in the box, occupied.
  const double res = tree.getResolution();
  const Eigen::Vector3d c = box->center + (t - box->appear) * box->velocity;
  const Eigen::Vector3d lo = c - 0.5 * box->size, hi = c + 0.5 * box->size;
  const Eigen::Vector3d first = ((lo / res).array().floor() + 0.5).matrix() * res;
  for (double x = first.x(); x < hi.x(); x += res)
    for (double y = first.y(); y < hi.y(); y += res)
      for (double z = first.z(); z < hi.z(); z += res)
        if (x > lo.x() && y > lo.y() && z > lo.z())
          tree.updateNode(
              octomap::point3d(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)),
              true, true);
  tree.updateInnerOccupancy();
  tree.prune();
  return tree;
}

MapPublisher::MapPublisher(lcm::LCM& lcm, ObstacleScript script, int64_t start_utime)
    : lcm_(lcm), script_(std::move(script)), start_utime_(start_utime) {
  if (!(script_.rate >= 0.0) || !(script_.resolution > 0.0))
    throw Error("obstacle script: the map rate must be >= 0 Hz and the resolution > 0 m");
  if (script_.box &&
      (!(script_.box->size.array() >= 0.0).all() || !script_.box->center.allFinite() ||
       !script_.box->velocity.allFinite() || !std::isfinite(script_.box->appear)))
    throw Error(
        "obstacle script: the moving box needs a finite centre, velocity and start time "
        "and a size >= 0");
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
