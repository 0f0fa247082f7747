#include "tandem/dynamics/hybrid_dynamics.hpp"

#include "tandem/dynamics/aba.hpp"
#include "tandem/dynamics/check.hpp"
#include "tandem/dynamics/rnea.hpp"

namespace tandem::dynamics {

namespace internal {

void check_hybrid_arguments(const char* function, const Model& model, const HybridSplit& split,
                            long q, long qd, long u) {
  check_size(function, "split", split.nv(), model.nv());
  check_size(function, "q", q, model.nq());
  check_size(function, "qd", qd, model.nv());
  check_size(function, "u", u, model.nv());
}

}  // namespace internal

const Eigen::VectorXd& hybrid_dynamics(const Model& model, Workspace& ws, const HybridSplit& split,
                                       const Eigen::Ref<const Eigen::VectorXd>& q,
                                       const Eigen::Ref<const Eigen::VectorXd>& qd,
                                       const Eigen::Ref<const Eigen::VectorXd>& u,
                                       std::span<const FrameWrench> wrenches) {
  internal::check_hybrid_arguments("hybrid_dynamics", model, split, q.size(), qd.size(), u.size());
  return internal::articulated_body(model, ws, q, qd, u, &split, wrenches);
}

const Eigen::VectorXd& hybrid_inverse_dynamics(const Model& model, Workspace& ws,
                                               const HybridSplit& split,
                                               const Eigen::Ref<const Eigen::VectorXd>& q,
                                               const Eigen::Ref<const Eigen::VectorXd>& qd,
                                               const Eigen::Ref<const Eigen::VectorXd>& qdd,
                                               std::span<const FrameWrench> wrenches) {
  check_size("hybrid_inverse_dynamics", "split", split.nv(), model.nv());
  rnea(model, ws, q, qd, qdd, wrenches);  // checks the other sizes
  for (int i = 0; i < model.nv(); ++i) ws.control[i] = split.is_platform(i) ? qdd[i] : ws.tau[i];
  return ws.control;
}

}  // namespace tandem::dynamics
