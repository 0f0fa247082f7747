// The robot YAML loader: both robots load, and every kind of bad field is an error that names the
// file and the field.
#include <gtest/gtest.h>

#include <unistd.h>
#include <yaml-cpp/yaml.h>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>

#include "tandem/description/robot.hpp"
#include "tandem/description/yaml.hpp"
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

// Writes `text` as a robot YAML and expects loading it to fail with a message naming the file and
// containing `fragment`.
void expect_text_error(const std::string& text, const std::string& fragment) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("tandem_robot_text_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(path, std::ios::binary) << text;
  try {
    load_robot_description(path.string());
    ADD_FAILURE() << "expected an error containing '" << fragment << "'";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path.string() + ": "), std::string::npos) << what;
    EXPECT_NE(what.find(fragment), std::string::npos) << what;
  }
  std::filesystem::remove(path);
}

TEST(RobotYaml, ValuesOfTheWrongKindAreNamedByTheirPath) {
  const auto map = [] { return YAML::Load("{r: 0.1}"); };
  expect_error([&](YAML::Node& d) { d["name"] = map(); },
               "field 'name': expected a non-empty string, got a map");
  expect_error([](YAML::Node& d) { d["tcp_frames"] = "tool0_a"; },
               "field 'tcp_frames': expected a sequence, got 'tool0_a'");
  expect_error(
      [](YAML::Node& d) {
        d["acceleration_limits"] = std::vector<double>{1, 2};
      },
      "field 'acceleration_limits': expected a map with key 'base_x', got a sequence");
  expect_error(
      [&](YAML::Node& d) { d["collision"]["self"]["groups"][2]["spheres"][0]["radius"] = map(); },
      "field 'collision.self.groups[2].spheres[0].radius': expected a finite number, got a map");
  expect_error(
      [](YAML::Node& d) {
        d["collision"]["self"]["groups"][0]["spheres"][0]["center"][1] = std::vector<double>{1, 2};
      },
      "field 'collision.self.groups[0].spheres[0].center[1]': expected a finite number, got a "
      "sequence");
  expect_error([](YAML::Node& d) { d["acceleration_limits"]["elbow"] = "1.2.3"; },
               "field 'acceleration_limits.elbow': expected a finite number, got '1.2.3'");
  expect_error([](YAML::Node& d) { d["acceleration_limits"]["elbow"] = ".nan"; },
               "expected a finite number, got '.nan'");
  expect_error([](YAML::Node& d) { d["acceleration_limits"]["elbow"] = "1e999"; },
               "expected a finite number, got '1e999'");
  expect_error([](YAML::Node& d) { d["home"] = std::vector<int>{1}; },
               "field 'home': expected a map with key 'base_x', got a sequence");
  // A long value is quoted by its first 40 bytes.
  expect_error([](YAML::Node& d) { d["acceleration_limits"]["elbow"] = std::string(5000, 'x'); },
               "got '" + std::string(40, 'x') + "...'");
}

TEST(RobotYaml, KeysThatAreNotNamesAndFilesThatAreNotYaml) {
  const std::string robot_a = [] {
    std::ifstream in(kRobots + "robot_a.yaml");
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  // A key that is a sequence or a map (yaml-cpp's bad conversion ended the process).
  expect_text_error("? [a, b]\n: 1\n" + robot_a, "field '<root>': a key is a sequence");
  expect_text_error("? {a: 1}\n: 1\n" + robot_a, "field '<root>': a key is a map");
  expect_text_error("~: 1\n" + robot_a, "field '<root>': a key is nothing");
  expect_text_error(robot_a + "name: again\n", "field '<root>': duplicate key 'name'");
  expect_text_error("", "field '<root>': expected a map, got nothing (an empty file?)");
  expect_text_error("just text\n", "field '<root>': expected a map, got 'just text'");
  expect_text_error("a: [unclosed\n", "invalid YAML");
  expect_text_error(std::string(100000, '[') + std::string(100000, ']'), "invalid YAML");
  expect_text_error("a: &x [*x]\n", "unknown key 'a'");
  // The robot's URDF given as its YAML, and random bytes.
  std::ifstream urdf(kRobots + "robot_a.urdf");
  expect_text_error(std::string(std::istreambuf_iterator<char>(urdf), {}), "");
  std::mt19937 rng(21);
  for (int trial = 0; trial < 20; ++trial) {
    std::string junk(4096, '\0');
    for (char& c : junk) c = static_cast<char>(rng() & 0xFF);
    expect_text_error(junk, "");
  }
}

TEST(RobotYaml, FilesMustBeRegularAndBounded) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("tandem_robot_files_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto expect_file_error = [](const std::string& path, const std::string& fragment) {
    try {
      load_robot_description(path);
      ADD_FAILURE() << path << ": expected an error containing '" << fragment << "'";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(path + ": " + fragment), std::string::npos) << e.what();
    }
  };
  expect_file_error(dir.string(), "the YAML file is a directory, not a regular file");
  expect_file_error("/dev/zero", "the YAML file is a character device");
  const auto fifo = dir / "fifo.yaml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  expect_file_error(fifo.string(), "the YAML file is a FIFO");
  const auto big = dir / "big.yaml";
  std::ofstream(big).put('#');
  std::filesystem::resize_file(big, kMaxYamlBytes + 1);
  expect_file_error(big.string(), "the YAML file is 1048577 bytes, more than the 1 MiB allowed");
  // The URDF a robot YAML names is read the same way.
  const auto yaml = dir / "robot.yaml";
  {
    YAML::Node doc = YAML::LoadFile(kRobots + "robot_a.yaml");
    doc["urdf"] = "/dev/zero";
    std::ofstream(yaml) << doc;
  }
  expect_file_error(yaml.string(),
                    "field 'urdf': /dev/zero: the URDF file is a character device, not a regular "
                    "file");
  std::filesystem::remove_all(dir);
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

}  // namespace
}  // namespace tandem::description
