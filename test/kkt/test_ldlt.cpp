// SparseLdlt against dense Eigen on KKT matrices like Ipopt's: [H + S, J^T; J, -c I], with H
// indefinite, zero or tiny c (equality rows of zero diagonal), random sparsity. The solution
// must solve the system and the inertia must be the eigenvalues' signs.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <random>

#include "allocation_probe.hpp"
#include "tandem/kkt/ldlt.hpp"

namespace tandem::kkt {
namespace {

struct Kkt {
  Eigen::MatrixXd dense;
  std::vector<int> rows, cols;
  std::vector<double> values;
};

// The upper triangle of A with every diagonal entry (Ipopt gives them all).
Kkt entries(const Eigen::MatrixXd& A) {
  Kkt kkt;
  kkt.dense = A;
  for (int j = 0; j < A.cols(); ++j)
    for (int i = 0; i <= j; ++i)
      if (i == j || A(i, j) != 0.0) {
        kkt.rows.push_back(i);
        kkt.cols.push_back(j);
        kkt.values.push_back(A(i, j));
      }
  return kkt;
}

// n primal rows, m constraint rows; each primal couples to a few others, each constraint to a
// few primals. `delta` is added to the primal diagonal and `-c` to the constraint diagonal.
Kkt random_kkt(int n, int m, double delta, double c, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> primal(0, n - 1);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n + m, n + m);
  for (int i = 0; i < n; ++i) {
    A(i, i) += u(rng) + delta;  // indefinite Hessian diagonal
    for (int k = 0; k < 2; ++k) {
      const int j = primal(rng);
      if (j == i) continue;
      const double v = 0.5 * u(rng);
      A(i, j) += v;
      A(j, i) += v;
    }
  }
  for (int r = 0; r < m; ++r) {
    for (int k = 0; k < 3; ++k) {
      const int j = primal(rng);
      const double v = u(rng);
      A(n + r, j) += v;
      A(j, n + r) += v;
    }
    A(n + r, n + r) = -c;
  }
  const Kkt kkt = entries(A);  // shuffled below
  std::vector<size_t> perm(kkt.rows.size());
  for (size_t e = 0; e < perm.size(); ++e) perm[e] = e;
  std::shuffle(perm.begin(), perm.end(), rng);
  Kkt shuffled = kkt;
  for (size_t e = 0; e < perm.size(); ++e) {
    shuffled.rows[e] = kkt.rows[perm[e]];
    shuffled.cols[e] = kkt.cols[perm[e]];
    shuffled.values[e] = kkt.values[perm[e]];
  }
  return shuffled;
}

class Kkts : public ::testing::TestWithParam<std::tuple<double, double>> {};

TEST_P(Kkts, SolvesAndCountsTheInertia) {
  const auto [delta, c] = GetParam();
  int checked = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const int n = 30 + static_cast<int>(seed) * 7, m = n / 2;
    const Kkt kkt = random_kkt(n, m, delta, c, seed);
    const Eigen::VectorXd eig =
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(kkt.dense).eigenvalues();
    // Well away from singular: the inertia is then well defined, and the solve meaningful.
    if (eig.cwiseAbs().minCoeff() < 1e-6) continue;
    ++checked;
    SparseLdlt ldlt;
    ldlt.analyse(n + m, kkt.rows, kkt.cols);
    const Inertia inertia = ldlt.factor(kkt.values.data());
    EXPECT_EQ(inertia.negative, (eig.array() < 0).count()) << "seed " << seed;
    EXPECT_EQ(inertia.positive, (eig.array() > 0).count()) << "seed " << seed;
    Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n + m, -1.0, 2.0);
    Eigen::VectorXd x = b;
    ldlt.solve(x.data());
    // Static pivoting factorizes a nearby matrix: the residual is small, not zero, and one
    // step of refinement (what Ipopt does when it is not small enough) makes it so.
    const double cond = eig.cwiseAbs().maxCoeff() / eig.cwiseAbs().minCoeff();
    Eigen::VectorXd r = b - kkt.dense * x;
    Eigen::VectorXd dx = r;
    ldlt.solve(dx.data());
    x += dx;
    r = b - kkt.dense * x;
    EXPECT_LT(r.norm() / b.norm(), 1e-12 * cond)
        << "seed " << seed << ", " << inertia.perturbed << " pivots perturbed";
    // Refactorizing new values on the same pattern (Ipopt's every iteration).
    std::vector<double> scaled = kkt.values;
    for (double& v : scaled) v *= 2.0;
    ldlt.factor(scaled.data());
    Eigen::VectorXd y = b;
    ldlt.solve(y.data());
    EXPECT_LT((2.0 * kkt.dense * y - b).norm() / b.norm(), 1e-6 * cond) << "seed " << seed;
  }
  EXPECT_GE(checked, 15);
}

// Regularized (delta > 0, c > 0: quasi-definite), equality rows of zero diagonal, and the
// Hessian left indefinite.
INSTANTIATE_TEST_SUITE_P(Regularizations, Kkts,
                         ::testing::Values(std::make_tuple(2.0, 1e-8), std::make_tuple(2.0, 0.0),
                                           std::make_tuple(0.0, 0.0)));

// Large enough that the ordering is nested dissection and the fronts go to the blocked kernels
// (random couplings fill in: ~10^7 operations).
TEST(SparseLdlt, LargeFrontsSolveAndCountTheInertia) {
  const int n = 500, m = 250;
  const Kkt kkt = random_kkt(n, m, 0.5, 0.0, 7);
  const Eigen::VectorXd eig =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(kkt.dense).eigenvalues();
  ASSERT_GT(eig.cwiseAbs().minCoeff(), 1e-8);
  SparseLdlt ldlt;
  ldlt.analyse(n + m, kkt.rows, kkt.cols);
  const Inertia inertia = ldlt.factor(kkt.values.data());
  EXPECT_EQ(inertia.negative, (eig.array() < 0).count());
  EXPECT_EQ(inertia.positive, (eig.array() > 0).count());
  EXPECT_GT(ldlt.factor_nonzeros(), 10 * static_cast<long>(kkt.rows.size()));  // it did fill in
  Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n + m, -1.0, 2.0), x = b;
  // Ipopt's every iteration after the first: refactorize and solve, allocating nothing.
  const long allocations = testing::allocation_count();
  ldlt.factor(kkt.values.data());
  ldlt.solve(x.data());
  EXPECT_EQ(testing::allocation_count(), allocations);
  const double cond = eig.cwiseAbs().maxCoeff() / eig.cwiseAbs().minCoeff();
  EXPECT_LT((b - kkt.dense * x).norm() / b.norm(), 1e-13 * cond) << inertia.perturbed;
}

// Shaped like the OCP's: a chain of time steps (each step's variables coupled among themselves,
// its constraints to this step's and the next's variables), one variable coupled to every
// constraint (the free final time), and a second chain not connected to the first; with each
// ordering (nested dissection meets a dense node and two components). The Hessian is diagonally
// dominant and the constraints independent: as many positive eigenvalues as variables, negative as
// constraints.
TEST(SparseLdlt, ChainsOfTimeStepsSolveAndCountTheInertia) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int steps = 100, vars = 16, cons = 10, chains = 2;
  const int step = vars + cons, chain = steps * step, n = chains * chain + 1, time = n - 1;
  std::vector<int> rows, cols;
  std::vector<double> values;
  const auto add = [&](int i, int j, double v) {  // i <= j
    rows.push_back(i);
    cols.push_back(j);
    values.push_back(v);
  };
  add(time, time, 1.0);
  for (int c = 0; c < chains; ++c)
    for (int k = 0; k < steps; ++k) {
      const int v0 = c * chain + k * step, c0 = v0 + vars;
      for (int i = 0; i < vars; ++i) {
        add(v0 + i, v0 + i, 2.0 + u(rng));
        for (int j = 0; j < i; ++j)
          if (u(rng) > 0.3) add(v0 + j, v0 + i, 0.05 * u(rng));
      }
      for (int r = 0; r < cons; ++r) {
        add(c0 + r, c0 + r, 0.0);
        add(v0 + r, c0 + r, 1.0 + u(rng) * 0.5);  // independent rows
        for (int i = 0; i < vars; ++i) {
          if (i != r && u(rng) > 0.5) add(v0 + i, c0 + r, 0.3 * u(rng));
          if (k + 1 < steps && u(rng) > 0.7) add(c0 + r, v0 + step + i, 0.3 * u(rng));
        }
        if (c == 0) add(c0 + r, time, 0.1 * u(rng));
      }
    }
  std::vector<Eigen::Triplet<double>> triplets;
  for (size_t e = 0; e < rows.size(); ++e) triplets.emplace_back(rows[e], cols[e], values[e]);
  Eigen::SparseMatrix<double> upper(n, n);
  upper.setFromTriplets(triplets.begin(), triplets.end());
  for (const Ordering ordering :
       {Ordering::kFewerOperations, Ordering::kMinimumDegree, Ordering::kNestedDissection}) {
    SparseLdlt ldlt;
    ldlt.ordering = ordering;
    ldlt.analyse(n, rows, cols);
    const Inertia inertia = ldlt.factor(values.data());
    EXPECT_EQ(inertia.positive, chains * steps * vars + 1);
    EXPECT_EQ(inertia.negative, chains * steps * cons);
    Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0), x = b;
    ldlt.solve(x.data());
    const Eigen::VectorXd r = b - upper.selfadjointView<Eigen::Upper>() * x;
    EXPECT_LT(r.norm() / b.norm(), 1e-10) << inertia.perturbed;  // ~n eps times a growth of 10
  }
}

// A constraint row of zero diagonal whose variable has a tiny Hessian entry: on its own either
// is a zero pivot; together they are a 2x2 pivot, and nothing is perturbed.
TEST(SparseLdlt, PairsAZeroDiagonalRowWithItsVariable) {
  // [1e-14 1; 1 0] coupled to a well-conditioned rest.
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(4, 4);
  A << 1e-14, 1.0, 0.3, 0.0,  //
      1.0, 0.0, 0.0, 0.5,     //
      0.3, 0.0, 2.0, 0.1,     //
      0.0, 0.5, 0.1, -1.0;
  const Kkt kkt = entries(A);
  SparseLdlt ldlt;
  ldlt.analyse(4, kkt.rows, kkt.cols);
  const Inertia inertia = ldlt.factor(kkt.values.data());
  const Eigen::VectorXd eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(A).eigenvalues();
  EXPECT_EQ(inertia.perturbed, 0);
  EXPECT_EQ(inertia.negative, (eig.array() < 0).count());
  Eigen::VectorXd b(4), x(4);
  b << 1.0, -2.0, 0.5, 3.0;
  x = b;
  ldlt.solve(x.data());
  EXPECT_LT((A * x - b).norm(), 1e-12);
}

// Two equal constraint rows (a Jacobian of lower rank): a zero pivot that no pairing removes,
// reported as perturbed (what tells Ipopt the matrix is singular).
TEST(SparseLdlt, ReportsTheZeroPivotOfARankDeficientJacobian) {
  Kkt kkt = random_kkt(20, 6, 2.0, 0.0, 3);
  // Row 20 + 5 repeats row 20 + 4: the same couplings and values.
  const int a = 24, b = 25;
  std::vector<int> rows, cols;
  std::vector<double> values;
  for (size_t e = 0; e < kkt.rows.size(); ++e) {
    const int r = kkt.rows[e], c = kkt.cols[e];
    if (r == b || c == b) continue;
    rows.push_back(r);
    cols.push_back(c);
    values.push_back(kkt.values[e]);
    const int other = r == a ? c : c == a ? r : -1;
    if (other != -1 && other != a) {
      rows.push_back(b);
      cols.push_back(other);
      values.push_back(kkt.values[e]);
    }
  }
  rows.push_back(b);
  cols.push_back(b);
  values.push_back(0.0);
  SparseLdlt ldlt;
  ldlt.analyse(26, rows, cols);
  EXPECT_GT(ldlt.factor(values.data()).perturbed, 0);
}

TEST(SparseLdlt, RefusesEntriesOutsideTheMatrix) {
  SparseLdlt ldlt;
  EXPECT_THROW(ldlt.analyse(2, {0, 2}, {0, 1}), std::invalid_argument);
  EXPECT_THROW(ldlt.analyse(2, {0}, {0, 1}), std::invalid_argument);
}

}  // namespace
}  // namespace tandem::kkt
