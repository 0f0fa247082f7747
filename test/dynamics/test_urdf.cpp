// Building models from URDF: the structure that comes out, and every bad input with its message.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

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

// A chain of `n` links under 'world', each hanging from the one before by a joint of `type`.
std::string chain(int n, const std::string& type) {
  std::string links = "<link name='world'/>", joints;
  for (int i = 0; i < n; ++i) {
    const std::string parent = i ? "l" + std::to_string(i - 1) : "world";
    links += link("l" + std::to_string(i));
    joints += joint("j" + std::to_string(i), type, parent, "l" + std::to_string(i));
  }
  return robot(links, joints);
}

TEST(Urdf, LongChainsAreBuiltWithoutRecursionOrRefusedByTheLimits) {
  // A chain of 4000 fixed joints below one revolute joint: one body, every link merged into it and
  // kept as a frame.
  std::string links = "<link name='world'/>" + link("b"),
              joints = joint("j", "revolute", "world", "b");
  for (int i = 0; i < 4000; ++i) {
    links += link("l" + std::to_string(i));
    joints += joint("f" + std::to_string(i), "fixed", i ? "l" + std::to_string(i - 1) : "b",
                    "l" + std::to_string(i));
  }
  const auto deep = build_model_from_urdf_string(robot(links, joints));
  EXPECT_EQ(deep->nq(), 1);
  EXPECT_EQ(deep->frames().size(), 4002u);
  EXPECT_NEAR(deep->inertias()[0].mass, 4001.0, 1e-9);  // every link merged into the one body
  EXPECT_EQ(deep->frame(deep->frame_id("l3999")).body, 0);
  EXPECT_NEAR(deep->frame(deep->frame_id("l3999")).placement.p.z(), 4000 * 0.5, 1e-9);
  // Beyond the limits: refused before urdfdom or the builder walk the tree.
  expect_error(chain(4500, "revolute"), "more than 4096 links");
  expect_error(chain(kMaxUrdfDofs + 1, "revolute"), "more than 1024 degrees of freedom");
  EXPECT_EQ(build_model_from_urdf_string(chain(kMaxUrdfDofs, "revolute"))->nq(), kMaxUrdfDofs);
}

TEST(Urdf, GraphsThatAreNotTreesAreRefused) {
  const std::string w = "<link name='world'/>";
  // A cycle below the root, which urdfdom accepts: b is the child of a and of c, c of b.
  expect_error(robot(w + link("a") + link("b") + link("c"),
                     joint("j0", "revolute", "world", "a") + joint("j1", "revolute", "a", "b") +
                         joint("j2", "revolute", "b", "c") + joint("j3", "revolute", "c", "b")),
               "link 'b' is the child of joints 'j1' and 'j3'");
  // A cycle apart from the root: every link but world has a parent, none is reached.
  expect_error(robot(w + link("a") + link("b") + link("c"), joint("j0", "revolute", "world", "a") +
                                                                joint("j1", "revolute", "b", "c") +
                                                                joint("j2", "revolute", "c", "b")),
               "2 links are not connected to the root link 'world'");
  // A joint from a link to itself.
  expect_error(robot(w + link("a") + link("b"),
                     joint("j0", "revolute", "world", "a") + joint("j1", "revolute", "b", "b")),
               "1 links are not connected to the root link 'world'");
}

TEST(Urdf, XmlThatTinyXmlWouldRecurseOnIsRefused) {
  // A million nested elements overflowed TinyXML's recursive parser (and its destructor).
  std::string deep = "<robot name='t'><link name='world'/>";
  for (int i = 0; i < 1000000; ++i) deep += "<a>";
  expect_error(deep, "elements nested deeper than 100");
  std::string nested = "<robot name='t'><link name='world'/>";
  for (int i = 0; i < 98; ++i) nested += "<a>";
  for (int i = 0; i < 98; ++i) nested += "</a>";
  EXPECT_EQ(build_model_from_urdf_string(nested + "</robot>")->nq(), 0);
  expect_error("<robot name='t'>\x01\x02\xff</robot>", "not UTF-8 (binary data?)");
  expect_error("<robot name='t'><link name='world'/></robot><robot name='u'/>",
               "a second root element <robot>");
  expect_error("<robot name='t'><link name='world'></robot>", "</robot> closes <link>");
  expect_error("<robot name=t><link name='world'/></robot>", "is not quoted");
  expect_error("<!DOCTYPE r [<!ENTITY x 'y'>]><robot name='t'/>", "document type declaration");
  expect_error("<?xml version='1.0'?><robot name='t'><?pi x?></robot>",
               "a processing instruction after the root element's start");
  expect_error("<robot name='t'><!-- open", "an unterminated comment");
  expect_error("", "no root element");
  // Comments, the declaration, CDATA and a byte order mark are what a URDF may hold.
  EXPECT_EQ(build_model_from_urdf_string(
                "\xEF\xBB\xBF<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!-- a > b -->"
                "<robot name='t'><!-- <link name='x'> --><link name='world'/>" +
                link("a") + "<gazebo><![CDATA[ <not> & markup ]]></gazebo>" +
                joint("j", "revolute", "world", "a") + "</robot>")
                ->nq(),
            1);
}

TEST(Urdf, NonFiniteAndNonPhysicalValuesAreRefusedByName) {
  const std::string w = "<link name='world'/>";
  const auto inertial = [](const std::string& mass) {
    return "<link name='a'><inertial><mass value='" + mass +
           "'/><inertia ixx='0.1' iyy='0.1' izz='0.1' ixy='0' ixz='0' iyz='0'/></inertial></link>";
  };
  // urdfdom 3.0 logs these as errors but kept the link with 0 kg.
  for (const char* mass : {"nan", "inf", "-inf", "abc", "1e999"})
    expect_error(robot(w + inertial(mass), joint("j", "revolute", "world", "a")),
                 "Could not parse inertial element for Link [a]");
  const auto limited = [&](const std::string& type, const std::string& limit) {
    return robot(w + link("a"), "<joint name='j' type='" + type +
                                    "'><parent link='world'/><child link='a'/>"
                                    "<axis xyz='0 0 1'/><limit " +
                                    limit + "/></joint>");
  };
  expect_error(limited("revolute", "lower='-1' upper='1' velocity='-2' effort='3'"),
               "joint 'j': limit velocity = -2, effort = 3, expected finite values >= 0");
  expect_error(limited("prismatic", "lower='-1' upper='1' velocity='2' effort='-3'"),
               "joint 'j': limit velocity = 2, effort = -3");
  expect_error(limited("revolute", "lower='2' upper='1' velocity='2' effort='3'"),
               "joint 'j': limit lower = 2, upper = 1, expected finite values with lower <= upper");
  expect_error(limited("revolute", "lower='nan' upper='1' velocity='2' effort='3'"),
               "lower value (nan) is not a valid float");
  expect_error(limited("planar", "velocity='-1' effort='3'"),
               "joint 'j': limit velocity = -1, effort = 3");
  expect_error(limited("continuous", "velocity='1' effort='-3'"), "joint 'j': limit velocity = 1");
  expect_error(robot(w + link("a"),
                     "<joint name='j' type='revolute'><parent link='world'/>"
                     "<child link='a'/><origin xyz='nan 0 0'/><axis xyz='0 0 1'/>"
                     "<limit lower='-1' upper='1' velocity='1' effort='1'/></joint>"),
               "Malformed parent origin element for joint [j]");
}

TEST(Urdf, FilesMustBeRegularAndBounded) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("tandem_test_urdf_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto expect_file_error = [](const std::string& path, const std::string& fragment) {
    try {
      build_model_from_urdf_file(path);
      ADD_FAILURE() << path << ": expected an error containing '" << fragment << "'";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(path + ": " + fragment), std::string::npos) << e.what();
    }
  };
  expect_file_error(dir.string(), "the URDF file is a directory, not a regular file");
  expect_file_error("/dev/zero", "the URDF file is a character device, not a regular file");
  const auto fifo = dir / "fifo.urdf";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  expect_file_error(fifo.string(), "the URDF file is a FIFO, not a regular file");
  const auto big = dir / "big.urdf";
  std::ofstream(big).put('<');
  std::filesystem::resize_file(big, kMaxUrdfBytes + 1);  // sparse: nothing written
  expect_file_error(big.string(), "the URDF file is 16777217 bytes, more than the 16 MiB allowed");
  expect_file_error((dir / "none.urdf").string(),
                    "cannot open the URDF file: No such file or directory");
  std::filesystem::remove_all(dir);
}

TEST(Urdf, NamesAreKeptAsWritten) {
  // Quotes and backslashes in names (tandem eval escapes them in its JSON).
  const auto model =
      build_model_from_urdf_string(robot("<link name='world'/>" + link("a&quot;b\\c"),
                                         joint("j\"1\\", "revolute", "world", "a&quot;b\\c")));
  EXPECT_EQ(model->joint(0).name, "j\"1\\");
  EXPECT_TRUE(model->has_frame("a\"b\\c"));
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
