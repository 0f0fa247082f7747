#include "tandem/description/robot.hpp"

#include <algorithm>
#include <filesystem>
#include <set>

#include "tandem/description/yaml.hpp"
#include "tandem/dynamics/error.hpp"
#include "tandem/dynamics/urdf.hpp"

namespace tandem::description {
namespace {

int frame_of(const dynamics::Model& model, const YamlField& field) {
  const std::string name = field.as_string();
  if (!model.has_frame(name)) field.fail("'" + name + "' is not a link of " + model.source());
  return model.frame_id(name);
}

std::vector<dynamics::SphereGroup> load_groups(const dynamics::Model& model,
                                               const YamlField& groups) {
  std::vector<dynamics::SphereGroup> out;
  std::set<std::string> names;
  for (size_t g = 0; g < groups.size(); ++g) {
    const YamlField group = groups.at(g);
    group.allow_keys({"name", "link", "spheres"});
    dynamics::SphereGroup sg;
    sg.name = group["name"].as_string();
    if (!names.insert(sg.name).second) group["name"].fail("duplicate group name '" + sg.name + "'");
    sg.frame = frame_of(model, group["link"]);
    const YamlField spheres = group["spheres"];
    if (spheres.size() == 0) spheres.fail("a group needs at least one sphere");
    for (size_t s = 0; s < spheres.size(); ++s) {
      const YamlField sphere = spheres.at(s);
      sphere.allow_keys({"center", "radius"});
      sg.spheres.push_back({sphere["center"].as_vector(3), sphere["radius"].as_double(1e-4, 10.0)});
    }
    out.push_back(std::move(sg));
  }
  return out;
}

int group_index(const std::vector<dynamics::SphereGroup>& groups, const YamlField& field) {
  const std::string name = field.as_string();
  for (size_t i = 0; i < groups.size(); ++i)
    if (groups[i].name == name) return static_cast<int>(i);
  field.fail("'" + name + "' is not a self-collision group");
}

}  // namespace

RobotDescription load_robot_description(const std::string& yaml_file) {
  const YamlField root = YamlField::load_file(yaml_file);
  root.allow_keys({"name", "urdf", "tcp_frames", "platform_joints", "acceleration_limits",
                   "collision", "home"});
  RobotDescription robot;
  robot.yaml_file = yaml_file;
  robot.name = root["name"].as_string();
  const YamlField urdf_field = root["urdf"];
  const std::filesystem::path urdf = urdf_field.as_string();
  robot.urdf_file = urdf.is_absolute()
                        ? urdf.string()
                        : (std::filesystem::path(yaml_file).parent_path() / urdf).string();
  try {
    robot.model = dynamics::build_model_from_urdf_file(robot.urdf_file);
  } catch (const Error& e) {
    urdf_field.fail(e.what());
  }
  const dynamics::Model& model = *robot.model;

  const YamlField tcps = root["tcp_frames"];
  if (tcps.size() == 0) tcps.fail("at least one TCP frame is needed");
  for (size_t i = 0; i < tcps.size(); ++i) robot.tcp_frames.push_back(frame_of(model, tcps.at(i)));

  if (const auto platform = root.optional("platform_joints"))
    for (size_t i = 0; i < platform->size(); ++i) {
      const YamlField joint = platform->at(i);
      const std::string name = joint.as_string();
      int index = -1;
      for (int j = 0; j < model.nv(); ++j)
        if (model.joint(j).name == name) index = j;
      if (index < 0) joint.fail("'" + name + "' is not a joint of " + robot.urdf_file);
      if (std::find(robot.platform_joints.begin(), robot.platform_joints.end(), index) !=
          robot.platform_joints.end())
        joint.fail("'" + name + "' is listed twice");
      robot.platform_joints.push_back(index);
    }

  // Exactly the URDF's joints: a missing limit would silently leave a joint unbounded.
  const YamlField acc = root["acceleration_limits"];
  robot.acceleration_limits.resize(model.nv());
  for (int j = 0; j < model.nv(); ++j)
    robot.acceleration_limits[j] = acc[model.joint(j).name].as_double(1e-6, 1e6);
  for (const auto& key : acc.keys()) {
    bool known = false;
    for (const auto& j : model.joints()) known |= j.name == key;
    if (!known) acc.fail("'" + key + "' is not a joint of " + robot.urdf_file);
  }

  const YamlField collision = root["collision"];
  collision.allow_keys({"self", "inter_robot"});
  const YamlField self = collision["self"];
  self.allow_keys({"groups", "excluded_pairs"});
  robot.collision.self_groups = load_groups(model, self["groups"]);
  const auto& groups = robot.collision.self_groups;
  std::set<std::pair<int, int>> excluded;
  if (const auto pairs = self.optional("excluded_pairs")) {
    for (size_t i = 0; i < pairs->size(); ++i) {
      const YamlField pair = pairs->at(i);
      if (pair.size() != 2) pair.fail("expected a pair [group, group]");
      const int a = group_index(groups, pair.at(0)), b = group_index(groups, pair.at(1));
      excluded.insert({std::min(a, b), std::max(a, b)});
    }
  }
  for (int a = 0; a < static_cast<int>(groups.size()); ++a)
    for (int b = a + 1; b < static_cast<int>(groups.size()); ++b)
      if (!excluded.count({a, b}) &&
          !dynamics::same_or_adjacent_bodies(model, groups[static_cast<size_t>(a)].frame,
                                             groups[static_cast<size_t>(b)].frame))
        robot.collision.self_pairs.emplace_back(a, b);
  const YamlField inter = collision["inter_robot"];
  inter.allow_keys({"groups"});
  robot.collision.inter_robot_groups = load_groups(model, inter["groups"]);

  if (const auto home = root.optional("home")) {
    Eigen::VectorXd q(model.nq());
    for (int j = 0; j < model.nq(); ++j) {
      const auto& joint = model.joint(j);
      q[j] = (*home)[joint.name].as_double(joint.lower, joint.upper);
    }
    if (home->keys().size() != static_cast<size_t>(model.nq()))
      home->fail("expected exactly one entry per joint (" + std::to_string(model.nq()) + ")");
    robot.home = q;
  }
  return robot;
}

}  // namespace tandem::description
