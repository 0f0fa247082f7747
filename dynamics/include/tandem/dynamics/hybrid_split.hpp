#pragma once
// Which joints are the platform in the paper's FD model (eq. 9): platform joints form an
// integrator chain whose control is their acceleration, the other (arm) joints are driven by
// their effort.
#include <string>
#include <vector>

#include "tandem/dynamics/model.hpp"

namespace tandem::dynamics {

/// An immutable selection of platform joints, built once per model like the Model itself.
/// Controls u of the hybrid algorithms are in joint order: u[i] is joint i's acceleration
/// (rad/s^2 or m/s^2) if i is a platform joint and its effort (N m or N) otherwise. For the
/// project's robots, whose platform joints base_x, base_y, base_yaw come first, this is the
/// paper's u = [u_pf; tau_arm] (eq. 8).
class HybridSplit {
 public:
  /// Platform joints by index, in any order. Throws tandem::Error naming the model for an index
  /// out of range or given twice.
  HybridSplit(const Model& model, const std::vector<int>& platform_joints);
  /// Platform joints by name. Throws tandem::Error naming the model and the joint if absent.
  static HybridSplit from_names(const Model& model, const std::vector<std::string>& names);

  int nv() const { return static_cast<int>(is_platform_.size()); }
  bool is_platform(int joint) const { return is_platform_[static_cast<size_t>(joint)] != 0; }
  const std::vector<int>& platform() const { return platform_; }  ///< ascending joint indices
  const std::vector<int>& arm() const { return arm_; }            ///< ascending joint indices

 private:
  std::vector<char> is_platform_;  // char, not vector<bool>: plain loads in the hot loops
  std::vector<int> platform_;
  std::vector<int> arm_;
};

}  // namespace tandem::dynamics
