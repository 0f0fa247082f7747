#include "tandem/dynamics/hybrid_split.hpp"

#include "tandem/dynamics/error.hpp"

namespace tandem::dynamics {

HybridSplit::HybridSplit(const Model& model, const std::vector<int>& platform_joints)
    : is_platform_(static_cast<size_t>(model.nv()), 0) {
  for (const int j : platform_joints) {
    if (j < 0 || j >= model.nv()) {
      throw Error(model.source() + ": platform joint index " + std::to_string(j) +
                  " out of range for model '" + model.name() + "' with " +
                  std::to_string(model.nv()) + " joints");
    }
    if (is_platform_[static_cast<size_t>(j)]) {
      throw Error(model.source() + ": platform joint '" + model.joint(j).name + "' given twice");
    }
    is_platform_[static_cast<size_t>(j)] = 1;
  }
  for (int i = 0; i < model.nv(); ++i) (is_platform(i) ? platform_ : arm_).push_back(i);
}

HybridSplit HybridSplit::from_names(const Model& model, const std::vector<std::string>& names) {
  std::vector<int> joints;
  for (const auto& name : names) joints.push_back(model.joint_id(name));
  return HybridSplit(model, joints);
}

}  // namespace tandem::dynamics
