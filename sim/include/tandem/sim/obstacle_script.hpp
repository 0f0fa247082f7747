#pragma once
// The obstacle maps the mock robots' world publishes as octomap_t (the whole map each time, as a
// mapping node would): a static map (a scenario's or a file's), a scripted box moving at
// constant velocity, or both, at a rate on the simulated clock. tandem-sim and the closed loop
// (tandem demo) publish them so that the planner daemon replans around what moves.
#include <Eigen/Core>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tandem/octomap_t.hpp"

namespace octomap {
class OcTree;
}

namespace tandem::sim {

/// What a script's maps are bounded by: voxel edges the planner accepts in an octomap_t (m), the
/// voxels of the box in one map (2^21: a 6.4 m cube of 5 cm voxels), maps per simulated second.
constexpr double kMinResolution = 1e-3, kMaxResolution = 10.0;
constexpr int kMaxBoxVoxels = 1 << 21;
constexpr double kMaxMapRate = 100.0;

/// A box of edges `size` (m, world axes) whose centre is at `center` at simulated time `appear`
/// and moves at `velocity` (m/s); in the map from `appear` on.
struct MovingBox {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  double appear = 0.0;  ///< s of simulated time
};

/// The nine numbers after args[i] (CX CY CZ SX SY SZ VX VY VZ) as a box appearing at 0; i is
/// left on the last. Throws tandem::Error naming `option` for a missing or bad number.
MovingBox parse_moving_box(const std::vector<std::string>& args, size_t& i,
                           const std::string& option);

/// The octree of an OctoMap file (.bt/.ot, checked as the planner reads it). Throws
/// tandem::Error naming the file.
std::shared_ptr<const octomap::OcTree> load_octree(const std::string& file);

struct ObstacleScript {
  std::shared_ptr<const octomap::OcTree> map;  ///< the static part; null: none
  std::optional<MovingBox> box;
  /// Hz of simulated time; 0: once at the start and once when the box appears.
  double rate = 5.0;
  /// m, the voxels of the box without a static map (with one, the map's resolution).
  double resolution = 0.05;
  std::string channel = "TANDEM_OCTOMAP";

  bool active() const { return map != nullptr || box.has_value(); }
  /// The map at simulated time t: the static map with the voxels whose centres lie in the box.
  octomap::OcTree tree(double t) const;
};

/// Publishes a script's maps when they are due.
class MapPublisher {
 public:
  /// Throws tandem::Error for a bad script: a rate or resolution beyond the limits above, a box
  /// not finite, of negative size or of more than kMaxBoxVoxels voxels.
  MapPublisher(lcm::LCM& lcm, ObstacleScript script, int64_t start_utime);
  /// The map at simulated time t when one is due (utime = start_utime + t): published, true.
  bool publish_due(double t);
  int published() const { return published_; }
  /// The last map published (null before the first).
  const std::shared_ptr<const octomap::OcTree>& last() const { return last_; }

 private:
  lcm::LCM& lcm_;
  ObstacleScript script_;
  int64_t start_utime_;
  double next_ = 0.0;
  bool box_shown_ = false;
  int published_ = 0;
  std::shared_ptr<const octomap::OcTree> last_;
};

}  // namespace tandem::sim
