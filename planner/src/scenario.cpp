#include "tandem/planner/scenario.hpp"

#include <filesystem>

#include "tandem/description/yaml.hpp"
#include "tandem/dynamics/error.hpp"
#include "tandem/planner/obstacle_filter.hpp"

namespace tandem::planner {
namespace {

using description::YamlField;

std::string relative_to(const std::string& file, const std::string& path) {
  const std::filesystem::path p(path);
  return p.is_absolute() ? path : (std::filesystem::path(file).parent_path() / p).string();
}

Eigen::VectorXd load_start(const YamlField& field, const description::RobotDescription& robot) {
  const auto& model = *robot.model;
  if (field.node().IsScalar()) {
    if (field.as_string() != "home") field.fail("expected 'home' or a map of joint positions");
    if (!robot.home) field.fail("robot '" + robot.name + "' has no home pose in its YAML");
    return *robot.home;
  }
  // A map: every joint given, within its limits (a start outside them is bad input).
  Eigen::VectorXd q(model.nq());
  for (int j = 0; j < model.nq(); ++j) {
    const auto& joint = model.joint(j);
    q[j] = field[joint.name].as_double(joint.lower, joint.upper);
  }
  for (const auto& key : field.keys()) {
    bool known = false;
    for (const auto& joint : model.joints()) known |= joint.name == key;
    if (!known) field.fail("'" + key + "' is not a joint of robot '" + robot.name + "'");
  }
  return q;
}

FrameTarget load_target(const YamlField& field, const description::RobotDescription& robot) {
  field.allow_keys({"frame", "position", "orientation"});
  FrameTarget t;
  const std::string frame = field["frame"].as_string();
  bool is_tcp = false;
  for (int f : robot.tcp_frames) is_tcp |= robot.model->frame(f).name == frame;
  if (!is_tcp)
    field["frame"].fail("'" + frame + "' is not a TCP frame of robot '" + robot.name + "'");
  t.frame = robot.model->frame_id(frame);
  t.pose.p = field["position"].as_vector(3);
  if (const auto o = field.optional("orientation")) {
    const Eigen::VectorXd w = o->as_vector(4);
    if (std::abs(w.norm() - 1.0) > 1e-6) o->fail("quaternion (w, x, y, z) must have unit norm");
    t.pose.R = Eigen::Quaterniond(w[0], w[1], w[2], w[3]).toRotationMatrix();
  } else {
    t.orientation = false;
  }
  return t;
}

// holders: [{robot: NAME, frame: TCP}, ...], mass (kg), form: rigid | paper.
Grasp load_grasp(const YamlField& field, const OcpProblem& problem) {
  field.allow_keys({"holders", "mass", "form"});
  Grasp grasp;
  const YamlField holders = field["holders"];
  if (holders.size() < 2) holders.fail("a grasp needs at least two holders");
  for (size_t h = 0; h < holders.size(); ++h) {
    const YamlField holder = holders.at(h);
    holder.allow_keys({"robot", "frame"});
    const std::string name = holder["robot"].as_string();
    int robot = -1;
    for (size_t r = 0; r < problem.robots.size(); ++r)
      if (problem.robots[r].robot->name == name) {
        if (robot >= 0) holder["robot"].fail("more than one robot is named '" + name + "'");
        robot = static_cast<int>(r);
      }
    if (robot < 0) holder["robot"].fail("no robot of the scenario is named '" + name + "'");
    const auto& description = *problem.robots[static_cast<size_t>(robot)].robot;
    const std::string frame = holder["frame"].as_string();
    bool is_tcp = false;
    for (int f : description.tcp_frames) is_tcp |= description.model->frame(f).name == frame;
    if (!is_tcp) holder["frame"].fail("'" + frame + "' is not a TCP frame of robot '" + name + "'");
    grasp.holders.push_back({robot, description.model->frame_id(frame)});
  }
  if (auto v = field.optional("mass")) grasp.mass = v->as_double(0.0, 1e4);
  if (auto v = field.optional("form")) {
    const std::string form = v->as_string();
    if (form == "rigid")
      grasp.form = GraspForm::kRigid;
    else if (form == "paper")
      grasp.form = GraspForm::kPaper;
    else
      v->fail("'" + form + "': expected rigid or paper (the paper's eq. 16 and 17)");
  }
  return grasp;
}

}  // namespace

void load_ocp_settings(const YamlField& f, OcpSettings& s) {
  f.allow_keys({"intervals",
                "cost",
                "effort_weight",
                "transcription",
                "model",
                "tolerance",
                "max_iterations",
                "barrier_init",
                "max_final_time",
                "exact_hessian",
                "self_collision",
                "collision_margin",
                "screening_distance",
                "limit_scale",
                "position_margin",
                "warm_max_iterations",
                "obstacle_margin",
                "start_overlap",
                "linear_solver",
                "max_interval",
                "max_refinements",
                "max_phase_intervals",
                "stall_window",
                "print_level",
                "posture_weight"});
  if (auto v = f.optional("intervals")) s.intervals = v->as_int(2, 1000);
  if (auto v = f.optional("cost")) {
    const std::string c = v->as_string();
    if (c == "time")
      s.cost = Cost::kTime;
    else if (c == "time_and_effort")
      s.cost = Cost::kTimeAndEffort;
    else
      v->fail("'" + c + "': expected time (J1) or time_and_effort (J2)");
  }
  if (auto v = f.optional("effort_weight")) s.effort_weight = v->as_double(0.0, 1e6);
  // Only what is implemented is accepted, so a scenario never silently runs something else.
  if (auto v = f.optional("transcription")) {
    const std::string t = v->as_string();
    if (t == "trapezoidal")
      s.transcription = Transcription::kTrapezoidal;
    else if (t == "hermite_simpson")
      s.transcription = Transcription::kHermiteSimpson;
    else if (t == "multiple_shooting")
      s.transcription = Transcription::kMultipleShooting;
    else
      v->fail("'" + t + "': expected trapezoidal, hermite_simpson or multiple_shooting");
  }
  if (auto v = f.optional("model")) {
    const std::string m = v->as_string();
    if (m == "int")
      s.model = DynamicsModel::kIntegrator;
    else if (m == "fd")
      s.model = DynamicsModel::kForwardDynamics;
    else
      v->fail("'" + m + "': expected int or fd");
  }
  if (auto v = f.optional("tolerance")) s.tolerance = v->as_double(1e-12, 1.0);
  if (auto v = f.optional("max_iterations")) s.max_iterations = v->as_int(1, 100000);
  if (auto v = f.optional("barrier_init")) s.barrier_init = v->as_double(1e-12, 1e3);
  if (auto v = f.optional("max_final_time")) s.max_final_time = v->as_double(1e-3, 3600.0);
  if (auto v = f.optional("exact_hessian")) s.exact_hessian = v->as_bool();
  if (auto v = f.optional("linear_solver")) {
    const std::string l = v->as_string();
    if (l == "auto")
      s.linear_solver = LinearSolver::kAuto;
    else if (l == "ldlt")
      s.linear_solver = LinearSolver::kLdlt;
    else if (l == "mumps")
      s.linear_solver = LinearSolver::kMumps;
    else
      v->fail("'" + l + "': expected auto, ldlt or mumps");
  }
  if (auto v = f.optional("self_collision")) s.self_collision = v->as_bool();
  if (auto v = f.optional("collision_margin")) s.collision_margin = v->as_double(0.0, 1.0);
  if (auto v = f.optional("screening_distance")) s.screening_distance = v->as_double(0.0, 1e9);
  if (auto v = f.optional("limit_scale")) s.limit_scale = v->as_double(0.1, 1.0);
  if (auto v = f.optional("position_margin")) s.position_margin = v->as_double(0.0, 0.1);
  if (auto v = f.optional("warm_max_iterations")) s.warm_max_iterations = v->as_int(1, 100000);
  if (auto v = f.optional("obstacle_margin")) s.obstacle_margin = v->as_double(0.0, 1.0);
  if (auto v = f.optional("start_overlap")) s.start_overlap = v->as_double(0.0, 0.1);
  if (auto v = f.optional("max_interval")) s.max_interval = v->as_double(0.0, 60.0);
  if (auto v = f.optional("max_refinements")) s.max_refinements = v->as_int(0, 10);
  if (auto v = f.optional("max_phase_intervals")) s.max_phase_intervals = v->as_int(2, 1000);
  if (auto v = f.optional("stall_window")) s.stall_window = v->as_int(0, 100000);
  if (auto v = f.optional("print_level")) s.print_level = v->as_int(0, 12);
  if (auto v = f.optional("posture_weight")) s.posture_weight = v->as_double(0.0, 1e3);
}

namespace {

// map: an OctoMap file (.bt or .ot, relative to the scenario), floor (m), self_filter (m): the
// map as if taken with the robots at their start, holding their workpieces.
std::shared_ptr<const ObstacleMap> load_obstacles(const YamlField& f, const std::string& file,
                                                  const OcpProblem& problem) {
  f.allow_keys({"map", "floor", "self_filter"});
  ObstacleMapOptions options;
  if (auto v = f.optional("floor")) options.floor = v->as_double(-1e3, 1e3);
  if (auto v = f.optional("self_filter")) options.self_filter = v->as_double(0.0, 1.0);
  const YamlField map = f["map"];
  try {
    const std::string path =
        std::filesystem::path(relative_to(file, map.as_string())).lexically_normal().string();
    return load_obstacle_map(path, options, self_filter(problem, options.self_filter));
  } catch (const Error& e) {
    map.fail(e.what());
  }
}

}  // namespace

Scenario load_scenario(const std::string& file) {
  const YamlField root = YamlField::load_file(file);
  root.allow_keys({"name", "robots", "grasps", "obstacles", "ocp"});
  Scenario scenario;
  scenario.file = file;
  scenario.name = root["name"].as_string();
  const YamlField robots = root["robots"];
  if (robots.size() == 0) robots.fail("at least one robot is needed");
  for (size_t i = 0; i < robots.size(); ++i) {
    const YamlField r = robots.at(i);
    r.allow_keys({"description", "start", "waypoints"});
    const YamlField description = r["description"];
    try {
      scenario.robots.push_back(std::make_unique<description::RobotDescription>(
          description::load_robot_description(relative_to(file, description.as_string()))));
    } catch (const Error& e) {
      description.fail(e.what());
    }
    const auto& robot = *scenario.robots.back();
    OcpRobot entry;
    entry.robot = &robot;
    entry.q0 = load_start(r["start"], robot);
    // Waypoints in order, each the poses of one or more of the robot's TCPs. A robot whose TCPs
    // follow a grasp's first holder has none of its own.
    const auto waypoints = r.optional("waypoints");
    for (size_t w = 0; waypoints && w < waypoints->size(); ++w) {
      const YamlField poses = waypoints->at(w);
      if (poses.size() == 0) poses.fail("a waypoint needs at least one TCP pose");
      for (size_t t = 0; t < poses.size(); ++t) {
        entry.targets.push_back(load_target(poses.at(t), robot));
        entry.targets.back().waypoint = static_cast<int>(w);
      }
    }
    scenario.problem.robots.push_back(std::move(entry));
  }
  if (const auto grasps = root.optional("grasps"))
    for (size_t g = 0; g < grasps->size(); ++g)
      scenario.problem.grasps.push_back(load_grasp(grasps->at(g), scenario.problem));
  if (const auto obstacles = root.optional("obstacles"))
    scenario.problem.obstacles = load_obstacles(*obstacles, file, scenario.problem);
  if (const auto ocp = root.optional("ocp")) load_ocp_settings(*ocp, scenario.settings);
  return scenario;
}

}  // namespace tandem::planner
