#pragma once
// Every buffer the algorithms write. Sized once from a model; algorithms then allocate nothing.
#include <Eigen/Cholesky>
#include <vector>

#include "tandem/dynamics/model.hpp"

namespace tandem::dynamics {

/// A wrench applied to the robot at a frame: force (N) and moment (N m) in world-aligned axes,
/// the moment taken about the frame origin (e.g. a held workpiece's weight at a TCP).
struct FrameWrench {
  int frame = -1;
  Vector6 wrench = Vector6::Zero();  ///< [force; moment]
};

/// Composite Coriolis matrix of a subtree, B = [[0, -2 [h_lin]x], [0, B22]] (world frame; see
/// rnea_derivatives.cpp): its linear columns vanish, so it is stored by its two non-zero blocks.
struct CompositeCoriolis {
  Eigen::Vector3d h_lin = Eigen::Vector3d::Zero();
  Eigen::Matrix3d B22 = Eigen::Matrix3d::Zero();

  Vector6 operator*(const Vector6& x) const {
    Vector6 out;
    out.head<3>() = -2.0 * h_lin.cross(x.tail<3>());
    out.tail<3>().noalias() = B22 * x.tail<3>();
    return out;
  }
  Vector6 transpose_times(const Vector6& x) const {
    Vector6 out;
    out.head<3>().setZero();
    out.tail<3>() = 2.0 * h_lin.cross(x.head<3>());
    out.tail<3>().noalias() += B22.transpose() * x.tail<3>();
    return out;
  }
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
  // Articulated-body quantities (aba); rnea_derivatives reuses U for the rows S^T Ic and pA for
  // S^T Bc.
  std::vector<Matrix6> IA;
  std::vector<Vector6> pA;
  std::vector<Vector6> U;
  std::vector<Vector6> c;
  std::vector<double> D;
  std::vector<double> u;
  std::vector<int> chain;  ///< a frame's supporting joints (frame_jacobian with q)

  // World-frame quantities of the derivative algorithms (rnea_derivatives.hpp).
  std::vector<Vector6> oS;             ///< motion subspace
  std::vector<Vector6> ov;             ///< body twist
  std::vector<Vector6> oa;             ///< body spatial acceleration, gravity included
  std::vector<Vector6> oF;             ///< wrench transmitted by the joint (subtree sum)
  std::vector<Vector6> oc;             ///< dS/dt = v_parent x S
  std::vector<Vector6> opsi;           ///< a_parent x S + v_parent x dS/dt
  std::vector<OriginInertia> oIb;      ///< inertia of the body alone
  std::vector<Vector6> of0;            ///< body bias force v x* I v minus external wrenches
  std::vector<OriginInertia> oIo;      ///< composite inertia of the subtree
  std::vector<CompositeCoriolis> oBc;  ///< composite Coriolis matrix of the subtree
  /// Subtree sum of the correction for world-fixed external wrenches (rnea_derivatives.cpp).
  std::vector<Eigen::Matrix<double, 6, 3>> oEc;
  std::vector<Eigen::Vector3d> oe;  ///< oEc^T S per body

  Eigen::VectorXd tau;    ///< joint efforts, N m or N
  Eigen::VectorXd u_vec;  ///< scratch vector of size nv
  Eigen::VectorXd qdd;    ///< joint accelerations, rad/s^2 or m/s^2
  Eigen::MatrixXd M;      ///< joint-space mass matrix
  Matrix6X J;             ///< frame Jacobian, 6 x nv, [linear; angular]
  Eigen::Matrix3Xd Jp_a;  ///< point Jacobians of collision queries, 3 x nv
  Eigen::Matrix3Xd Jp_b;
  Eigen::MatrixXd dtau_dq;          ///< d rnea / d q, nv x nv
  Eigen::MatrixXd dtau_dqd;         ///< d rnea / d qd, nv x nv
  Eigen::MatrixXd dqdd_dq;          ///< d aba / d q, nv x nv
  Eigen::MatrixXd dqdd_dqd;         ///< d aba / d qd, nv x nv
  Eigen::MatrixXd Minv;             ///< M^-1 = d aba / d tau, nv x nv
  Eigen::LLT<Eigen::MatrixXd> llt;  ///< Cholesky factor of M (or of the hybrid matrix), sized once
  // Hybrid (FD) model, hybrid_dynamics.hpp: controls in joint order.
  Eigen::VectorXd control;  ///< platform accelerations and arm efforts (hybrid_inverse_dynamics)
  Eigen::MatrixXd dqdd_du;  ///< d hybrid_dynamics / d u, nv x nv
  /// Inverse of the hybrid matrix (M_aa^-1 on the arm block, identity on the platform block),
  /// nv x nv; holds the matrix itself before it is factored.
  Eigen::MatrixXd Hinv;
};

}  // namespace tandem::dynamics
