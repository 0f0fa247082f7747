// Scenario YAML: the shipped scenarios load and solve; every kind of bad field is an error that
// names the file and the field.
#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "tandem/dynamics/error.hpp"
#include "tandem/planner/daemon.hpp"
#include "tandem/planner/obstacle_map.hpp"
#include "tandem/planner/scenario.hpp"

namespace tandem::planner {
namespace {

const std::string kScenarios = std::string(TANDEM_SOURCE_DIR) + "/config/scenarios/";

TEST(Scenario, PointToPointLoadsAndSolves) {
  const Scenario s = load_scenario(kScenarios + "robot_a_point_to_point.yaml");
  EXPECT_EQ(s.name, "robot_a_point_to_point");
  ASSERT_EQ(s.problem.robots.size(), 1u);
  EXPECT_EQ(s.problem.robots[0].robot->name, "robot_a");
  ASSERT_EQ(s.problem.robots[0].targets.size(), 1u);
  EXPECT_TRUE(s.problem.robots[0].targets[0].orientation);
  EXPECT_EQ(s.settings.intervals, 40);
  EXPECT_EQ(s.settings.cost, Cost::kTimeAndEffort);
  const OcpSolution solution = solve_ocp(s.problem, s.settings);
  EXPECT_EQ(solution.status, OcpStatus::kSolved) << solution.message;
}

// The point-to-point scenario edited by `edit`, written to a temporary file.
std::filesystem::path edited_scenario(const std::function<void(YAML::Node&)>& edit) {
  YAML::Node doc = YAML::LoadFile(kScenarios + "robot_a_point_to_point.yaml");
  doc["robots"][0]["description"] = std::string(TANDEM_SOURCE_DIR) + "/config/robots/robot_a.yaml";
  edit(doc);
  const auto path = std::filesystem::temp_directory_path() /
                    ("tandem_scenario_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream out(path);
  out << doc;
  return path;
}

TEST(Scenario, DynamicsModelIsParsed) {
  const auto path = edited_scenario([](YAML::Node& d) { d["ocp"]["model"] = "fd"; });
  EXPECT_EQ(load_scenario(path.string()).settings.model, DynamicsModel::kForwardDynamics);
  std::filesystem::remove(path);
}

TEST(Scenario, TranscriptionIsParsed) {
  for (const auto& [name, expected] :
       {std::pair{"multiple_shooting", Transcription::kMultipleShooting},
        std::pair{"hermite_simpson", Transcription::kHermiteSimpson}}) {
    const auto path = edited_scenario([&](YAML::Node& d) { d["ocp"]["transcription"] = name; });
    EXPECT_EQ(load_scenario(path.string()).settings.transcription, expected) << name;
    std::filesystem::remove(path);
  }
}

void expect_error(const std::function<void(YAML::Node&)>& edit, const std::string& fragment) {
  const auto path = edited_scenario(edit);
  try {
    load_scenario(path.string());
    ADD_FAILURE() << "expected an error containing '" << fragment << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

TEST(Scenario, ObstacleMapIsLoaded) {
  const Scenario s = load_scenario(kScenarios + "cooperative_panel_room.yaml");
  ASSERT_TRUE(s.problem.obstacles);
  EXPECT_EQ(s.problem.obstacles->size(), 32060u);
  EXPECT_DOUBLE_EQ(s.problem.obstacles->resolution(), 0.05);
  EXPECT_LT(s.problem.obstacles->boxes().size(), 100u);  // walls, table, panels: merged
  EXPECT_DOUBLE_EQ(s.settings.obstacle_margin, 0.03);
  // The self filter: both robots' spheres at the start and the panel's grip line.
  EXPECT_GT(s.problem.obstacles->filter().balls.size(), 40u);
}

TEST(Scenario, Errors) {
  const std::string room = std::string(TANDEM_SOURCE_DIR) + "/config/maps/room.bt";
  expect_error([](YAML::Node& d) { d["obstacles"]["map"] = "/nonexistent.bt"; },
               "field 'obstacles.map': /nonexistent.bt: cannot open the obstacle map");
  expect_error(
      [&](YAML::Node& d) {
        d["obstacles"]["map"] = room;
        d["obstacles"]["colour"] = "red";
      },
      "unknown key 'colour'");
  expect_error(
      [&](YAML::Node& d) {
        d["obstacles"]["map"] = room;
        d["obstacles"]["self_filter"] = -0.1;
      },
      "field 'obstacles.self_filter': value -0.1 out of range");
  expect_error([](YAML::Node& d) { d["ocp"]["obstacle_margin"] = 2.0; },
               "field 'ocp.obstacle_margin': value 2 out of range");
  const auto garbage = std::filesystem::temp_directory_path() /
                       ("tandem_garbage_" + std::to_string(::getpid()) + ".bt");
  std::ofstream(garbage) << "# Octomap OcTree binary file\nid OcTree\nsize 9\nres 0.05\ndata\nxx";
  expect_error([&](YAML::Node& d) { d["obstacles"]["map"] = garbage.string(); },
               "field 'obstacles.map': " + garbage.string() + ": corrupt tree data");
  std::filesystem::remove(garbage);
  expect_error([](YAML::Node& d) { d["robot"] = 1; }, "unknown key 'robot'");
  expect_error([](YAML::Node& d) { d["ocp"]["cost"] = "fast"; },
               "field 'ocp.cost': 'fast': expected time (J1) or time_and_effort (J2)");
  expect_error([](YAML::Node& d) { d["ocp"]["model"] = "rigid"; },
               "field 'ocp.model': 'rigid': expected int or fd");
  expect_error([](YAML::Node& d) { d["ocp"]["intervals"] = 1; },
               "field 'ocp.intervals': value 1 out of range");
  expect_error([](YAML::Node& d) { d["ocp"]["linear_solver"] = "ma27"; },
               "field 'ocp.linear_solver': 'ma27': expected auto, ldlt or mumps");
  expect_error([](YAML::Node& d) { d["ocp"]["transcription"] = "pseudospectral"; },
               "field 'ocp.transcription': 'pseudospectral': expected trapezoidal, "
               "hermite_simpson or multiple_shooting");
  expect_error([](YAML::Node& d) { d["robots"][0]["waypoints"][0][0]["frame"] = "base_link"; },
               "field 'robots[0].waypoints[0][0].frame': 'base_link' is not a TCP frame");
  expect_error(
      [](YAML::Node& d) {
        d["robots"][0]["waypoints"][0][0]["orientation"] = std::vector<double>{1, 1, 0, 0};
      },
      "must have unit norm");
  expect_error(
      [](YAML::Node& d) {
        YAML::Node start;
        for (const char* j : {"base_x", "base_y", "base_yaw", "shoulder_pan", "shoulder_lift",
                              "elbow", "wrist_1", "wrist_2", "wrist_3"})
          start[j] = 0.0;
        start["lift"] = 0.9;  // beyond the 0.6 m stroke
        d["robots"][0]["start"] = start;
      },
      "field 'robots[0].start.lift': value 0.9 out of range");
  expect_error([](YAML::Node& d) { d["robots"][0]["start"] = "park"; },
               "field 'robots[0].start': expected 'home' or a map");
  expect_error([](YAML::Node& d) { d["robots"][0]["description"] = "/nonexistent.yaml"; },
               "field 'robots[0].description'");
  const auto grasp = [](const char* robot, const char* frame) {
    YAML::Node g;
    YAML::Node first, second;
    first["robot"] = "robot_a";
    first["frame"] = "tool0_a";
    second["robot"] = robot;
    second["frame"] = frame;
    g["holders"].push_back(first);
    g["holders"].push_back(second);
    return g;
  };
  expect_error([&](YAML::Node& d) { d["grasps"].push_back(grasp("robot_c", "tool0_a")); },
               "field 'grasps[0].holders[1].robot': no robot of the scenario is named 'robot_c'");
  expect_error([&](YAML::Node& d) { d["grasps"].push_back(grasp("robot_a", "wrist_3_link")); },
               "field 'grasps[0].holders[1].frame': 'wrist_3_link' is not a TCP frame");
  expect_error(
      [&](YAML::Node& d) {
        YAML::Node g = grasp("robot_a", "tool0_a");
        g["form"] = "glued";
        d["grasps"].push_back(g);
      },
      "field 'grasps[0].form': 'glued': expected rigid or paper");
  expect_error(
      [&](YAML::Node& d) {
        YAML::Node g = grasp("robot_a", "tool0_a");
        g["holders"].remove(1);
        d["grasps"].push_back(g);
      },
      "field 'grasps[0].holders': a grasp needs at least two holders");
}

// `text` as a file, loaded by `load`: an error naming the file and containing `fragment`.
void expect_text_error(const std::function<void(const std::string&)>& load, const std::string& text,
                       const std::string& fragment) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("tandem_yaml_text_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(path, std::ios::binary) << text;
  try {
    load(path.string());
    ADD_FAILURE() << "expected an error containing '" << fragment << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string() + ": "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

TEST(Scenario, ValuesOfTheWrongKindAndFilesThatAreNotYaml) {
  expect_error([](YAML::Node& d) { d["robots"] = YAML::Load("{a: 1}"); },
               "field 'robots': expected a sequence, got a map");
  expect_error([](YAML::Node& d) { d["ocp"]["intervals"] = std::vector<int>{40}; },
               "field 'ocp.intervals': expected an integer, got a sequence");
  expect_error([](YAML::Node& d) { d["ocp"]["intervals"] = "4O"; },
               "field 'ocp.intervals': expected an integer, got '4O'");
  expect_error([](YAML::Node& d) { d["ocp"]["tolerance"] = YAML::Load("{a: 1}"); },
               "field 'ocp.tolerance': expected a finite number, got a map");
  expect_error([](YAML::Node& d) { d["robots"][0]["waypoints"][0][0]["position"][2] = "high"; },
               "field 'robots[0].waypoints[0][0].position[2]': expected a finite number, got "
               "'high'");
  expect_error(
      [](YAML::Node& d) {
        d["robots"][0]["start"] = std::vector<int>{1, 2};
      },
      "field 'robots[0].start': expected a map with key 'base_x', got a sequence");
  const auto scenario = [](const std::string& f) { load_scenario(f); };
  expect_text_error(scenario, "? [robots]\n: 1\n", "field '<root>': a key is a sequence");
  expect_text_error(scenario, "", "expected a map, got nothing (an empty file?)");
  expect_text_error(scenario,
                    "\x7f"
                    "ELF\x02\x01\x01\x00\x00\x00",
                    "");
  expect_text_error(scenario, "name: a\nname: b\n", "duplicate key 'name'");
  std::ifstream bt(std::string(TANDEM_SOURCE_DIR) + "/config/maps/room.bt", std::ios::binary);
  expect_text_error(scenario, std::string(std::istreambuf_iterator<char>(bt), {}), "");
  // A directory as the scenario and as its map.
  try {
    load_scenario(std::filesystem::temp_directory_path().string());
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("the YAML file is a directory"), std::string::npos)
        << e.what();
  }
  expect_error([](YAML::Node& d) { d["obstacles"]["map"] = "/tmp"; },
               "field 'obstacles.map': /tmp: the obstacle map is a directory, not a regular file");
  expect_error([](YAML::Node& d) { d["obstacles"]["map"] = "/dev/zero"; },
               "field 'obstacles.map': /dev/zero: the obstacle map is a character device");
  const auto big = std::filesystem::temp_directory_path() /
                   ("tandem_big_map_" + std::to_string(::getpid()) + ".bt");
  std::ofstream(big).put('#');
  std::filesystem::resize_file(big, (512u << 20) + 1);  // sparse: nothing written
  expect_error([&](YAML::Node& d) { d["obstacles"]["map"] = big.string(); },
               "the obstacle map is 536870913 bytes, more than the 512 MiB allowed");
  std::filesystem::remove(big);
}

TEST(Scenario, PlannerYamlValuesOfTheWrongKind) {
  const std::string config = std::string(TANDEM_SOURCE_DIR) + "/config/planner/robot_a.yaml";
  const std::string robots =
      "robots: [" + std::string(TANDEM_SOURCE_DIR) + "/config/robots/robot_a.yaml]\n";
  const auto planner = [](const std::string& f) { load_planner_config(f); };
  expect_text_error(planner, robots + "replan: {period: {a: 1}}\n",
                    "field 'replan.period': expected a finite number, got a map");
  expect_text_error(planner, robots + "replan: {map_replan_attempts: 2.5}\n",
                    "field 'replan.map_replan_attempts': expected an integer, got '2.5'");
  expect_text_error(planner, "robots: [[a]]\n",
                    "field 'robots[0]': expected a non-empty string, got a sequence");
  expect_text_error(planner, robots + "lcm: [url]\n",
                    "field 'lcm': expected a map, got a sequence");
  expect_text_error(planner, robots + "? {lcm: 1}\n: 2\n", "field '<root>': a key is a map");
  expect_text_error(planner, robots + "maps: {max_voxels: 1e99}\n", "field 'maps.max_voxels'");
  expect_text_error(planner, "", "expected a map, got nothing (an empty file?)");
}

}  // namespace
}  // namespace tandem::planner
