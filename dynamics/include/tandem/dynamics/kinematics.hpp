#pragma once
// Forward kinematics, frame poses and Jacobians.
#include <Eigen/Core>

#include "tandem/dynamics/model.hpp"
#include "tandem/dynamics/workspace.hpp"

namespace tandem::dynamics {

/// How the rows of a Jacobian (or a twist) are expressed.
enum class ReferenceFrame {
  kWorld,              ///< spatial velocity at the world origin, world axes
  kLocal,              ///< at the frame origin, frame axes
  kLocalWorldAligned,  ///< at the frame origin, world axes (linear rows = point velocity)
};

/// Places every body: writes ws.liMi and ws.oMi. q: joint positions (rad or m), size nq.
const std::vector<SE3>& forward_kinematics(const Model& model, Workspace& ws,
                                           const Eigen::Ref<const Eigen::VectorXd>& q);

/// Pose of a frame in the world (world <- frame). Needs forward_kinematics first.
SE3 frame_placement(const Model& model, const Workspace& ws, int frame);

/// 6 x nv Jacobian of a frame, rows [linear; angular] in `rf`; columns of joints that do not
/// move the frame are zero. Writes ws.J. Needs forward_kinematics first.
const Matrix6X& frame_jacobian(const Model& model, Workspace& ws, int frame, ReferenceFrame rf);

/// 3 x nv Jacobian of the world velocity of a point fixed in a frame (point in frame
/// coordinates, m). Needs forward_kinematics first.
void point_jacobian(const Model& model, const Workspace& ws, int frame,
                    const Eigen::Vector3d& point, Eigen::Ref<Eigen::Matrix3Xd> out);

/// Rotation and translation of joint i at position q (parent body frame -> body frame).
SE3 joint_transform(const Joint& joint, double q);

}  // namespace tandem::dynamics
