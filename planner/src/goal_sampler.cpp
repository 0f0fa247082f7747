#include "tandem/planner/goal_sampler.hpp"

#include <cmath>

#include "tandem/dynamics/check.hpp"
#include "tandem/dynamics/collision.hpp"
#include "tandem/dynamics/error.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "tandem/planner/ik.hpp"
#include "tandem/planner/obstacle_map.hpp"
#include "tandem/planner/verification.hpp"

namespace tandem::planner {
namespace {

// A grasp's first holder's target at waypoint 0 (or its pose at the start): where the workpiece
// poses are drawn around.
dynamics::SE3 workpiece_centre(const OcpProblem& problem, const Grasp& grasp) {
  const GraspHolder& first = grasp.holders.front();
  const OcpRobot& robot = problem.robots[static_cast<size_t>(first.robot)];
  dynamics::Workspace ws(*robot.robot->model);
  dynamics::forward_kinematics(*robot.robot->model, ws, robot.q0);
  dynamics::SE3 pose = dynamics::frame_placement(*robot.robot->model, ws, first.frame);
  for (const FrameTarget& t : robot.targets)
    if (t.frame == first.frame && t.waypoint == 0) {
      pose.p = t.pose.p;
      if (t.orientation) pose.R = t.pose.R;
    }
  return pose;
}

}  // namespace

GoalSampler::GoalSampler(const OcpProblem& problem, const OcpSettings& settings,
                         const GoalSamplerOptions& options)
    : problem_(problem), settings_(settings), options_(options), rng_(options.seed) {
  if (problem.robots.empty()) throw Error("goal sampler: the problem has no robot");
  if (!(options.platform_box > 0.0) || !(options.position_range >= 0.0) ||
      !(options.angle_range >= 0.0) || options.ik_seeds < 1 || !(options.clearance >= 0.0) ||
      options.max_draws < 1)
    throw Error(
        "goal sampler: platform_box must be > 0, position_range, angle_range and clearance >= 0, "
        "ik_seeds and max_draws >= 1");
  if (std::isnan(options_.floor))
    options_.floor = problem.obstacles ? problem.obstacles->options().floor : 0.0;
  holds_.assign(problem.robots.size(), false);
  for (const Grasp& grasp : problem.grasps)
    for (const GraspHolder& h : grasp.holders) {
      if (h.robot < 0 || h.robot >= static_cast<int>(problem.robots.size()))
        throw Error("goal sampler: a grasp holder names robot " + std::to_string(h.robot));
      holds_[static_cast<size_t>(h.robot)] = true;
    }
  for (const OcpRobot& r : problem.robots) {
    const auto& model = *r.robot->model;
    check_size("GoalSampler", "q0", r.q0.size(), model.nq());
    dynamics::Workspace ws(model);
    dynamics::forward_kinematics(model, ws, r.q0);
    std::vector<double> lowest;
    for (const auto& group : r.robot->collision.self_groups)
      for (int s = 0; s < static_cast<int>(group.spheres.size()); ++s) {
        const double bottom = dynamics::sphere_center(model, ws, {&group, s}).z() -
                              group.spheres[static_cast<size_t>(s)].radius;
        lowest.push_back(std::min(options_.floor, bottom));
      }
    lowest_.push_back(std::move(lowest));
  }
}

Eigen::VectorXd GoalSampler::random_configuration(size_t robot) {
  const OcpRobot& r = problem_.robots[robot];
  const auto& model = *r.robot->model;
  Eigen::VectorXd q(model.nq());
  for (int j = 0; j < model.nq(); ++j) {
    const auto& joint = model.joint(j);
    double lo = joint.lower, hi = joint.upper;
    if (!(hi - lo <= 2.0 * M_PI)) {
      const double half =
          joint.type == dynamics::JointType::kPrismatic ? options_.platform_box : M_PI;
      lo = std::max(lo, r.q0[j] - half);
      hi = std::min(hi, r.q0[j] + half);
    }
    q[j] = std::uniform_real_distribution<double>(lo, hi)(rng_);
  }
  return q;
}

// Collision-free with the margins, on the grasps, above the floor. `count`: a rejection is
// counted by its reason.
bool GoalSampler::acceptable(const std::vector<Eigen::VectorXd>& q, bool count) {
  const Verification v = verify_configuration(problem_, q);
  const bool collides =
      v.max_position_excess > 0.0 ||
      v.min_collision_distance < settings_.collision_margin + options_.clearance ||
      (problem_.obstacles &&
       v.min_obstacle_clearance < settings_.obstacle_margin + options_.clearance) ||
      v.max_grasp_position_error > 1e-4 || v.max_grasp_orientation_error > 1e-4;
  if (collides) {
    if (count) ++rejections_.collision;
    return false;
  }
  for (size_t r = 0; r < q.size(); ++r) {
    const auto& robot = *problem_.robots[r].robot;
    const auto& model = *robot.model;
    dynamics::Workspace ws(model);
    dynamics::forward_kinematics(model, ws, q[r]);
    bool below = false;
    for (int f : robot.tcp_frames)
      below |= dynamics::frame_placement(model, ws, f).p.z() < options_.floor;
    size_t i = 0;
    for (const auto& group : robot.collision.self_groups)
      for (int s = 0; s < static_cast<int>(group.spheres.size()); ++s, ++i)
        below |= dynamics::sphere_center(model, ws, {&group, s}).z() -
                     group.spheres[static_cast<size_t>(s)].radius <
                 lowest_[r][i];
    if (below) {
      if (count) ++rejections_.floor;
      return false;
    }
  }
  return true;
}

SampledGoal GoalSampler::next() {
  const size_t robots = problem_.robots.size();
  SampledGoal goal;
  for (goal.draws = 1; goal.draws <= options_.max_draws; ++goal.draws) {
    goal.targets.assign(robots, {});
    std::vector<Eigen::VectorXd> q(robots);
    for (size_t r = 0; r < robots; ++r)
      if (!holds_[r]) q[r] = random_configuration(r);
    // Each grasp's workpiece pose, its holders' TCP poses the inverse kinematics targets.
    std::vector<std::vector<FrameTarget>> at(robots);
    for (const Grasp& grasp : problem_.grasps) {
      const dynamics::SE3 centre = workpiece_centre(problem_, grasp);
      std::uniform_real_distribution<double> unit(-1.0, 1.0);
      std::normal_distribution<double> normal;
      FrameTarget pose{grasp.holders.front().frame, centre};
      for (int a = 0; a < 3; ++a) pose.pose.p[a] += options_.position_range * unit(rng_);
      Eigen::Vector3d axis(normal(rng_), normal(rng_), normal(rng_));
      axis.normalize();
      pose.pose.R =
          Eigen::AngleAxisd(options_.angle_range * unit(rng_), axis).toRotationMatrix() * centre.R;
      goal.targets[static_cast<size_t>(grasp.holders.front().robot)].push_back(pose);
      at[static_cast<size_t>(grasp.holders.front().robot)].push_back(pose);
      for (size_t h = 1; h < grasp.holders.size(); ++h) {
        const dynamics::SE3 offset = grasp_offset(problem_, grasp, h);
        FrameTarget derived = pose;
        derived.frame = grasp.holders[h].frame;
        derived.pose.p = pose.pose.p + pose.pose.R * offset.p;
        derived.pose.R = pose.pose.R * offset.R;
        at[static_cast<size_t>(grasp.holders[h].robot)].push_back(derived);
      }
    }
    // Each holding robot's converged inverse kinematics from its start, its home and random
    // seeds.
    std::vector<std::vector<Eigen::VectorXd>> candidates(robots);
    bool reached = true;
    for (size_t r = 0; r < robots && reached; ++r) {
      if (!holds_[r]) {
        candidates[r] = {q[r]};
        continue;
      }
      const auto& robot = *problem_.robots[r].robot;
      dynamics::Workspace ws(*robot.model);
      IkOptions ik;
      ik.restarts = 0;
      ik.joint_weights = robot.acceleration_limits.cwiseInverse();
      for (int s = 0; s < options_.ik_seeds; ++s) {
        const Eigen::VectorXd seed = s == 0                 ? problem_.robots[r].q0
                                     : s == 1 && robot.home ? *robot.home
                                                            : random_configuration(r);
        const IkResult result = solve_ik(*robot.model, ws, at[r], seed, ik);
        if (result.converged) candidates[r].push_back(result.q);
      }
      reached = !candidates[r].empty();
    }
    if (!reached) {
      ++rejections_.inverse_kinematics;
      continue;
    }
    // The combinations of the robots' candidates in order, at most 64.
    std::vector<size_t> pick(robots, 0);
    for (int tried = 0; tried < 64; ++tried) {
      for (size_t r = 0; r < robots; ++r) q[r] = candidates[r][pick[r]];
      if (acceptable(q, tried == 0)) {
        for (size_t r = 0; r < robots; ++r) {
          if (holds_[r]) continue;
          const auto& robot = *problem_.robots[r].robot;
          dynamics::Workspace ws(*robot.model);
          dynamics::forward_kinematics(*robot.model, ws, q[r]);
          for (int f : robot.tcp_frames)
            goal.targets[r].push_back({f, dynamics::frame_placement(*robot.model, ws, f)});
        }
        goal.configuration = q;
        return goal;
      }
      size_t r = 0;
      while (r < robots && ++pick[r] == candidates[r].size()) pick[r++] = 0;
      if (r == robots) break;
    }
  }
  throw Error("goal sampler: no reachable goal in " + std::to_string(options_.max_draws) +
              " draws (" + std::to_string(rejections_.inverse_kinematics) + " out of reach, " +
              std::to_string(rejections_.collision) + " in collision, " +
              std::to_string(rejections_.floor) + " below the floor so far)");
}

OcpProblem with_goal(const OcpProblem& problem, const std::vector<Eigen::VectorXd>& starts,
                     const SampledGoal& goal) {
  if (starts.size() != problem.robots.size() || goal.targets.size() != problem.robots.size())
    throw Error("with_goal: starts and targets are needed for every robot");
  OcpProblem p = problem;
  for (size_t r = 0; r < p.robots.size(); ++r) {
    if (starts[r].size() > 0) p.robots[r].q0 = starts[r];
    p.robots[r].qd0 = {};
    p.robots[r].targets = goal.targets[r];
    p.robots[r].guess_seed = {};
  }
  return p;
}

}  // namespace tandem::planner
