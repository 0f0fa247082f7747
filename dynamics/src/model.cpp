#include "tandem/dynamics/model.hpp"

#include "tandem/dynamics/error.hpp"

namespace tandem::dynamics {

Model::Model(std::string name, std::string source, std::vector<Joint> joints,
             std::vector<Inertia> inertias, std::vector<Frame> frames)
    : name_(std::move(name)),
      source_(std::move(source)),
      joints_(std::move(joints)),
      inertias_(std::move(inertias)),
      frames_(std::move(frames)) {
  if (inertias_.size() != joints_.size()) {
    throw Error(source_ + ": model has " + std::to_string(joints_.size()) + " joints but " +
                std::to_string(inertias_.size()) + " body inertias");
  }
  const int n = nq();
  for (auto& j : joints_) {
    j.axis_index = -1;
    for (int k = 0; k < 3; ++k)
      if (j.axis == Eigen::Vector3d::Unit(k)) j.axis_index = k;
  }
  subtree_end_.assign(static_cast<size_t>(n), 0);
  for (const auto& j : joints_) parents_.push_back(j.parent);
  for (int i = 0; i < n; ++i) {
    // Algorithms rely on parents preceding children.
    if (joints_[static_cast<size_t>(i)].parent >= i) {
      throw Error(source_ + ": joint '" + joints_[static_cast<size_t>(i)].name +
                  "' is ordered before its parent");
    }
  }
  // Bodies are in depth-first order (the URDF builder guarantees it), so the subtree of i is
  // contiguous and ends at the first later body whose parent precedes i.
  for (int i = 0; i < n; ++i) {
    int end = i + 1;
    while (end < n && joints_[static_cast<size_t>(end)].parent >= i) ++end;
    subtree_end_[static_cast<size_t>(i)] = end;
  }
}

double Model::total_mass() const {
  double m = 0.0;
  for (const auto& I : inertias_) m += I.mass;
  return m;
}

int Model::frame_id(const std::string& name) const {
  for (size_t i = 0; i < frames_.size(); ++i)
    if (frames_[i].name == name) return static_cast<int>(i);
  throw Error(source_ + ": model '" + name_ + "' has no frame '" + name + "'");
}

bool Model::has_frame(const std::string& name) const {
  for (const auto& f : frames_)
    if (f.name == name) return true;
  return false;
}

int Model::joint_id(const std::string& name) const {
  for (size_t i = 0; i < joints_.size(); ++i)
    if (joints_[i].name == name) return static_cast<int>(i);
  throw Error(source_ + ": model '" + name_ + "' has no joint '" + name + "'");
}

namespace {
template <typename F>
Eigen::VectorXd per_joint(const std::vector<Joint>& joints, F f) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(joints.size()));
  for (size_t i = 0; i < joints.size(); ++i) v[static_cast<Eigen::Index>(i)] = f(joints[i]);
  return v;
}
}  // namespace

Eigen::VectorXd Model::lower_limits() const {
  return per_joint(joints_, [](const Joint& j) { return j.lower; });
}
Eigen::VectorXd Model::upper_limits() const {
  return per_joint(joints_, [](const Joint& j) { return j.upper; });
}
Eigen::VectorXd Model::velocity_limits() const {
  return per_joint(joints_, [](const Joint& j) { return j.velocity_limit; });
}
Eigen::VectorXd Model::effort_limits() const {
  return per_joint(joints_, [](const Joint& j) { return j.effort_limit; });
}

}  // namespace tandem::dynamics
