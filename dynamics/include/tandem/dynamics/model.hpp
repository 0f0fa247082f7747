#pragma once
// The immutable multi-body model. Built once from a URDF (see urdf.hpp); algorithms take it by
// const reference together with a Workspace that holds every buffer they write.
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "tandem/dynamics/spatial.hpp"

namespace tandem::dynamics {

enum class JointType { kRevolute, kPrismatic };

/// One degree of freedom. Body i is the body moved by joint i; the joint frame and the body frame
/// coincide (as in URDF, where the child link frame is the joint frame).
struct Joint {
  std::string name;
  JointType type = JointType::kRevolute;
  int parent = -1;                ///< index of the parent body (joint), -1 for the world
  SE3 placement;                  ///< parent body frame -> joint frame at q = 0
  Eigen::Vector3d axis{0, 0, 1};  ///< unit axis in the joint frame
  /// 0, 1, 2 when the axis is +x, +y, +z exactly (set by Model: the joint transform then skips
  /// Rodrigues), -1 otherwise.
  int axis_index = -1;
  bool continuous = false;  ///< revolute without position limits; q is the angle itself
  double lower = -std::numeric_limits<double>::infinity();          ///< rad or m
  double upper = std::numeric_limits<double>::infinity();           ///< rad or m
  double velocity_limit = std::numeric_limits<double>::infinity();  ///< rad/s or m/s
  double effort_limit = std::numeric_limits<double>::infinity();    ///< N m or N
};

/// A named frame rigidly attached to a body: every URDF link, merged or not, becomes one.
struct Frame {
  std::string name;
  int body = -1;  ///< body (joint index) it is attached to, -1 for the world
  SE3 placement;  ///< body frame -> this frame
};

class Model {
 public:
  Model(std::string name, std::string source, std::vector<Joint> joints,
        std::vector<Inertia> inertias, std::vector<Frame> frames);

  const std::string& name() const { return name_; }
  /// Where the model came from (a file path, or a name given for a string), for messages.
  const std::string& source() const { return source_; }
  int nq() const { return static_cast<int>(joints_.size()); }
  int nv() const { return nq(); }
  const std::vector<Joint>& joints() const { return joints_; }
  const Joint& joint(int i) const { return joints_[static_cast<size_t>(i)]; }
  /// Inertia of body i in its own frame (fixed-joint children merged in).
  const std::vector<Inertia>& inertias() const { return inertias_; }
  const std::vector<Frame>& frames() const { return frames_; }
  const Frame& frame(int i) const { return frames_[static_cast<size_t>(i)]; }
  /// Gravity in the world frame, m/s^2.
  const Eigen::Vector3d& gravity() const { return gravity_; }
  /// Joint support: subtree_end(i) is one past the last body in the subtree of i (bodies are in
  /// depth-first order, so the subtree of i is [i, subtree_end(i))).
  int subtree_end(int i) const { return subtree_end_[static_cast<size_t>(i)]; }
  /// parent(i) == joint(i).parent, from a compact array: tree walks in hot loops stay in cache.
  int parent(int i) const { return parents_[static_cast<size_t>(i)]; }
  double total_mass() const;

  /// Index of a frame or joint by name; throws tandem::Error naming the model if absent.
  int frame_id(const std::string& name) const;
  int joint_id(const std::string& name) const;
  bool has_frame(const std::string& name) const;

  Eigen::VectorXd lower_limits() const;
  Eigen::VectorXd upper_limits() const;
  Eigen::VectorXd velocity_limits() const;
  Eigen::VectorXd effort_limits() const;

 private:
  std::string name_;
  std::string source_;
  std::vector<Joint> joints_;
  std::vector<Inertia> inertias_;
  std::vector<Frame> frames_;
  std::vector<int> subtree_end_;
  std::vector<int> parents_;
  Eigen::Vector3d gravity_{0.0, 0.0, -9.81};
};

}  // namespace tandem::dynamics
