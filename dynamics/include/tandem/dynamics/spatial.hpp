#pragma once
// Spatial algebra on 6-vectors ordered [linear; angular], as Pinocchio orders them, so that
// Jacobians and velocities compare with it (and with most robotics code) without permutation.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace tandem::dynamics {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Matrix6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;

inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

/// Rigid transform aMb: maps coordinates in frame b to frame a (x_a = R x_b + p).
struct SE3 {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();

  static SE3 identity() { return {}; }
  SE3 operator*(const SE3& b) const { return {R * b.R, R * b.p + p}; }
  SE3 inverse() const { return {R.transpose(), -(R.transpose() * p)}; }
  Eigen::Vector3d act_point(const Eigen::Vector3d& x) const { return R * x + p; }

  /// Motion [v; w] given in b, expressed in a.
  Vector6 act_motion(const Vector6& m) const {
    Vector6 out;
    out.tail<3>().noalias() = R * m.tail<3>();
    out.head<3>().noalias() = R * m.head<3>();
    out.head<3>() += p.cross(out.tail<3>());
    return out;
  }
  /// Motion [v; w] given in a, expressed in b.
  Vector6 act_inv_motion(const Vector6& m) const {
    Vector6 out;
    out.tail<3>().noalias() = R.transpose() * m.tail<3>();
    out.head<3>().noalias() = R.transpose() * (m.head<3>() - p.cross(m.tail<3>()));
    return out;
  }
  /// Force [f; n] given in b, expressed in a.
  Vector6 act_force(const Vector6& f) const {
    Vector6 out;
    out.head<3>().noalias() = R * f.head<3>();
    out.tail<3>().noalias() = R * f.tail<3>();
    out.tail<3>() += p.cross(out.head<3>());
    return out;
  }
  /// Force [f; n] given in a, expressed in b.
  Vector6 act_inv_force(const Vector6& f) const {
    Vector6 out;
    out.head<3>().noalias() = R.transpose() * f.head<3>();
    out.tail<3>().noalias() = R.transpose() * (f.tail<3>() - p.cross(f.head<3>()));
    return out;
  }
  /// 6x6 matrix of act_motion (aXb).
  Matrix6 motion_matrix() const {
    Matrix6 X;
    X.topLeftCorner<3, 3>() = R;
    X.topRightCorner<3, 3>() = skew(p) * R;
    X.bottomLeftCorner<3, 3>().setZero();
    X.bottomRightCorner<3, 3>() = R;
    return X;
  }
};

/// Motion cross product m1 x m2 (derivative of a motion in a moving frame).
inline Vector6 cross_motion(const Vector6& m1, const Vector6& m2) {
  Vector6 out;
  out.head<3>() = m1.tail<3>().cross(m2.head<3>()) + m1.head<3>().cross(m2.tail<3>());
  out.tail<3>() = m1.tail<3>().cross(m2.tail<3>());
  return out;
}

/// Dual cross product m x* f (derivative of a force in a moving frame).
inline Vector6 cross_force(const Vector6& m, const Vector6& f) {
  Vector6 out;
  out.head<3>() = m.tail<3>().cross(f.head<3>());
  out.tail<3>() = m.tail<3>().cross(f.tail<3>()) + m.head<3>().cross(f.head<3>());
  return out;
}

/// Matrix of x -> m x x (motion cross product).
inline Matrix6 motion_cross_matrix(const Vector6& m) {
  Matrix6 X;
  X.topLeftCorner<3, 3>() = skew(m.tail<3>());
  X.topRightCorner<3, 3>() = skew(m.head<3>());
  X.bottomLeftCorner<3, 3>().setZero();
  X.bottomRightCorner<3, 3>() = skew(m.tail<3>());
  return X;
}

/// Matrix of f -> m x* f (dual cross product); equals -motion_cross_matrix(m)^T.
inline Matrix6 force_cross_matrix(const Vector6& m) {
  Matrix6 X;
  X.topLeftCorner<3, 3>() = skew(m.tail<3>());
  X.topRightCorner<3, 3>().setZero();
  X.bottomLeftCorner<3, 3>() = skew(m.head<3>());
  X.bottomRightCorner<3, 3>() = skew(m.tail<3>());
  return X;
}

/// Matrix of m -> m x* h for a fixed force h (the dual cross product read as linear in m).
inline Matrix6 force_cross_bar_matrix(const Vector6& h) {
  Matrix6 X;
  X.topLeftCorner<3, 3>().setZero();
  X.topRightCorner<3, 3>() = -skew(h.head<3>());
  X.bottomLeftCorner<3, 3>() = -skew(h.head<3>());
  X.bottomRightCorner<3, 3>() = -skew(h.tail<3>());
  return X;
}

/// Rigid-body inertia expressed in a body frame: mass (kg), centre of mass (m) and rotational
/// inertia about the centre of mass (kg m^2), both in that frame.
struct Inertia {
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia_com = Eigen::Matrix3d::Zero();

  /// Momentum [linear; angular about the frame origin] of a body moving with twist m.
  Vector6 operator*(const Vector6& m) const {
    Vector6 h;
    h.head<3>() = mass * (m.head<3>() - com.cross(m.tail<3>()));
    h.tail<3>() = inertia_com * m.tail<3>() + com.cross(h.head<3>());
    return h;
  }
  Matrix6 matrix() const {
    Matrix6 I;
    const Eigen::Matrix3d c = skew(com);
    I.topLeftCorner<3, 3>() = mass * Eigen::Matrix3d::Identity();
    I.topRightCorner<3, 3>() = -mass * c;
    I.bottomLeftCorner<3, 3>() = mass * c;
    I.bottomRightCorner<3, 3>() = inertia_com - mass * c * c;
    return I;
  }
  /// The same inertia expressed in frame a, given aMb with this inertia in b.
  Inertia transformed(const SE3& aMb) const {
    return {mass, aMb.act_point(com), aMb.R * inertia_com * aMb.R.transpose()};
  }
  /// Sum of two inertias expressed in the same frame (merging rigidly attached bodies).
  Inertia operator+(const Inertia& o) const {
    const double m = mass + o.mass;
    if (m <= 0.0) return {};
    const Eigen::Vector3d c = (mass * com + o.mass * o.com) / m;
    const Eigen::Vector3d d1 = com - c, d2 = o.com - c;
    // Parallel-axis theorem moves both rotational inertias to the common centre of mass.
    const Eigen::Matrix3d I1 = inertia_com - mass * skew(d1) * skew(d1);
    const Eigen::Matrix3d I2 = o.inertia_com - o.mass * skew(d2) * skew(d2);
    return {m, c, I1 + I2};
  }
};

/// A spatial inertia about a frame's origin in a form that adds by components: mass (kg), first
/// moment m c (kg m) and rotational inertia about the origin (kg m^2). Composite inertias of
/// subtrees summed in the world frame need no transforms.
struct OriginInertia {
  double mass = 0.0;
  Eigen::Vector3d first_moment = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotational = Eigen::Matrix3d::Zero();

  /// The inertia I (given in body frame b) expressed about the origin of frame a, given aMb.
  static OriginInertia from(const Inertia& I, const SE3& aMb) {
    const Eigen::Vector3d c = aMb.act_point(I.com);
    OriginInertia out;
    out.mass = I.mass;
    out.first_moment = I.mass * c;
    out.rotational = aMb.R * I.inertia_com * aMb.R.transpose();
    out.rotational += I.mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
    return out;
  }
  OriginInertia& operator+=(const OriginInertia& o) {
    mass += o.mass;
    first_moment += o.first_moment;
    rotational += o.rotational;
    return *this;
  }
  /// Momentum [linear; angular about the origin] of a body moving with twist m.
  Vector6 operator*(const Vector6& m) const {
    Vector6 h;
    h.head<3>() = mass * m.head<3>() - first_moment.cross(m.tail<3>());
    h.tail<3>() = rotational * m.tail<3>() + first_moment.cross(m.head<3>());
    return h;
  }
};

}  // namespace tandem::dynamics
