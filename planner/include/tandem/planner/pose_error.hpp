#pragma once
// The terminal-pose constraint of a TCP and its exact Jacobian. Orientation uses the vector part
// of the error quaternion, vee(E - E^T) / (2 sqrt(1 + tr E)) = sin(angle / 2) axis with
// E = R_target^T R, plus the branch inequality tr E >= -0.9: the paper's R - R_target = 0 has
// rank 3 in 9 equations and the sin(angle) form has a spurious zero at 180 degrees (measured in
// ../shared/formulation-notes.md).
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

}  // namespace tandem::planner
