#pragma once
// Shared by the dynamics tests: the models they run on and seeded random states.
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "tandem/dynamics/urdf.hpp"

namespace tandem::dynamics::test {

inline std::vector<std::string> robot_urdfs() {
  return {std::string(TANDEM_SOURCE_DIR) + "/config/robots/robot_a.urdf",
          std::string(TANDEM_SOURCE_DIR) + "/config/robots/robot_b.urdf"};
}

/// A random vector with entries in [-scale, scale] (positions clipped to the joint limits).
inline Eigen::VectorXd random_vector(std::mt19937& rng, int n, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return Eigen::VectorXd::NullaryExpr(n, [&] { return u(rng); });
}

inline Eigen::VectorXd random_q(const Model& model, std::mt19937& rng) {
  Eigen::VectorXd q = random_vector(rng, model.nq(), 2.0);
  return q.cwiseMax(model.lower_limits()).cwiseMin(model.upper_limits());
}

}  // namespace tandem::dynamics::test
