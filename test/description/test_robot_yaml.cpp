// The robot YAML loader: both robots load, and every kind of bad field is an error that names the
// file and the field.
#include <gtest/gtest.h>

#include <unistd.h>
#include <yaml-cpp/yaml.h>
#include <filesystem>
#include <fstream>
#include <functional>

#include "tandem/description/robot.hpp"
#include "tandem/dynamics/error.hpp"

namespace tandem::description {
namespace {

const std::string kRobots = std::string(TANDEM_SOURCE_DIR) + "/config/robots/";

size_t sphere_count(const std::vector<dynamics::SphereGroup>& groups) {
  size_t n = 0;
  for (const auto& g : groups) n += g.spheres.size();
  return n;
}

TEST(RobotYaml, RobotA) {
  const auto robot = load_robot_description(kRobots + "robot_a.yaml");
  EXPECT_EQ(robot.name, "robot_a");
  EXPECT_EQ(robot.model->nq(), 10);
  ASSERT_EQ(robot.tcp_frames.size(), 1u);
  EXPECT_EQ(robot.model->frame(robot.tcp_frames[0]).name, "tool0_a");
  EXPECT_DOUBLE_EQ(robot.acceleration_limits[robot.model->joint_id("base_x")], 1.0);
  EXPECT_DOUBLE_EQ(robot.acceleration_limits[robot.model->joint_id("lift")], 1.0);
  EXPECT_DOUBLE_EQ(robot.acceleration_limits[robot.model->joint_id("elbow")], 10.0);
  EXPECT_EQ(robot.platform_joints,
            (std::vector<int>{robot.model->joint_id("base_x"), robot.model->joint_id("base_y"),
                              robot.model->joint_id("base_yaw")}));
  // Paper, Fig. 3: base 2, wheels 4 x 1, telescopic axis 6, arm 6.
  EXPECT_EQ(sphere_count(robot.collision.self_groups), 18u);
  EXPECT_EQ(sphere_count(robot.collision.inter_robot_groups), 1u);
  EXPECT_FALSE(robot.collision.self_pairs.empty());
  ASSERT_TRUE(robot.home.has_value());
}

TEST(RobotYaml, RobotB) {
  const auto robot = load_robot_description(kRobots + "robot_b.yaml");
  EXPECT_EQ(robot.model->nq(), 15);
  ASSERT_EQ(robot.tcp_frames.size(), 2u);
  EXPECT_EQ(robot.model->frame(robot.tcp_frames[0]).name, "tool0_left");
  EXPECT_EQ(robot.model->frame(robot.tcp_frames[1]).name, "tool0_right");
  EXPECT_DOUBLE_EQ(robot.acceleration_limits[robot.model->joint_id("left_wrist_1")], 15.0);
  // Paper, Fig. 4: base 2, wheels 4 x 1, two arms x 6.
  EXPECT_EQ(sphere_count(robot.collision.self_groups), 18u);
  EXPECT_EQ(sphere_count(robot.collision.inter_robot_groups), 1u);
}

TEST(RobotYaml, PairsSkipSameAndAdjacentBodiesAndExcludedPairs) {
  const auto robot = load_robot_description(kRobots + "robot_a.yaml");
  const auto& groups = robot.collision.self_groups;
  auto index = [&](const std::string& name) {
    for (size_t i = 0; i < groups.size(); ++i)
      if (groups[i].name == name) return static_cast<int>(i);
    return -1;
  };
  auto checked = [&](const std::string& a, const std::string& b) {
    const int i = index(a), j = index(b);
    for (const auto& p : robot.collision.self_pairs)
      if ((p.first == i && p.second == j) || (p.first == j && p.second == i)) return true;
    return false;
  };
  EXPECT_FALSE(checked("platform", "wheel_fl"));  // the same body after merging fixed joints
  EXPECT_FALSE(checked("wrist", "elbow"));        // excluded in the YAML
  EXPECT_FALSE(checked("shoulder", "platform"));  // excluded in the YAML
  EXPECT_TRUE(checked("wrist", "platform"));
  for (const auto& p : robot.collision.self_pairs) EXPECT_LT(p.first, p.second);
}

// Writes a variant of robot_a.yaml, changed by `edit`, and expects loading it to fail with a
// message naming the file and containing `fragment`.
void expect_error(const std::function<void(YAML::Node&)>& edit, const std::string& fragment) {
  YAML::Node doc = YAML::LoadFile(kRobots + "robot_a.yaml");
  doc["urdf"] = kRobots + "robot_a.urdf";
  edit(doc);
  const auto path = std::filesystem::temp_directory_path() /
                    ("tandem_robot_yaml_" + std::to_string(::getpid()) + ".yaml");
  {
    std::ofstream out(path);
    out << doc;
  }
  try {
    load_robot_description(path.string());
    ADD_FAILURE() << "expected an error containing '" << fragment << "'";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(fragment), std::string::npos) << what;
    EXPECT_NE(what.find(path.string()), std::string::npos) << what;
  }
  std::filesystem::remove(path);
}

TEST(RobotYaml, Errors) {
  expect_error([](YAML::Node& d) { d.remove("tcp_frames"); },
               "field '<root>': missing required key 'tcp_frames'");
  expect_error([](YAML::Node& d) { d["tcp_frame"] = "x"; }, "unknown key 'tcp_frame'");
  expect_error([](YAML::Node& d) { d["platform_joints"][1] = "wheel"; },
               "field 'platform_joints[1]': 'wheel' is not a joint of");
  expect_error([](YAML::Node& d) { d["platform_joints"][1] = "base_x"; },
               "field 'platform_joints[1]': 'base_x' is listed twice");
  expect_error([](YAML::Node& d) { d["tcp_frames"][0] = "nowhere"; },
               "field 'tcp_frames[0]': 'nowhere' is not a link");
  expect_error([](YAML::Node& d) { d["acceleration_limits"].remove("lift"); },
               "field 'acceleration_limits': missing required key 'lift'");
  expect_error([](YAML::Node& d) { d["acceleration_limits"]["lift"] = -1.0; },
               "field 'acceleration_limits.lift': value -1 out of range");
  expect_error([](YAML::Node& d) { d["acceleration_limits"]["lfit"] = 1.0; },
               "'lfit' is not a joint");
  expect_error([](YAML::Node& d) { d["acceleration_limits"]["elbow"] = "fast"; },
               "field 'acceleration_limits.elbow': expected a finite number, got 'fast'");
  expect_error(
      [](YAML::Node& d) { d["collision"]["self"]["groups"][0]["spheres"][0]["radius"] = 0.0; },
      "field 'collision.self.groups[0].spheres[0].radius': value 0 out of range");
  expect_error(
      [](YAML::Node& d) {
        d["collision"]["self"]["groups"][0]["spheres"][0]["center"] = std::vector<double>{1, 2};
      },
      "field 'collision.self.groups[0].spheres[0].center': expected 3 numbers, got 2");
  expect_error([](YAML::Node& d) { d["collision"]["self"]["groups"][1]["link"] = "no_link"; },
               "field 'collision.self.groups[1].link': 'no_link' is not a link");
  expect_error(
      [](YAML::Node& d) {
        d["collision"]["self"]["groups"][1]["name"] = d["collision"]["self"]["groups"][0]["name"];
      },
      "duplicate group name");
  expect_error([](YAML::Node& d) { d["collision"]["self"]["excluded_pairs"][0][0] = "nobody"; },
               "'nobody' is not a self-collision group");
  expect_error([](YAML::Node& d) { d["collision"].remove("inter_robot"); },
               "field 'collision': missing required key 'inter_robot'");
  expect_error([](YAML::Node& d) { d["home"]["lift"] = 2.0; },
               "field 'home.lift': value 2 out of range");
  expect_error([](YAML::Node& d) { d["urdf"] = "/nonexistent/robot.urdf"; }, "cannot open");
}

TEST(RobotYaml, SyntaxErrorAndMissingFile) {
  const auto path = std::filesystem::temp_directory_path() / "tandem_bad_syntax.yaml";
  {
    std::ofstream out(path);
    out << "name: [unclosed\n";
  }
  try {
    load_robot_description(path.string());
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string() + ": invalid YAML"), std::string::npos)
        << e.what();
  }
  std::filesystem::remove(path);
  EXPECT_THROW(load_robot_description("/nonexistent/robot.yaml"), Error);
}

// Found by fuzzing (test/fuzz: planner_yaml, "robots: [.]"): a directory as the YAML file made
// the stream throw std::ios_base::failure through every loader, and the programs abort.
TEST(RobotYaml, ADirectoryOrDeviceIsNotAYamlFile) {
  for (const std::string file :
       {std::filesystem::temp_directory_path().string(), std::string("/dev/zero")}) {
    try {
      load_robot_description(file);
      ADD_FAILURE() << file;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(file + ": not a regular file"), std::string::npos)
          << e.what();
    }
  }
}

// Found by fuzzing (test/fuzz: scenario_yaml): a key that is a map, sequence or null made
// yaml-cpp's conversion throw through every loader, and the programs abort.
TEST(RobotYaml, AKeyThatIsNotAStringIsAnError) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("tandem_key_" + std::to_string(::getpid()) + ".yaml");
  for (const auto& [text, what] :
       {std::pair{"name: r\n? [a, b]\n: 1\n", "a sequence"},
        std::pair{"name: r\n{x: 1}: 2\n", "a map"}, std::pair{"name: r\n~: 3\n", "nothing"}}) {
    {
      std::ofstream out(path);
      out << text;
    }
    try {
      load_robot_description(path.string());
      ADD_FAILURE() << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(path.string() + ": field '<root>': a key is " + what +
                                           ", expected a string"),
                std::string::npos)
          << e.what() << " for " << text;
    }
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace tandem::description
