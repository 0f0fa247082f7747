// The two robots as config/robots/spec/robots.yaml specifies them: TCP poses from Tandem's
// forward kinematics against the standard DH product written out here by hand, at q = 0 and at
// random q.
#include <gtest/gtest.h>

#include <random>

#include "tandem/description/robot.hpp"
#include "tandem/dynamics/kinematics.hpp"

namespace tandem::description {
namespace {

using Eigen::Matrix4d;
const std::string kRobots = std::string(TANDEM_SOURCE_DIR) + "/config/robots/";

Matrix4d trans(double x, double y, double z) {
  Matrix4d T = Matrix4d::Identity();
  T.block<3, 1>(0, 3) << x, y, z;
  return T;
}
Matrix4d rot_x(double a) {
  Matrix4d T = Matrix4d::Identity();
  T.block<3, 3>(0, 0) = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return T;
}
Matrix4d rot_z(double a) {
  Matrix4d T = Matrix4d::Identity();
  T.block<3, 3>(0, 0) = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

struct Dh {
  double d[6], a[6];
};
constexpr double kPi = 3.14159265358979323846;
constexpr double kAlpha[6] = {kPi / 2, 0, 0, kPi / 2, -kPi / 2, 0};
constexpr Dh kUr5e = {{0.1625, 0, 0, 0.1333, 0.0997, 0.0996}, {0, -0.425, -0.3922, 0, 0, 0}};
constexpr Dh kUr3e = {{0.15185, 0, 0, 0.13105, 0.08535, 0.0921}, {0, -0.24355, -0.2132, 0, 0, 0}};

// Standard DH: T_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i); the TCP is 0.10 m beyond the flange.
Matrix4d arm_to_tcp(const Dh& dh, const double* theta) {
  Matrix4d T = Matrix4d::Identity();
  for (int i = 0; i < 6; ++i)
    T = T * rot_z(theta[i]) * trans(0, 0, dh.d[i]) * trans(dh.a[i], 0, 0) * rot_x(kAlpha[i]);
  return T * trans(0, 0, 0.10);
}

void expect_pose(const RobotDescription& robot, const Eigen::VectorXd& q, const std::string& tcp,
                 const Matrix4d& expected) {
  dynamics::Workspace ws(*robot.model);
  dynamics::forward_kinematics(*robot.model, ws, q);
  const dynamics::SE3 T = dynamics::frame_placement(*robot.model, ws, robot.model->frame_id(tcp));
  EXPECT_LT((T.p - expected.block<3, 1>(0, 3)).norm(), 1e-12) << tcp << " at q = " << q.transpose();
  EXPECT_LT((T.R - expected.block<3, 3>(0, 0)).norm(), 1e-12) << tcp;
}

Eigen::VectorXd joint_values(const dynamics::Model& model, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::VectorXd q(model.nq());
  for (int j = 0; j < model.nq(); ++j) {
    const auto& joint = model.joint(j);
    const double lo = std::max(joint.lower, -3.0), hi = std::min(joint.upper, 3.0);
    q[j] = lo + (hi - lo) * u(rng);
  }
  return q;
}

TEST(RobotModels, RobotATcpFromDhTable) {
  const auto robot = load_robot_description(kRobots + "robot_a.yaml");
  const auto& m = *robot.model;
  const double zero[6] = {0, 0, 0, 0, 0, 0};
  // q = 0: platform at the origin, lift down, the arm mounted at (0.20, 0, 0.50) on the platform.
  expect_pose(robot, Eigen::VectorXd::Zero(10), "tool0_a",
              trans(0.2, 0, 0.5) * arm_to_tcp(kUr5e, zero));
  std::mt19937 rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = joint_values(m, rng);
    const double theta[6] = {q[m.joint_id("shoulder_pan")], q[m.joint_id("shoulder_lift")],
                             q[m.joint_id("elbow")],        q[m.joint_id("wrist_1")],
                             q[m.joint_id("wrist_2")],      q[m.joint_id("wrist_3")]};
    const Matrix4d base = trans(q[m.joint_id("base_x")], q[m.joint_id("base_y")], 0) *
                          rot_z(q[m.joint_id("base_yaw")]);
    expect_pose(robot, q, "tool0_a",
                base * trans(0.2, 0, 0.5 + q[m.joint_id("lift")]) * arm_to_tcp(kUr5e, theta));
  }
}

TEST(RobotModels, RobotBTcpsFromDhTable) {
  const auto robot = load_robot_description(kRobots + "robot_b.yaml");
  const auto& m = *robot.model;
  // Arm bases at (0.15, +-0.20, 0.50), rolled outward by 45 degrees: the left base's z axis tilts
  // towards +y, i.e. a rotation of -45 degrees about x.
  const Matrix4d left_mount = trans(0.15, 0.2, 0.5) * rot_x(-kPi / 4);
  const Matrix4d right_mount = trans(0.15, -0.2, 0.5) * rot_x(kPi / 4);
  const double zero[6] = {0, 0, 0, 0, 0, 0};
  expect_pose(robot, Eigen::VectorXd::Zero(15), "tool0_left", left_mount * arm_to_tcp(kUr3e, zero));
  expect_pose(robot, Eigen::VectorXd::Zero(15), "tool0_right",
              right_mount * arm_to_tcp(kUr3e, zero));
  std::mt19937 rng(2);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = joint_values(m, rng);
    const Matrix4d base = trans(q[m.joint_id("base_x")], q[m.joint_id("base_y")], 0) *
                          rot_z(q[m.joint_id("base_yaw")]);
    for (const std::string side : {"left", "right"}) {
      double theta[6];
      const char* names[6] = {"shoulder_pan", "shoulder_lift", "elbow",
                              "wrist_1",      "wrist_2",       "wrist_3"};
      for (int i = 0; i < 6; ++i) theta[i] = q[m.joint_id(side + "_" + names[i])];
      expect_pose(robot, q, "tool0_" + side,
                  base * (side == "left" ? left_mount : right_mount) * arm_to_tcp(kUr3e, theta));
    }
  }
}

TEST(RobotModels, LimitsFromRobotsMd) {
  const auto a = load_robot_description(kRobots + "robot_a.yaml");
  const auto& lift = a.model->joint(a.model->joint_id("lift"));
  EXPECT_DOUBLE_EQ(lift.lower, 0.0);
  EXPECT_DOUBLE_EQ(lift.upper, 0.6);
  EXPECT_DOUBLE_EQ(lift.velocity_limit, 0.3);
  EXPECT_DOUBLE_EQ(lift.effort_limit, 1000.0);
  EXPECT_DOUBLE_EQ(a.model->joint(a.model->joint_id("wrist_1")).effort_limit, 28.0);
  const auto b = load_robot_description(kRobots + "robot_b.yaml");
  EXPECT_DOUBLE_EQ(b.model->joint(b.model->joint_id("right_elbow")).effort_limit, 28.0);
  EXPECT_DOUBLE_EQ(b.model->joint(b.model->joint_id("right_wrist_3")).velocity_limit, 6.28);
  // UR5e arm 17.7 kg + lift 10 kg + platform 80 kg + wheels 4 x 2 kg (tools/make_robots.py).
  EXPECT_NEAR(a.model->total_mass(), 3.761 + 8.058 + 2.846 + 1.37 + 1.3 + 0.365 + 10 + 88, 1e-9);
}

}  // namespace
}  // namespace tandem::description
