#pragma once
// Pose constraints and their exact first and second derivatives: a TCP against a target pose
// (the terminal constraint) and two TCPs against their relative pose at the grasp (the
// cooperative constraints). Orientation uses the vector part of the error quaternion,
// vee(E - E^T) / (2 sqrt(1 + tr E)) = sin(angle / 2) axis, plus for targets the branch
// inequality tr E >= -0.9: the paper's R - R_target = 0 has rank 3 in 9 equations and the
// sin(angle) form has a spurious zero at 180 degrees (measured: docs/formulation.md).
#include "tandem/dynamics/model.hpp"
#include "tandem/dynamics/workspace.hpp"

namespace tandem::planner {

/// Lower bound of tr(R_target^T R) kept by the branch inequality (angle < about 153 degrees).
constexpr double kOrientationBranchBound = -0.9;

struct PoseError {
  Eigen::Matrix<double, 7, 1> value;                  ///< [p - p*; quaternion vector; tr E]
  Eigen::Matrix<double, 7, Eigen::Dynamic> jacobian;  ///< d value / dq, 7 x nv
};

/// Pose error of `frame` against `target` and its derivative. Needs forward_kinematics; writes
/// ws.J.
void pose_error(const dynamics::Model& model, dynamics::Workspace& ws, int frame,
                const dynamics::SE3& target, PoseError& out);

/// Adds d^2 (weights . value) / dq^2 of the pose error to H (nv x nv): the terminal pose's share
/// of an exact Lagrangian Hessian, weights being the constraint multipliers. Needs
/// forward_kinematics.
void add_pose_error_hessian(const dynamics::Model& model, const dynamics::Workspace& ws, int frame,
                            const dynamics::SE3& target, const Eigen::Matrix<double, 7, 1>& weights,
                            Eigen::Ref<Eigen::MatrixXd> H);

/// Frame a of one robot and frame b of another (or of the same robot: then q_a and q_b are the
/// same variables, and the caller adds J_a + J_b, and H_aa + H_bb + H_ba + H_ba^T). Each
/// workspace needs forward_kinematics of its model.
struct FramePair {
  const dynamics::Model* model_a;
  const dynamics::Workspace* ws_a;
  int frame_a;
  const dynamics::Model* model_b;
  const dynamics::Workspace* ws_b;
  int frame_b;
};

/// Relative orientation error: the quaternion vector of E = C^T R_a^T R_b, zero when frame b
/// keeps the rotation C in frame a (equal TCP orientations, eq. 17, for C = I). J_a: 3 x nv_a,
/// J_b: 3 x nv_b.
Eigen::Vector3d relative_orientation_error(const FramePair& frames, const Eigen::Matrix3d& C,
                                           Eigen::Ref<Eigen::Matrix3Xd> J_a,
                                           Eigen::Ref<Eigen::Matrix3Xd> J_b);

/// Adds the second derivatives of weights . relative_orientation_error: H_aa (nv_a x nv_a),
/// H_bb (nv_b x nv_b) and the coupling H_ba = d^2 / dq_b dq_a (nv_b x nv_a).
void add_relative_orientation_hessian(const FramePair& frames, const Eigen::Matrix3d& C,
                                      const Eigen::Vector3d& weights,
                                      Eigen::Ref<Eigen::MatrixXd> H_aa,
                                      Eigen::Ref<Eigen::MatrixXd> H_bb,
                                      Eigen::Ref<Eigen::MatrixXd> H_ba);

}  // namespace tandem::planner
