#include "ocp_setup.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "shooting_nlp.hpp"
#include "tandem/dynamics/error.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "tandem/planner/ik.hpp"
#include "tandem/planner/reachability.hpp"

namespace tandem::planner {

dynamics::SE3 grasp_offset(const OcpProblem& problem, const Grasp& grasp, size_t holder) {
  if (holder == 0 || holder >= grasp.holders.size()) throw Error("grasp holder index out of range");
  if (!grasp.offsets.empty()) {
    if (grasp.offsets.size() + 1 != grasp.holders.size())
      throw Error("grasp offsets do not match its holders");
    return grasp.offsets[holder - 1];
  }
  auto start_pose = [&](const GraspHolder& h) {
    if (h.robot < 0 || h.robot >= static_cast<int>(problem.robots.size()))
      throw Error("grasp holder names robot " + std::to_string(h.robot) + " of " +
                  std::to_string(problem.robots.size()));
    const OcpRobot& r = problem.robots[static_cast<size_t>(h.robot)];
    dynamics::Workspace ws(*r.robot->model);
    dynamics::forward_kinematics(*r.robot->model, ws, r.q0);
    return dynamics::frame_placement(*r.robot->model, ws, h.frame);
  };
  const dynamics::SE3 Ti = start_pose(grasp.holders.front());
  const dynamics::SE3 Tj = start_pose(grasp.holders[holder]);
  dynamics::SE3 offset;
  offset.R = Ti.R.transpose() * Tj.R;
  offset.p = Ti.R.transpose() * (Tj.p - Ti.p);
  return offset;
}

std::vector<std::vector<FrameTarget>> inverse_kinematics_targets(const OcpProblem& problem) {
  const auto& robots = problem.robots;
  std::vector<std::vector<FrameTarget>> targets(robots.size());
  for (size_t i = 0; i < robots.size(); ++i) targets[i] = robots[i].targets;
  for (const Grasp& grasp : problem.grasps) {
    const GraspHolder& first = grasp.holders.front();
    for (size_t h = 1; h < grasp.holders.size(); ++h) {
      const dynamics::SE3 offset = grasp_offset(problem, grasp, h);
      for (const auto& t : robots[static_cast<size_t>(first.robot)].targets) {
        if (t.frame != first.frame) continue;
        FrameTarget derived = t;
        derived.frame = grasp.holders[h].frame;
        derived.pose.p = t.pose.p + t.pose.R * offset.p;
        derived.pose.R = t.pose.R * offset.R;
        targets[static_cast<size_t>(grasp.holders[h].robot)].push_back(derived);
      }
    }
  }
  return targets;
}

namespace internal {
namespace {

// Empty when grasp g is well formed: holders are TCPs of the problem's robots, each holding one
// workpiece, the first holder's targets have orientations and the others have none.
std::string describe_grasp_problem(const OcpProblem& problem, size_t g,
                                   std::vector<std::pair<int, int>>& held) {
  const Grasp& grasp = problem.grasps[g];
  const std::string name = "grasp " + std::to_string(g);
  if (grasp.holders.size() < 2) return name + ": needs at least two holders";
  if (!std::isfinite(grasp.mass) || grasp.mass < 0.0) return name + ": mass must be >= 0";
  if (!grasp.offsets.empty() && grasp.offsets.size() + 1 != grasp.holders.size())
    return name + ": " + std::to_string(grasp.offsets.size()) + " offsets for " +
           std::to_string(grasp.holders.size()) + " holders";
  for (size_t h = 0; h < grasp.holders.size(); ++h) {
    const GraspHolder& holder = grasp.holders[h];
    if (holder.robot < 0 || holder.robot >= static_cast<int>(problem.robots.size()))
      return name + ": holder " + std::to_string(h) + " names robot " +
             std::to_string(holder.robot) + " of " + std::to_string(problem.robots.size());
    const auto& robot = *problem.robots[static_cast<size_t>(holder.robot)].robot;
    if (holder.frame < 0 || holder.frame >= static_cast<int>(robot.model->frames().size()))
      return name + ": holder " + std::to_string(h) + " has no valid frame";
    const std::pair<int, int> key{holder.robot, holder.frame};
    if (std::find(held.begin(), held.end(), key) != held.end())
      return name + ": robot '" + robot.name + "' frame '" + robot.model->frame(holder.frame).name +
             "' already holds a workpiece";
    held.push_back(key);
    for (const auto& t : problem.robots[static_cast<size_t>(holder.robot)].targets) {
      if (t.frame != holder.frame) continue;
      if (h > 0)
        return name + ": robot '" + robot.name + "' frame '" +
               robot.model->frame(holder.frame).name +
               "' has targets of its own; only the first holder's are given, the grasp places "
               "the others";
      if (!t.orientation)
        return name +
               ": the first holder's targets need an orientation, which places the other "
               "holders";
    }
  }
  return "";
}

// m, rad: how far from its targets the guess's inverse kinematics may end.
constexpr double kGuessPositionError = 1e-4;
constexpr double kGuessOrientationError = 1e-3;

// With grasps, a joint-space blend would tear the workpiece apart: the holding robots follow
// instead each first holder's TCP along a smooth pose blend (positions on a line, rotations on
// the geodesic, both timed by 3 s^2 - 2 s^3), the other holders where the grasp puts them, by
// inverse kinematics at every knot from the previous knot. Robots that hold nothing: empty.
std::vector<Eigen::MatrixXd> track_grasps(const OcpProblem& problem, int intervals, int phases) {
  const auto& robots = problem.robots;
  std::vector<Eigen::MatrixXd> tracked(robots.size());
  if (problem.grasps.empty()) return tracked;
  struct Follower {
    GraspHolder holder;
    GraspHolder first;
    dynamics::SE3 offset;
  };
  std::vector<Follower> followers;
  std::vector<bool> holds(robots.size(), false);
  for (const Grasp& g : problem.grasps) {
    for (size_t h = 0; h < g.holders.size(); ++h) {
      holds[static_cast<size_t>(g.holders[h].robot)] = true;
      if (h > 0)
        followers.push_back({g.holders[h], g.holders.front(), grasp_offset(problem, g, h)});
    }
  }
  std::vector<dynamics::Workspace> ws;
  for (const auto& r : robots) ws.emplace_back(*r.robot->model);
  const int K = intervals * phases;
  for (size_t r = 0; r < robots.size(); ++r)
    if (holds[r]) {
      tracked[r].resize(K + 1, robots[r].robot->model->nv());
      tracked[r].row(0) = robots[r].q0.transpose();
    }
  std::vector<IkOptions> local;
  for (const auto& r : robots) {
    local.push_back(guess_ik_options(*r.robot));
    local.back().restarts = 0;  // stay on the branch of the previous knot
  }
  for (int p = 0; p < phases; ++p) {
    // Every own target of a holding robot, from its pose at the phase start.
    std::vector<std::pair<size_t, FrameTarget>> from, to;
    for (size_t r = 0; r < robots.size(); ++r) {
      if (!holds[r]) continue;
      const auto& model = *robots[r].robot->model;
      dynamics::forward_kinematics(model, ws[r], tracked[r].row(p * intervals).transpose());
      for (const auto& t : robots[r].targets)
        if (t.waypoint == p) {
          FrameTarget start = t;
          start.pose = dynamics::frame_placement(model, ws[r], t.frame);
          from.push_back({r, start});
          to.push_back({r, t});
        }
    }
    for (int k = p * intervals + 1; k <= (p + 1) * intervals; ++k) {
      const double u = static_cast<double>(k - p * intervals) / intervals;
      const double s = 3 * u * u - 2 * u * u * u;
      std::vector<std::vector<FrameTarget>> at(robots.size());
      for (size_t i = 0; i < from.size(); ++i) {
        FrameTarget t = to[i].second;
        const dynamics::SE3& a = from[i].second.pose;
        t.pose.p = a.p + s * (t.pose.p - a.p);
        const Eigen::AngleAxisd turn(a.R.transpose() * to[i].second.pose.R);
        t.pose.R = a.R * Eigen::AngleAxisd(s * turn.angle(), turn.axis()).toRotationMatrix();
        at[from[i].first].push_back(t);
      }
      for (const Follower& f : followers)
        for (const auto& t : at[static_cast<size_t>(f.first.robot)])
          if (t.frame == f.first.frame) {
            FrameTarget derived = t;
            derived.frame = f.holder.frame;
            derived.pose.p = t.pose.p + t.pose.R * f.offset.p;
            derived.pose.R = t.pose.R * f.offset.R;
            at[static_cast<size_t>(f.holder.robot)].push_back(derived);
          }
      for (size_t r = 0; r < robots.size(); ++r) {
        if (!holds[r]) continue;
        const Eigen::VectorXd seed = tracked[r].row(k - 1).transpose();
        tracked[r].row(k) =
            (at[r].empty() ? seed
                           : solve_ik(*robots[r].robot->model, ws[r], at[r], seed, local[r]).q)
                .transpose();
      }
    }
  }
  return tracked;
}

}  // namespace

std::string describe_start_problem(const OcpRobot& r, const std::vector<FrameTarget>& targets,
                                   int phases) {
  const auto& model = *r.robot->model;
  if (r.q0.size() != model.nq())
    return "robot '" + r.robot->name + "': start has " + std::to_string(r.q0.size()) +
           " positions, expected " + std::to_string(model.nq());
  for (int j = 0; j < model.nq(); ++j) {
    const auto& joint = model.joint(j);
    if (!std::isfinite(r.q0[j]) || r.q0[j] < joint.lower || r.q0[j] > joint.upper) {
      std::ostringstream s;
      s << "robot '" << r.robot->name << "': start position of joint '" << joint.name
        << "' = " << r.q0[j] << " is outside its limits [" << joint.lower << ", " << joint.upper
        << "]";
      return s.str();
    }
  }
  if (r.qd0.size() > 0 && r.qd0.size() != model.nv())
    return "robot '" + r.robot->name + "': start has " + std::to_string(r.qd0.size()) +
           " velocities, expected " + std::to_string(model.nv());
  for (int j = 0; j < r.qd0.size(); ++j) {
    const auto& joint = model.joint(j);
    if (!std::isfinite(r.qd0[j]) || std::abs(r.qd0[j]) > joint.velocity_limit) {
      std::ostringstream s;
      s << "robot '" << r.robot->name << "': start velocity of joint '" << joint.name
        << "' = " << r.qd0[j] << " is beyond its limit " << joint.velocity_limit;
      return s.str();
    }
  }
  for (int w = 0; w < phases; ++w) {
    bool has = false;
    for (const auto& t : targets) has |= t.waypoint == w;
    if (!has) return "robot '" + r.robot->name + "': no target at waypoint " + std::to_string(w);
  }
  return "";
}

// The NLP of a problem with its guess, or null with `failed` saying why (checks, then inverse
// kinematics of every waypoint).
Ipopt::SmartPtr<CollocationNlp> prepare_nlp(const OcpProblem& problem, const OcpSettings& settings,
                                            std::vector<Number>& guess, OcpSolution& failed) {
  const auto& robots = problem.robots;
  failed.status = OcpStatus::kInvalidStart;
  if (robots.empty() || settings.intervals < 2) {
    failed.message = robots.empty() ? "no robot" : "intervals must be >= 2";
    return nullptr;
  }
  failed.message = describe_transcription_problem(problem, settings);
  if (!failed.message.empty()) return nullptr;
  if (problem.obstacles && settings.transcription == Transcription::kMultipleShooting) {
    failed.message = "multiple shooting does not check obstacle maps: use collocation";
    return nullptr;
  }
  int phases = 0;
  for (const auto& r : robots)
    for (const auto& t : r.targets) {
      if (t.waypoint < 0) {
        failed.message = "robot '" + r.robot->name + "': negative waypoint index";
        return nullptr;
      }
      phases = std::max(phases, t.waypoint + 1);
    }
  if (phases == 0) {
    failed.message = "no target";
    return nullptr;
  }
  std::vector<std::pair<int, int>> held;
  for (size_t g = 0; g < problem.grasps.size(); ++g) {
    failed.message = describe_grasp_problem(problem, g, held);
    if (!failed.message.empty()) return nullptr;
  }
  const std::vector<std::vector<FrameTarget>> ik_targets = inverse_kinematics_targets(problem);
  std::vector<std::vector<Eigen::VectorXd>> q_goal(robots.size());
  for (size_t i = 0; i < robots.size(); ++i) {
    const auto& r = robots[i];
    const std::string start_problem = describe_start_problem(r, ik_targets[i], phases);
    if (!start_problem.empty()) {
      failed.message = start_problem;
      return nullptr;
    }
    // Each waypoint's configuration from the previous one, so the guess moves the least.
    dynamics::Workspace ws(*r.robot->model);
    Eigen::VectorXd seed = r.guess_seed.size() == r.q0.size() ? r.guess_seed : r.q0;
    for (int w = 0; w < phases; ++w) {
      std::vector<FrameTarget> at_w;
      for (const auto& t : ik_targets[i])
        if (t.waypoint == w) at_w.push_back(t);
      std::vector<dynamics::Sphere> world;
      if (settings.inter_robot_collision)
        for (size_t before = 0; before < i; ++before)
          add_world_spheres(*robots[before].robot, q_goal[before][static_cast<size_t>(w)], world);
      const IkResult ik =
          guess_ik(*r.robot, settings, problem.obstacles.get(), ws, at_w, seed, std::move(world));
      // A guess need not be exact (the OCP's terminal constraints are): inverse kinematics
      // that ends 2 um short of its 1 um tolerance is no reason to call a goal unreachable.
      if (!ik.converged && (ik.position_error > kGuessPositionError ||
                            ik.orientation_error > kGuessOrientationError)) {
        std::ostringstream s;
        s << "robot '" << r.robot->name << "': waypoint " << w
          << " is out of reach (closest pose found is " << ik.position_error << " m and "
          << ik.orientation_error << " rad away)";
        failed.status = OcpStatus::kUnreachable;
        failed.message = s.str();
        return nullptr;
      }
      q_goal[i].push_back(ik.q);
      seed = ik.q;
    }
  }

  Ipopt::SmartPtr<internal::CollocationNlp> nlp = new CollocationNlp(
      problem, settings, q_goal, track_grasps(problem, settings.intervals, phases),
      std::vector<int>(static_cast<size_t>(phases), settings.intervals));
  guess = nlp->guess();
  failed.message = nlp->start_collision(guess.data());
  if (!failed.message.empty()) return nullptr;
  return nlp;
}

}  // namespace internal
}  // namespace tandem::planner
