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

/// The same after forward kinematics along the frame's chain only (cheaper on branched robots);
/// bodies off the chain keep stale placements in ws.oMi.
const Matrix6X& frame_jacobian(const Model& model, Workspace& ws,
                               const Eigen::Ref<const Eigen::VectorXd>& q, int frame,
                               ReferenceFrame rf);

/// 3 x nv Jacobian of the world velocity of a point fixed in a frame (point in frame
/// coordinates, m). Needs forward_kinematics first.
void point_jacobian(const Model& model, const Workspace& ws, int frame,
                    const Eigen::Vector3d& point, Eigen::Ref<Eigen::Matrix3Xd> out);

/// d J / d q_j of the kLocalWorldAligned frame Jacobian (6 x nv): column k is
/// [w_a x Jp_b; w_a x w_k] with a the upper and b the lower of j, k on the frame's chain (Jp the
/// frame origin's point Jacobian, w the joints' world axes). Needs forward_kinematics.
void frame_jacobian_derivative(const Model& model, const Workspace& ws, int frame, int j,
                               Eigen::Ref<Matrix6X> out);

/// Adds sum_c weights[c] * d^2 p_c / dq^2 to H (nv x nv), p the world position of a point fixed in
/// a frame (point in frame coordinates). The second derivative of a constraint on a point, weighted
/// by its multipliers, is what an exact Lagrangian Hessian needs. Needs forward_kinematics.
void add_point_hessian(const Model& model, const Workspace& ws, int frame,
                       const Eigen::Vector3d& point, const Eigen::Vector3d& weights,
                       Eigen::Ref<Eigen::MatrixXd> H);

/// dJ/dt qd of the kLocalWorldAligned frame Jacobian: the frame origin's classical acceleration
/// and the frame's angular acceleration when qdd = 0 (gravity excluded). Writes ws.ov, ws.oa.
Vector6 frame_jacobian_time_variation(const Model& model, Workspace& ws,
                                      const Eigen::Ref<const Eigen::VectorXd>& q,
                                      const Eigen::Ref<const Eigen::VectorXd>& qd, int frame);

/// Rotation and translation of joint i at position q (parent body frame -> body frame).
SE3 joint_transform(const Joint& joint, double q);

/// A joint's motion subspace in world coordinates (at the world origin), given its body's pose:
/// for a coordinate axis a column of oMi.R, without a matrix product.
inline Vector6 world_motion_subspace(const Joint& joint, const SE3& oMi) {
  Vector6 s;
  const Eigen::Vector3d axis =
      joint.axis_index >= 0 ? Eigen::Vector3d(oMi.R.col(joint.axis_index)) : oMi.R * joint.axis;
  if (joint.type == JointType::kRevolute) {
    s.head<3>() = oMi.p.cross(axis);
    s.tail<3>() = axis;
  } else {
    s.head<3>() = axis;
    s.tail<3>().setZero();
  }
  return s;
}

}  // namespace tandem::dynamics
