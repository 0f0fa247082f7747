#pragma once
// A problem described in a scenario YAML (config/scenarios/): the robots (robot YAML, start
// state), their target TCP poses, the grasps (TCPs holding one workpiece) and the OCP settings.
// Every field is validated; errors name the file and the field.
#include <memory>
#include <string>
#include <vector>

#include "tandem/description/robot.hpp"
#include "tandem/description/yaml.hpp"
#include "tandem/planner/ocp.hpp"

namespace tandem::planner {

struct Scenario {
  std::string name;
  std::string file;
  std::vector<std::unique_ptr<description::RobotDescription>> robots;  ///< owned, stable
  OcpProblem problem;                                                  ///< refers to `robots`
  OcpSettings settings;
};

/// Loads and validates a scenario. Throws tandem::Error naming the file and field.
Scenario load_scenario(const std::string& file);

/// The `ocp:` section of a scenario or planner YAML into s (keys not given keep their values).
void load_ocp_settings(const description::YamlField& field, OcpSettings& s);

}  // namespace tandem::planner
