// Sphere distances of the robots' collision models: values against a direct computation,
// gradients and Hessians against central finite differences, for self and inter-robot pairs.
#include <gtest/gtest.h>

#include "tandem/dynamics/collision.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "test_util.hpp"

namespace tandem::dynamics {
namespace {

// Two spheres on the last and the first moving body of a model, off-centre so that every joint
// between them moves the distance.
struct Pair {
  SphereGroup ga, gb;
  SphereRef a() const { return {&ga, 0}; }
  SphereRef b() const { return {&gb, 0}; }
};
Pair make_pair(const Model& model) {
  Pair p;
  p.ga = {"tip", static_cast<int>(model.frames().size()) - 1, {{{0.05, 0.02, 0.1}, 0.05}}};
  p.gb = {"base", model.frame_id(model.frames()[1].name), {{{0.1, -0.2, 0.3}, 0.2}}};
  return p;
}

class Collision : public ::testing::TestWithParam<std::string> {};

TEST_P(Collision, DistanceGradientAndHessian) {
  const auto model = build_model_from_urdf_file(GetParam());
  Workspace ws(*model);
  const int n = model->nv();
  const Pair pair = make_pair(*model);
  std::mt19937 rng(23);
  const double h = 1e-6;
  Eigen::VectorXd g(n), gp(n), gm(n);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = test::random_q(*model, rng);
    forward_kinematics(*model, ws, q);
    const double d = sphere_distance(*model, ws, pair.a(), pair.b(), g);
    const Eigen::Vector3d ca = sphere_center(*model, ws, pair.a());
    const Eigen::Vector3d cb = sphere_center(*model, ws, pair.b());
    EXPECT_NEAR(d, (ca - cb).norm() - 0.25, 1e-14);
    EXPECT_NEAR(sphere_distance(*model, ws, pair.a(), *model, ws, pair.b()), d, 1e-14);
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n), fdH(n, n);
    add_sphere_distance_hessian(*model, ws, pair.a(), pair.b(), 2.0, H);
    for (int j = 0; j < n; ++j) {
      Eigen::VectorXd qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      forward_kinematics(*model, ws, qp);
      const double dp = sphere_distance(*model, ws, pair.a(), pair.b(), gp);
      forward_kinematics(*model, ws, qm);
      const double dm = sphere_distance(*model, ws, pair.a(), pair.b(), gm);
      EXPECT_NEAR(g[j], (dp - dm) / (2 * h), 1e-6 * (1.0 + g.norm())) << model->joint(j).name;
      fdH.col(j) = 2.0 * (gp - gm) / (2 * h);
    }
    EXPECT_LT((H - fdH).norm(), 1e-5 * (1.0 + H.norm()));
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, Collision, ::testing::ValuesIn(test::robot_urdfs()));

TEST(Collision, InterRobotGradients) {
  const auto urdfs = test::robot_urdfs();
  const auto ma = build_model_from_urdf_file(urdfs[0]);
  const auto mb = build_model_from_urdf_file(urdfs[1]);
  Workspace wa(*ma), wb(*mb);
  const Pair pa = make_pair(*ma), pb = make_pair(*mb);
  std::mt19937 rng(29);
  const double h = 1e-6;
  Eigen::VectorXd ga(ma->nv()), gb(mb->nv()), ta(ma->nv()), tb(mb->nv());
  Eigen::VectorXd qa = test::random_q(*ma, rng), qb = test::random_q(*mb, rng);
  qb[0] += 2.0;  // robot B stands 2 m further along x
  forward_kinematics(*ma, wa, qa);
  forward_kinematics(*mb, wb, qb);
  EXPECT_NEAR(sphere_distance(*ma, wa, pa.a(), *mb, wb, pb.a()),
              sphere_distance(*ma, wa, pa.a(), *mb, wb, pb.a(), ga, gb), 1e-14);
  auto distance = [&](const Eigen::VectorXd& xa, const Eigen::VectorXd& xb) {
    forward_kinematics(*ma, wa, xa);
    forward_kinematics(*mb, wb, xb);
    return sphere_distance(*ma, wa, pa.a(), *mb, wb, pb.a(), ta, tb);
  };
  for (int j = 0; j < ma->nv(); ++j) {
    Eigen::VectorXd p = qa, m = qa;
    p[j] += h;
    m[j] -= h;
    EXPECT_NEAR(ga[j], (distance(p, qb) - distance(m, qb)) / (2 * h), 1e-7);
  }
  for (int j = 0; j < mb->nv(); ++j) {
    Eigen::VectorXd p = qb, m = qb;
    p[j] += h;
    m[j] -= h;
    EXPECT_NEAR(gb[j], (distance(qa, p) - distance(qa, m)) / (2 * h), 1e-7);
  }
  // Second derivatives: the blocks against finite differences of both gradients.
  const int na = ma->nv(), nb = mb->nv();
  Eigen::MatrixXd Haa = Eigen::MatrixXd::Zero(na, na), Hbb = Eigen::MatrixXd::Zero(nb, nb),
                  Hba = Eigen::MatrixXd::Zero(nb, na);
  forward_kinematics(*ma, wa, qa);
  forward_kinematics(*mb, wb, qb);
  add_sphere_distance_hessian(*ma, wa, pa.a(), *mb, wb, pb.a(), 1.5, Haa, Hbb, Hba);
  auto gradients = [&](const Eigen::VectorXd& xa, const Eigen::VectorXd& xb) {
    distance(xa, xb);
    Eigen::VectorXd both(na + nb);
    both << ta, tb;
    return both;
  };
  Eigen::MatrixXd fd(na + nb, na + nb);
  for (int j = 0; j < na + nb; ++j) {
    Eigen::VectorXd ap = qa, am = qa, bp = qb, bm = qb;
    if (j < na) {
      ap[j] += h;
      am[j] -= h;
    } else {
      bp[j - na] += h;
      bm[j - na] -= h;
    }
    fd.col(j) = 1.5 * (gradients(ap, bp) - gradients(am, bm)) / (2 * h);
  }
  EXPECT_LT((Haa - fd.topLeftCorner(na, na)).norm(), 1e-5 * (1 + Haa.norm()));
  EXPECT_LT((Hbb - fd.bottomRightCorner(nb, nb)).norm(), 1e-5 * (1 + Hbb.norm()));
  EXPECT_LT((Hba - fd.bottomLeftCorner(nb, na)).norm(), 1e-5 * (1 + Hba.norm()));
}

}  // namespace
}  // namespace tandem::dynamics
