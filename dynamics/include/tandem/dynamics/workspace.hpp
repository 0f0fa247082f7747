#pragma once
// Every buffer the algorithms write. Sized once from a model; algorithms then allocate nothing.
#include <vector>

#include "tandem/dynamics/model.hpp"

namespace tandem::dynamics {

/// A wrench applied to the robot at a frame: force (N) and moment (N m) in world-aligned axes,
/// the moment taken about the frame origin (e.g. a held workpiece's weight at a TCP).
struct FrameWrench {
  int frame = -1;
  Vector6 wrench = Vector6::Zero();  ///< [force; moment]
};

class Workspace {
 public:
  explicit Workspace(const Model& model);

  int nv() const { return static_cast<int>(tau.size()); }

  // Per body, indexed like Model::joints().
  std::vector<SE3> liMi;       ///< parent body frame -> body frame
  std::vector<SE3> oMi;        ///< world -> body frame
  std::vector<Vector6> S;      ///< motion subspace in the body frame (constant)
  std::vector<Vector6> v;      ///< body twist, body frame
  std::vector<Vector6> a;      ///< body spatial acceleration (gravity included), body frame
  std::vector<Vector6> f;      ///< net wrench transmitted by the joint, body frame
  std::vector<Vector6> f_ext;  ///< external wrench on the body, body frame
  std::vector<Matrix6> I6;     ///< body inertia as a matrix, body frame (constant)
  // Articulated-body and composite-rigid-body quantities.
  std::vector<Matrix6> IA;
  std::vector<Vector6> pA;
  std::vector<Vector6> U;
  std::vector<Vector6> c;
  std::vector<double> D;
  std::vector<double> u;

  Eigen::VectorXd tau;  ///< joint efforts, N m or N
  Eigen::VectorXd qdd;  ///< joint accelerations, rad/s^2 or m/s^2
  Eigen::MatrixXd M;    ///< joint-space mass matrix
  Matrix6X J;           ///< frame Jacobian, 6 x nv, [linear; angular]
};

}  // namespace tandem::dynamics
