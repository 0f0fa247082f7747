#pragma once
// A robot as the planner and simulator see it: the URDF model plus what URDF cannot hold (TCP
// frames, acceleration limits, collision spheres and pairs), read from the robot YAML.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tandem/dynamics/collision.hpp"
#include "tandem/dynamics/model.hpp"

namespace tandem::description {

struct RobotDescription {
  std::string name;
  std::string yaml_file;
  std::string urdf_file;
  std::shared_ptr<const dynamics::Model> model;
  std::vector<int> tcp_frames;  ///< frame ids of the TCPs
  /// Joints (indices) the FD model (paper eq. 9) drives by acceleration, as an integrator chain:
  /// the mobile platform's x, y, yaw. The others are driven by torque. Empty: all by torque.
  std::vector<int> platform_joints;
  Eigen::VectorXd acceleration_limits;  ///< per joint, rad/s^2 or m/s^2
  dynamics::CollisionModel collision;
  std::optional<Eigen::VectorXd> home;  ///< a collision-free configuration, if given
};

/// Loads a robot YAML (and the URDF it names, relative to the YAML's folder). Throws
/// tandem::Error naming the file and field for anything missing, unknown or out of range.
RobotDescription load_robot_description(const std::string& yaml_file);

}  // namespace tandem::description
