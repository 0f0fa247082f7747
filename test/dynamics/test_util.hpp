#pragma once
// Shared by the dynamics tests: the models they run on, seeded random states and finite
// differences.
#include <gtest/gtest.h>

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

/// The test-only models of test/data/urdf (a fixed-base 7-DOF arm).
inline std::vector<std::string> data_urdfs() {
  return {std::string(TANDEM_SOURCE_DIR) + "/test/data/urdf/arm7.urdf"};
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

// Central differences of f along each unit direction of x; the step balances truncation (h^2)
// against round-off amplified by ill-conditioned mass matrices (light wrists).
template <typename F>
Eigen::MatrixXd finite_differences(const Eigen::VectorXd& x, F f) {
  const double h = 1e-5;
  Eigen::MatrixXd D(f(x).size(), x.size());
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    Eigen::VectorXd xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    D.col(j) = (f(xp) - f(xm)) / (2 * h);
  }
  return D;
}

inline void expect_close(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const char* what) {
  EXPECT_LT((A - B).norm(), 1e-6 * (1.0 + B.norm())) << what << "\nanalytic\n"
                                                     << A << "\nfinite differences\n"
                                                     << B;
}

}  // namespace tandem::dynamics::test
