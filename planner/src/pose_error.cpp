#include "tandem/planner/pose_error.hpp"

#include <array>

#include "tandem/dynamics/error.hpp"
#include "tandem/dynamics/kinematics.hpp"

namespace tandem::planner {
namespace {

Eigen::Vector3d vee_of_skew_part(const Eigen::Matrix3d& A) {
  return {A(2, 1) - A(1, 2), A(0, 2) - A(2, 0), A(1, 0) - A(0, 1)};
}

// The revolute joints that turn a frame, root first, so that every entry is an ancestor of the
// later ones: d^2 R / dq_x dq_y = W_x W_y R for x before y (W the skew matrix of the world axis).
// Fixed capacity: the hot path allocates nothing.
struct Chain {
  static constexpr int kCapacity = 64;
  std::array<int, kCapacity> joint;
  std::array<Eigen::Matrix3d, kCapacity> G;  ///< M W_x
  std::array<Eigen::Matrix3d, kCapacity> B;  ///< W_x R_b
  int size = 0;
};

void fill_chain(const dynamics::Model& model, const dynamics::Workspace& ws, int frame,
                const Eigen::Matrix3d& M, const Eigen::Matrix3d& R_b, Chain& c) {
  c.size = 0;
  for (int b = model.frame(frame).body; b >= 0; b = model.parent(b))
    c.size += model.joint(b).type == dynamics::JointType::kRevolute ? 1 : 0;
  if (c.size > Chain::kCapacity)
    throw Error(model.source() + ": frame '" + model.frame(frame).name +
                "' is turned by more than " + std::to_string(Chain::kCapacity) + " joints");
  int i = c.size;
  for (int b = model.frame(frame).body; b >= 0; b = model.parent(b)) {
    const auto& joint = model.joint(b);
    if (joint.type != dynamics::JointType::kRevolute) continue;
    const Eigen::Matrix3d W = dynamics::skew(
        dynamics::world_motion_subspace(joint, ws.oMi[static_cast<size_t>(b)]).tail<3>());
    --i;
    c.joint[static_cast<size_t>(i)] = b;
    c.G[static_cast<size_t>(i)] = M * W;
    c.B[static_cast<size_t>(i)] = W * R_b;
  }
}

// e(E) = vee(E - E^T) / (2 s), s = sqrt(1 + tr E), and its first and second derivatives from
// those of E.
class QuaternionVector {
 public:
  // 1 + tr E >= 0.1 wherever the branch inequality holds; the clamp keeps iterates outside it
  // finite, for Ipopt to move back from.
  explicit QuaternionVector(const Eigen::Matrix3d& E)
      : v_(vee_of_skew_part(E)), s_(std::sqrt(std::max(1.0 + E.trace(), 1e-6))) {}

  Eigen::Vector3d value() const { return v_ * (0.5 / s_); }
  Eigen::Vector3d first(const Eigen::Matrix3d& Ea) const {
    return vee_of_skew_part(Ea) * (0.5 / s_) - v_ * (Ea.trace() / (4.0 * s_ * s_ * s_));
  }
  Eigen::Vector3d second(const Eigen::Matrix3d& Ea, const Eigen::Matrix3d& Eb,
                         const Eigen::Matrix3d& Eab) const {
    const double f = 0.5 / s_, df = -0.5 / (s_ * s_), d2f = 1.0 / (s_ * s_ * s_);
    const double ta = Ea.trace(), tb = Eb.trace();
    const double sa = ta / (2.0 * s_), sb = tb / (2.0 * s_);
    const double sab = Eab.trace() / (2.0 * s_) - ta * tb / (4.0 * s_ * s_ * s_);
    return vee_of_skew_part(Eab) * f +
           (vee_of_skew_part(Ea) * sb + vee_of_skew_part(Eb) * sa) * df +
           v_ * (d2f * sa * sb + df * sab);
  }

 private:
  Eigen::Vector3d v_;
  double s_;
};

// weights . d^2 e + trace_weight d^2 tr E for E = M R_b, with M = C^T R_a^T: chain a turns
// R_a (E_x = -G_x R_b, E_xy = G_y B_x for x before y), chain b turns R_b (E_x = G_x R_b,
// E_xy = G_x B_y), and across them E_xy = -G_x B_y (x in a, y in b).
void add_orientation_hessian(const Eigen::Matrix3d& M, const Eigen::Matrix3d& R_b, const Chain& a,
                             const Chain& b, const Eigen::Vector3d& weights, double trace_weight,
                             Eigen::Ref<Eigen::MatrixXd> H_aa, Eigen::Ref<Eigen::MatrixXd> H_bb,
                             Eigen::Ref<Eigen::MatrixXd> H_ba) {
  const QuaternionVector e(M * R_b);
  auto h = [&](const Eigen::Matrix3d& Ex, const Eigen::Matrix3d& Ey, const Eigen::Matrix3d& Exy) {
    return weights.dot(e.second(Ex, Ey, Exy)) + trace_weight * Exy.trace();
  };
  for (int y = 0; y < b.size; ++y) {
    const auto uy = static_cast<size_t>(y);
    const Eigen::Matrix3d Ey = b.G[uy] * R_b;
    for (int x = 0; x <= y; ++x) {
      const auto ux = static_cast<size_t>(x);
      const double v = h(b.G[ux] * R_b, Ey, b.G[ux] * b.B[uy]);
      H_bb(b.joint[ux], b.joint[uy]) += v;
      if (x != y) H_bb(b.joint[uy], b.joint[ux]) += v;
    }
    for (int x = 0; x < a.size; ++x) {
      const auto ux = static_cast<size_t>(x);
      H_ba(b.joint[uy], a.joint[ux]) += h(-a.G[ux] * R_b, Ey, -a.G[ux] * b.B[uy]);
    }
  }
  for (int y = 0; y < a.size; ++y) {
    const auto uy = static_cast<size_t>(y);
    const Eigen::Matrix3d Ey = -a.G[uy] * R_b;
    for (int x = 0; x <= y; ++x) {
      const auto ux = static_cast<size_t>(x);
      const double v = h(-a.G[ux] * R_b, Ey, a.G[uy] * a.B[ux]);
      H_aa(a.joint[ux], a.joint[uy]) += v;
      if (x != y) H_aa(a.joint[uy], a.joint[ux]) += v;
    }
  }
}

}  // namespace

void pose_error(const dynamics::Model& model, dynamics::Workspace& ws, int frame,
                const dynamics::SE3& target, PoseError& out) {
  const dynamics::SE3 T = dynamics::frame_placement(model, ws, frame);
  const auto& J =
      dynamics::frame_jacobian(model, ws, frame, dynamics::ReferenceFrame::kLocalWorldAligned);
  const Eigen::Matrix3d E = target.R.transpose() * T.R;
  const QuaternionVector e(E);
  out.value.head<3>() = T.p - target.p;
  out.value.segment<3>(3) = e.value();
  out.value[6] = E.trace();
  out.jacobian.resize(7, model.nv());
  out.jacobian.topRows<3>() = J.topRows<3>();
  // dR/dq_j = [w_j]x R, so dE = R_t^T [w_j]x R.
  for (int j = 0; j < model.nv(); ++j) {
    const Eigen::Vector3d w = J.col(j).tail<3>();
    if (w.isZero()) {
      out.jacobian.col(j).tail<4>().setZero();
      continue;
    }
    const Eigen::Matrix3d dE = target.R.transpose() * dynamics::skew(w) * T.R;
    out.jacobian.col(j).segment<3>(3) = e.first(dE);
    out.jacobian(6, j) = dE.trace();
  }
}

void add_pose_error_hessian(const dynamics::Model& model, const dynamics::Workspace& ws, int frame,
                            const dynamics::SE3& target, const Eigen::Matrix<double, 7, 1>& weights,
                            Eigen::Ref<Eigen::MatrixXd> H) {
  dynamics::add_point_hessian(model, ws, frame, Eigen::Vector3d::Zero(), weights.head<3>(), H);
  const dynamics::SE3 T = dynamics::frame_placement(model, ws, frame);
  const Eigen::Matrix3d M = target.R.transpose();
  Chain none, chain;
  fill_chain(model, ws, frame, M, T.R, chain);
  Eigen::MatrixXd empty;
  add_orientation_hessian(M, T.R, none, chain, weights.segment<3>(3), weights[6], empty, H, empty);
}

Eigen::Vector3d relative_orientation_error(const FramePair& f, const Eigen::Matrix3d& C,
                                           Eigen::Ref<Eigen::Matrix3Xd> J_a,
                                           Eigen::Ref<Eigen::Matrix3Xd> J_b) {
  const dynamics::SE3 Ta = dynamics::frame_placement(*f.model_a, *f.ws_a, f.frame_a);
  const dynamics::SE3 Tb = dynamics::frame_placement(*f.model_b, *f.ws_b, f.frame_b);
  const Eigen::Matrix3d M = C.transpose() * Ta.R.transpose();
  const QuaternionVector e(M * Tb.R);
  Chain a, b;
  fill_chain(*f.model_a, *f.ws_a, f.frame_a, M, Tb.R, a);
  fill_chain(*f.model_b, *f.ws_b, f.frame_b, M, Tb.R, b);
  J_a.setZero();
  J_b.setZero();
  for (int x = 0; x < a.size; ++x)
    J_a.col(a.joint[static_cast<size_t>(x)]) = e.first(-a.G[static_cast<size_t>(x)] * Tb.R);
  for (int x = 0; x < b.size; ++x)
    J_b.col(b.joint[static_cast<size_t>(x)]) = e.first(b.G[static_cast<size_t>(x)] * Tb.R);
  return e.value();
}

void add_relative_orientation_hessian(const FramePair& f, const Eigen::Matrix3d& C,
                                      const Eigen::Vector3d& weights,
                                      Eigen::Ref<Eigen::MatrixXd> H_aa,
                                      Eigen::Ref<Eigen::MatrixXd> H_bb,
                                      Eigen::Ref<Eigen::MatrixXd> H_ba) {
  const dynamics::SE3 Ta = dynamics::frame_placement(*f.model_a, *f.ws_a, f.frame_a);
  const dynamics::SE3 Tb = dynamics::frame_placement(*f.model_b, *f.ws_b, f.frame_b);
  const Eigen::Matrix3d M = C.transpose() * Ta.R.transpose();
  Chain a, b;
  fill_chain(*f.model_a, *f.ws_a, f.frame_a, M, Tb.R, a);
  fill_chain(*f.model_b, *f.ws_b, f.frame_b, M, Tb.R, b);
  add_orientation_hessian(M, Tb.R, a, b, weights, 0.0, H_aa, H_bb, H_ba);
}

}  // namespace tandem::planner
