#include "tandem/planner/reachability.hpp"

#include <cmath>
#include <sstream>

#include "tandem/dynamics/kinematics.hpp"
#include "tandem/planner/obstacle_map.hpp"

namespace tandem::planner {

IkOptions guess_ik_options(const description::RobotDescription& robot) {
  IkOptions o;
  o.joint_weights = robot.acceleration_limits.cwiseInverse();
  return o;
}

Eigen::VectorXd nearest_turns(const dynamics::Model& model, Eigen::VectorXd q,
                              const Eigen::VectorXd& reference) {
  for (int j = 0; j < model.nv(); ++j) {
    const auto& joint = model.joint(j);
    if (joint.type != dynamics::JointType::kRevolute ||
        !(joint.continuous || joint.upper - joint.lower >= 2.0 * M_PI))
      continue;
    const double turns = std::round((reference[j] - q[j]) / (2.0 * M_PI));
    for (const double k : {turns, turns - 1.0, turns + 1.0}) {
      const double v = q[j] + 2.0 * M_PI * k;
      if (v >= joint.lower && v <= joint.upper &&
          std::abs(v - reference[j]) < std::abs(q[j] - reference[j]))
        q[j] = v;
    }
  }
  return q;
}

void add_world_spheres(const description::RobotDescription& robot, const Eigen::VectorXd& q,
                       std::vector<dynamics::Sphere>& out) {
  dynamics::Workspace ws(*robot.model);
  dynamics::forward_kinematics(*robot.model, ws, q);
  for (const auto& group : robot.collision.inter_robot_groups)
    for (const auto& sphere : group.spheres)
      out.push_back(
          {dynamics::frame_placement(*robot.model, ws, group.frame).act_point(sphere.center),
           sphere.radius});
}

namespace {

IkOptions collision_aware(const description::RobotDescription& robot, const OcpSettings& settings,
                          const ObstacleMap* obstacles, std::vector<dynamics::Sphere> world) {
  IkOptions o = guess_ik_options(robot);
  o.collision = &robot.collision;
  o.self_collision = settings.self_collision;
  o.world_spheres = std::move(world);
  o.obstacles = obstacles;
  o.obstacle_margin = settings.obstacle_margin;
  return o;
}

}  // namespace

IkResult guess_ik(const description::RobotDescription& robot, const OcpSettings& settings,
                  const ObstacleMap* obstacles, dynamics::Workspace& ws,
                  const std::vector<FrameTarget>& targets, const Eigen::VectorXd& seed,
                  std::vector<dynamics::Sphere> world) {
  const auto& model = *robot.model;
  IkOptions o = collision_aware(robot, settings, obstacles, std::move(world));
  // From the seed alone: a collision-free configuration from a random restart can be far from
  // the start, and its guess far from the motion (a 23 s plan where 1 s does).
  o.restarts = 0;
  IkResult ik = solve_ik(model, ws, targets, seed, o);
  if (!ik.converged) {
    o.collision = nullptr;
    o.restarts = IkOptions{}.restarts;
    ik = solve_ik(model, ws, targets, seed, o);
  }
  ik.q = nearest_turns(model, ik.q, seed);
  return ik;
}

std::string unreachable_reason(const OcpProblem& problem, const OcpSettings& settings, int seeds) {
  const std::vector<std::vector<FrameTarget>> targets = inverse_kinematics_targets(problem);
  int phases = 0;
  for (const auto& r : targets)
    for (const auto& t : r) phases = std::max(phases, t.waypoint + 1);
  std::vector<Eigen::VectorXd> previous;
  for (const auto& r : problem.robots) previous.push_back(r.q0);
  for (int w = 0; w < phases; ++w) {
    std::vector<dynamics::Sphere> world;
    for (size_t i = 0; i < problem.robots.size(); ++i) {
      const auto& robot = *problem.robots[i].robot;
      std::vector<FrameTarget> at;
      for (const auto& t : targets[i])
        if (t.waypoint == w) at.push_back(t);
      if (at.empty()) continue;
      dynamics::Workspace ws(*robot.model);
      IkOptions o =
          collision_aware(robot, settings, problem.obstacles.get(),
                          settings.inter_robot_collision ? world : std::vector<dynamics::Sphere>{});
      o.restarts = seeds;
      IkResult best = solve_ik(*robot.model, ws, at, previous[i], o);
      if (!best.converged && robot.home) {
        const IkResult home = solve_ik(*robot.model, ws, at, *robot.home, o);
        if (home.converged || home.position_error + home.orientation_error <
                                  best.position_error + best.orientation_error)
          best = home;
      }
      if (!best.converged) {
        // Out of reach, or reached only where spheres overlap: inverse kinematics without the
        // collisions tells.
        IkOptions free = o;
        free.collision = nullptr;
        const bool colliding = solve_ik(*robot.model, ws, at, previous[i], free).converged;
        std::ostringstream s;
        s << "unreachable: robot '" << robot.name << "' at waypoint " << w;
        if (colliding)
          s << ": its targets are reached only in collision (with itself, another robot or an "
               "obstacle; the closest collision-free configuration found is "
            << best.position_error << " m and " << best.orientation_error << " rad from them)";
        else
          s << ": the closest configuration found is " << best.position_error << " m and "
            << best.orientation_error << " rad from its targets";
        return s.str();
      }
      previous[i] = best.q;
      add_world_spheres(robot, best.q, world);
    }
  }
  return "";
}

}  // namespace tandem::planner
