// Building models from URDF: the structure that comes out, and every bad input with its message.
#include <gtest/gtest.h>

#include "tandem/dynamics/error.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "test_util.hpp"

namespace tandem::dynamics {
namespace {

std::string robot(const std::string& links, const std::string& joints) {
  return "<robot name='t'>" + links + joints + "</robot>";
}
std::string link(const std::string& name, double mass = 1.0,
                 const std::string& inertia = "ixx='0.1' iyy='0.1' izz='0.1'") {
  return "<link name='" + name + "'><inertial><mass value='" + std::to_string(mass) +
         "'/><inertia " + inertia + " ixy='0' ixz='0' iyz='0'/></inertial></link>";
}
std::string joint(const std::string& name, const std::string& type, const std::string& parent,
                  const std::string& child, const std::string& extra = "") {
  return "<joint name='" + name + "' type='" + type + "'><parent link='" + parent +
         "'/><child link='" + child + "'/><origin xyz='0 0 0.5'/><axis xyz='0 0 1'/>" +
         "<limit lower='-1' upper='1' velocity='2' effort='3'/>" + extra + "</joint>";
}

void expect_error(const std::string& xml, const std::string& fragment) {
  try {
    build_model_from_urdf_string(xml, "test.urdf");
    FAIL() << "expected an error containing '" << fragment << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("test.urdf"), std::string::npos) << e.what();
  }
}

TEST(Urdf, ChainWithFixedJointIsMergedAndKeepsFrames) {
  const auto model = build_model_from_urdf_string(
      robot("<link name='world'/>" + link("a") + link("b", 2.0) + link("tip", 0.5),
            joint("j1", "revolute", "world", "a") + joint("j2", "prismatic", "a", "b") +
                joint("fix", "fixed", "b", "tip")));
  ASSERT_EQ(model->nq(), 2);
  EXPECT_EQ(model->joint(0).name, "j1");
  EXPECT_EQ(model->joint(1).type, JointType::kPrismatic);
  EXPECT_EQ(model->joint(1).parent, 0);
  EXPECT_DOUBLE_EQ(model->inertias()[1].mass, 2.5);  // tip merged into b
  // Merged centre of mass: b at its origin, tip 0.5 m above.
  EXPECT_NEAR(model->inertias()[1].com.z(), 0.5 * 0.5 / 2.5, 1e-15);
  const int tip = model->frame_id("tip");
  EXPECT_EQ(model->frame(tip).body, 1);
  EXPECT_DOUBLE_EQ(model->frame(tip).placement.p.z(), 0.5);
  EXPECT_DOUBLE_EQ(model->joint(0).lower, -1.0);
  EXPECT_DOUBLE_EQ(model->joint(0).upper, 1.0);
  EXPECT_DOUBLE_EQ(model->joint(0).velocity_limit, 2.0);
  EXPECT_DOUBLE_EQ(model->joint(0).effort_limit, 3.0);
  EXPECT_EQ(model->subtree_end(0), 2);
}

TEST(Urdf, BranchesAreDepthFirst) {
  const auto model = build_model_from_urdf_string(
      robot("<link name='world'/>" + link("base") + link("l1") + link("l2") + link("r1"),
            joint("base_j", "revolute", "world", "base") + joint("l_j1", "revolute", "base", "l1") +
                joint("l_j2", "revolute", "l1", "l2") + joint("r_j1", "revolute", "base", "r1")));
  ASSERT_EQ(model->nq(), 4);
  for (int i = 0; i < model->nq(); ++i) EXPECT_LT(model->joint(i).parent, i);
  EXPECT_EQ(model->subtree_end(0), 4);
  const int l1 = model->joint_id("l_j1");
  EXPECT_EQ(model->subtree_end(l1), l1 + 2);
}

TEST(Urdf, PlanarJointBecomesXYYaw) {
  const auto model = build_model_from_urdf_string(
      robot("<link name='world'/>" + link("base"),
            "<joint name='p' type='planar'><parent link='world'/><child link='base'/>"
            "<axis xyz='0 0 1'/></joint>"));
  ASSERT_EQ(model->nq(), 3);
  EXPECT_EQ(model->joint(0).name, "p_x");
  EXPECT_EQ(model->joint(1).name, "p_y");
  EXPECT_EQ(model->joint(2).name, "p_yaw");
  EXPECT_TRUE(model->joint(0).axis.isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_TRUE(model->joint(1).axis.isApprox(Eigen::Vector3d::UnitY()));
  EXPECT_TRUE(model->joint(2).continuous);
  Workspace ws(*model);
  forward_kinematics(*model, ws, Eigen::Vector3d(1.0, 2.0, 0.5));
  const SE3 T = frame_placement(*model, ws, model->frame_id("base"));
  EXPECT_TRUE(T.p.isApprox(Eigen::Vector3d(1.0, 2.0, 0.0)));
  EXPECT_NEAR(std::atan2(T.R(1, 0), T.R(0, 0)), 0.5, 1e-15);
}

TEST(Urdf, ContinuousJointHasNoPositionLimits) {
  const auto model = build_model_from_urdf_string(
      robot("<link name='world'/>" + link("a"), joint("c", "continuous", "world", "a")));
  EXPECT_TRUE(model->joint(0).continuous);
  EXPECT_TRUE(std::isinf(model->joint(0).lower));
  EXPECT_DOUBLE_EQ(model->joint(0).velocity_limit, 2.0);
}

TEST(Urdf, Errors) {
  const std::string w = "<link name='world'/>";
  expect_error("<robot name='x'><link name='a'", "not a valid URDF");
  expect_error(robot(w + link("a"), joint("j", "revolute", "world", "nothere")), "nothere");
  expect_error(robot(w + link("a"), joint("j", "revolute", "nothere", "a")), "nothere");
  expect_error(robot(w + link("a"), joint("j", "floating", "world", "a")),
               "joint 'j': floating joints are not supported");
  expect_error(
      robot(w + link("a") + link("b"), joint("j", "revolute", "world", "a") +
                                           joint("m", "revolute", "a", "b", "<mimic joint='j'/>")),
      "joint 'm': mimic joints are not supported");
  expect_error(robot(w + link("a", -1.0), joint("j", "revolute", "world", "a")),
               "link 'a': mass = -1");
  expect_error(robot(w + link("a", 1.0, "ixx='-0.1' iyy='0.1' izz='0.1'"),
                     joint("j", "revolute", "world", "a")),
               "link 'a': inertia is not positive definite");
  expect_error(robot(w + link("a", 1.0, "ixx='0.1' iyy='0.1' izz='0.5'"),
                     joint("j", "revolute", "world", "a")),
               "link 'a': principal moments");
  // A cycle: every link has a parent, so there is no root.
  expect_error(robot(link("a") + link("b"),
                     joint("j1", "revolute", "a", "b") + joint("j2", "revolute", "b", "a")),
               "not a valid URDF");
  expect_error("<robot name='t'><link name='world'/>" + link("a") +
                   "<joint name='j' type='revolute'><parent link='world'/><child link='a'/>"
                   "<axis xyz='0 0 1'/><limit lower='1' upper='-1' velocity='1' effort='1'/>"
                   "</joint></robot>",
               "joint 'j': ");
}

TEST(Urdf, MissingFileNamesIt) {
  try {
    build_model_from_urdf_file("/nonexistent/robot.urdf");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/robot.urdf"), std::string::npos);
  }
}

}  // namespace
}  // namespace tandem::dynamics
