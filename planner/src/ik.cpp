#include "tandem/planner/ik.hpp"

#include <Eigen/Cholesky>
#include <random>

#include "tandem/dynamics/check.hpp"
#include "tandem/dynamics/kinematics.hpp"

namespace tandem::planner {

Eigen::Vector3d rotation_error(const Eigen::Matrix3d& R, const Eigen::Matrix3d& R_target) {
  const Eigen::AngleAxisd aa(R_target * R.transpose());
  return aa.angle() * aa.axis();
}

namespace {

struct Attempt {
  Eigen::VectorXd q;
  double position_error = 0.0, orientation_error = 0.0;
  int iterations = 0;
};

// Stacked 6-per-target error and Jacobian at q.
void residual(const dynamics::Model& model, dynamics::Workspace& ws,
              const std::vector<FrameTarget>& targets, const Eigen::VectorXd& q, Eigen::VectorXd& e,
              Eigen::MatrixXd& J, double& pos_err, double& rot_err) {
  dynamics::forward_kinematics(model, ws, q);
  pos_err = rot_err = 0.0;
  for (size_t t = 0; t < targets.size(); ++t) {
    const dynamics::SE3 T = dynamics::frame_placement(model, ws, targets[t].frame);
    const auto r = static_cast<Eigen::Index>(6 * t);
    e.segment<3>(r) = targets[t].pose.p - T.p;
    e.segment<3>(r + 3) =
        targets[t].orientation ? rotation_error(T.R, targets[t].pose.R) : Eigen::Vector3d::Zero();
    pos_err = std::max(pos_err, e.segment<3>(r).norm());
    rot_err = std::max(rot_err, e.segment<3>(r + 3).norm());
    J.middleRows<6>(r) = dynamics::frame_jacobian(model, ws, targets[t].frame,
                                                  dynamics::ReferenceFrame::kLocalWorldAligned);
    if (!targets[t].orientation) J.middleRows<3>(r + 3).setZero();
  }
}

Attempt run(const dynamics::Model& model, dynamics::Workspace& ws,
            const std::vector<FrameTarget>& targets, Eigen::VectorXd q, const IkOptions& o) {
  const auto m = static_cast<Eigen::Index>(6 * targets.size());
  Eigen::VectorXd e(m);
  Eigen::MatrixXd J(m, model.nv());
  const Eigen::VectorXd lo = model.lower_limits(), hi = model.upper_limits();
  Attempt a;
  for (a.iterations = 0; a.iterations < o.max_iterations; ++a.iterations) {
    residual(model, ws, targets, q, e, J, a.position_error, a.orientation_error);
    if (a.position_error < o.position_tolerance && a.orientation_error < o.orientation_tolerance)
      break;
    // Levenberg-Marquardt step in joint space: (J^T J + lambda W) dq = J^T e; for a redundant
    // robot it tends to the W-weighted least-norm step.
    Eigen::MatrixXd A = J.transpose() * J;
    if (o.joint_weights.size() == model.nv())
      A.diagonal() += o.damping * o.joint_weights;
    else
      A.diagonal().array() += o.damping;
    Eigen::VectorXd dq = A.ldlt().solve(J.transpose() * e);
    const double step = dq.lpNorm<Eigen::Infinity>();
    if (step > 0.5) dq *= 0.5 / step;  // trust region: linearisation holds for small steps
    q = (q + dq).cwiseMax(lo).cwiseMin(hi);
  }
  residual(model, ws, targets, q, e, J, a.position_error, a.orientation_error);
  a.q = q;
  return a;
}

}  // namespace

IkResult solve_ik(const dynamics::Model& model, dynamics::Workspace& ws,
                  const std::vector<FrameTarget>& targets, const Eigen::VectorXd& q_seed,
                  const IkOptions& options) {
  check_size("solve_ik", "q_seed", q_seed.size(), model.nq());
  if (targets.empty()) throw Error("solve_ik: no target");
  std::mt19937 rng(options.seed);
  const Eigen::VectorXd lo = model.lower_limits(), hi = model.upper_limits();
  IkResult best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int attempt = 0; attempt <= options.restarts; ++attempt) {
    Eigen::VectorXd seed = q_seed;
    if (attempt > 0) {
      // Random restarts near the seed: a base that walks far away is rarely the wanted answer.
      std::uniform_real_distribution<double> u(-1.0, 1.0);
      for (int j = 0; j < model.nq(); ++j) {
        const double span = std::min(hi[j] - lo[j], 2.0 * M_PI);
        seed[j] = q_seed[j] + 0.5 * span * u(rng);
      }
      seed = seed.cwiseMax(lo).cwiseMin(hi);
    }
    const Attempt a = run(model, ws, targets, seed.cwiseMax(lo).cwiseMin(hi), options);
    best.iterations += a.iterations;
    const double cost = a.position_error + a.orientation_error;
    if (cost < best_cost) {
      best_cost = cost;
      best.q = a.q;
      best.position_error = a.position_error;
      best.orientation_error = a.orientation_error;
    }
    if (a.position_error < options.position_tolerance &&
        a.orientation_error < options.orientation_tolerance) {
      best.converged = true;
      break;
    }
  }
  return best;
}

}  // namespace tandem::planner
