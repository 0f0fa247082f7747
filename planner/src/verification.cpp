#include "tandem/planner/verification.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <string_view>

#include "tandem/dynamics/check.hpp"
#include "tandem/dynamics/collision.hpp"
#include "tandem/dynamics/error.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "tandem/dynamics/rnea.hpp"
#include "tandem/planner/obstacle_filter.hpp"
#include "tandem/planner/obstacle_map.hpp"
#include "tandem/planner/sphere_pairs.hpp"

namespace tandem::planner {

void interpolate(const OcpSolution& solution, size_t robot, double t, Eigen::VectorXd& q,
                 Eigen::VectorXd& qd, Eigen::VectorXd& qdd) {
  const Eigen::VectorXd& times = solution.times;
  const Eigen::Index N = times.size() - 1;
  Eigen::Index k = 0;
  while (k + 1 < N && t > times[k + 1]) ++k;
  const double h = times[k + 1] - times[k];
  const double tau = std::clamp(t - times[k], 0.0, h), s = h > 0 ? tau / h : 0.0;
  const auto& Q = solution.q[robot];
  const auto& V = solution.qd[robot];
  const auto& U = solution.qdd[robot];
  // Views, not copies: the simulator interpolates in its control loop, which must not allocate.
  const auto u0 = U.row(k).transpose(), u1 = U.row(k + 1).transpose();
  if (!solution.qdd_mid.empty()) {
    // Hermite-Simpson: the acceleration quadratic through u0, u_m, u1, integrated exactly.
    const auto um = solution.qdd_mid[robot].row(k).transpose();
    qdd = u0 * (2 * s * s - 3 * s + 1) + um * (4 * s - 4 * s * s) + u1 * (2 * s * s - s);
    const double s2 = s * s, s3 = s2 * s, s4 = s3 * s;
    qd = V.row(k).transpose() + h * (u0 * (2 * s3 / 3 - 1.5 * s2 + s) + um * (2 * s2 - 4 * s3 / 3) +
                                     u1 * (2 * s3 / 3 - 0.5 * s2));
    q = Q.row(k).transpose() + h * s * V.row(k).transpose() +
        h * h *
            (u0 * (s4 / 6 - s3 / 2 + s2 / 2) + um * (2 * s3 / 3 - s4 / 3) + u1 * (s4 / 6 - s3 / 6));
    return;
  }
  qdd = u0 + s * (u1 - u0);
  qd = V.row(k).transpose() + u0 * tau + (u1 - u0) * (0.5 * tau * s);
  // Cubic Hermite of positions and velocities at the two knots.
  const double h00 = 2 * s * s * s - 3 * s * s + 1, h10 = s * s * s - 2 * s * s + s;
  const double h01 = -2 * s * s * s + 3 * s * s, h11 = s * s * s - s * s;
  q = h00 * Q.row(k).transpose() + h10 * h * V.row(k).transpose() + h01 * Q.row(k + 1).transpose() +
      h11 * h * V.row(k + 1).transpose();
}

namespace {
// Every sphere's centre in the world, group by group (the distances below need no gradient: one
// placement per sphere rather than two point Jacobians per pair, a tenth of the verification's
// time for robot A's 10x resampling).
void place_spheres(const dynamics::Model& model, const dynamics::Workspace& ws,
                   const std::vector<dynamics::SphereGroup>& groups,
                   std::vector<std::vector<Eigen::Vector3d>>& centers) {
  centers.resize(groups.size());
  for (size_t g = 0; g < groups.size(); ++g) {
    centers[g].resize(groups[g].spheres.size());
    for (size_t s = 0; s < groups[g].spheres.size(); ++s)
      centers[g][s] = dynamics::sphere_center(model, ws, {&groups[g], static_cast<int>(s)});
  }
}

// What dynamics::sphere_distance computes, from the centres.
double surface_distance(const dynamics::Sphere& a, const Eigen::Vector3d& ca,
                        const dynamics::Sphere& b, const Eigen::Vector3d& cb) {
  return (ca - cb).norm() - a.radius - b.radius;
}

std::string at_time(const std::string& what, double t) {
  std::ostringstream s;
  s << what << " at t = " << t << " s";
  return s.str();
}

// Where a worst value is, as names, made a string once at the end: the worst values change at
// many samples, and formatting each one took a third of the verification's time.
struct Where {
  std::array<std::string_view, 4> words{};
  std::array<const char*, 3> between{" ", " ", " "};
  double t = 0.0;
  void into(std::string& text) const {
    if (words[0].empty()) return;
    std::string what(words[0]);
    for (size_t i = 1; i < words.size(); ++i)
      if (!words[i].empty()) (what += between[i - 1]) += words[i];
    text = at_time(what, t);
  }
};

// Robot r's spheres (placed in ws) against the octree's occupied leaves near them: each leaf's
// box, or for a pruned leaf that reaches below the floor or into the self filter, its voxels.
void check_obstacles(const ObstacleMap& map, const std::vector<ObstacleSphere>& spheres,
                     const OcpRobot& robot, int r, const dynamics::Workspace& ws, double t,
                     Verification& v) {
  const octomap::OcTree& tree = map.octree();
  const SelfFilter& filter = map.filter();
  const double res = map.resolution(), floor = map.options().floor;
  for (const ObstacleSphere& s : spheres) {
    if (s.robot != r) continue;
    const Eigen::Vector3d c = dynamics::sphere_center(*robot.robot->model, ws, s.sphere);
    const double radius = s.sphere.sphere().radius, reach = radius + kObstacleReach;
    double best2 = reach * reach;
    Eigen::Vector3d nearest = c;
    auto test = [&](const Eigen::Vector3d& lo, double edge, bool whole) {
      const double d2 = box_distance_squared(c, lo, Eigen::Vector3d::Constant(edge));
      if (d2 >= best2) return;
      if (!whole && (lo.z() + edge <= floor + 1e-9 * res || filter.excludes(lo, edge))) return;
      best2 = d2;
      nearest = c.cwiseMax(lo).cwiseMin((lo.array() + edge).matrix());
    };
    const octomap::point3d bmin(static_cast<float>(c.x() - reach),
                                static_cast<float>(c.y() - reach),
                                static_cast<float>(c.z() - reach));
    const octomap::point3d bmax(static_cast<float>(c.x() + reach),
                                static_cast<float>(c.y() + reach),
                                static_cast<float>(c.z() + reach));
    for (auto it = tree.begin_leafs_bbx(bmin, bmax), end = tree.end_leafs_bbx(); it != end; ++it) {
      if (!tree.isNodeOccupied(*it)) continue;
      const double size = it.getSize();
      const Eigen::Vector3d lo(it.getX() - 0.5 * size, it.getY() - 0.5 * size,
                               it.getZ() - 0.5 * size);
      if (box_distance_squared(c, lo, Eigen::Vector3d::Constant(size)) >= best2) continue;
      const bool whole = lo.z() > floor && !filter.excludes(lo, size);
      const int side = static_cast<int>(std::lround(size / res));
      if (whole || side == 1) {
        test(lo, size, whole);
        continue;
      }
      for (int z = 0; z < side; ++z)
        for (int y = 0; y < side; ++y)
          for (int x = 0; x < side; ++x) test(lo + res * Eigen::Vector3d(x, y, z), res, false);
    }
    const double clearance = std::sqrt(best2) - radius;
    if (clearance < v.min_obstacle_clearance && best2 < reach * reach) {
      v.min_obstacle_clearance = clearance;
      std::ostringstream where;
      where << robot.robot->name << " " << s.sphere.group->name << " and the voxel at ("
            << nearest.x() << ", " << nearest.y() << ", " << nearest.z() << ")";
      v.obstacle_where = at_time(where.str(), t);
    }
  }
}
}  // namespace

Verification verify(const OcpProblem& problem, const OcpSolution& solution, int resample,
                    bool torques) {
  const auto& robots = problem.robots;
  // Every pair, whatever the settings screen: verification is the last word.
  const std::vector<SpherePair> pairs = sphere_pairs(robots, true, true);
  // Robot r's self pairs are pairs[self[r], self[r + 1]), the inter-robot ones follow.
  std::vector<size_t> self(robots.size() + 1, 0);
  for (size_t r = 0; r < robots.size(); ++r)
    self[r + 1] = static_cast<size_t>(
        std::find_if(
            pairs.begin() + static_cast<std::ptrdiff_t>(self[r]), pairs.end(),
            [r](const SpherePair& p) { return p.ra != static_cast<int>(r) || p.rb != p.ra; }) -
        pairs.begin());
  Verification v;
  v.max_bound_violation = -std::numeric_limits<double>::infinity();
  v.max_position_excess = v.max_rate_excess = -std::numeric_limits<double>::infinity();
  v.min_collision_distance = std::numeric_limits<double>::infinity();
  v.max_payload = std::numeric_limits<double>::infinity();
  const int samples = static_cast<int>(solution.times.size() - 1) * resample;
  v.samples = samples + 1;
  const std::vector<ObstacleSphere> spheres =
      problem.obstacles ? obstacle_spheres(problem) : std::vector<ObstacleSphere>{};
  Where bound_where, position_where, rate_where, torque_where, effort_where, payload_where,
      collision_where;
  for (size_t r = 0; r < robots.size(); ++r) {
    const auto& robot = *robots[r].robot;
    const auto& model = *robot.model;
    dynamics::Workspace ws(model);
    Eigen::VectorXd q, qd, qdd, tau_per_kg(model.nv()), tau_load;
    std::vector<std::vector<Eigen::Vector3d>> centers;
    // Where a workpiece's weight acts: the robot's grasp holders with their share of their
    // grasp's weight, or without grasps every TCP of the robot with an equal share (a payload
    // the robot carries alone).
    struct Holder {
      int frame;
      double share;  ///< of the workpiece's weight
      double mass;   ///< kg, the workpiece's
    };
    std::vector<Holder> holders;
    for (const auto& grasp : problem.grasps)
      for (const auto& h : grasp.holders)
        if (h.robot == static_cast<int>(r))
          holders.push_back({h.frame, 1.0 / static_cast<double>(grasp.holders.size()), grasp.mass});
    if (problem.grasps.empty())
      for (int f : robot.tcp_frames)
        holders.push_back({f, 1.0 / static_cast<double>(robot.tcp_frames.size()), 0.0});
    const size_t first_tcp = v.tcp_path_lengths.size();
    v.tcp_path_lengths.resize(first_tcp + robot.tcp_frames.size(), 0.0);
    std::vector<Eigen::Vector3d> previous(robot.tcp_frames.size());
    for (int i = 0; i <= samples; ++i) {
      const double t = solution.t_opt * i / samples;
      interpolate(solution, r, t, q, qd, qdd);
      for (int j = 0; j < model.nv(); ++j) {
        const auto& joint = model.joint(j);
        const std::pair<double, const char*> excess[] = {
            {std::max(joint.lower - q[j], q[j] - joint.upper), "position"},
            {std::abs(qd[j]) - joint.velocity_limit, "velocity"},
            // FD limits only the platform joints' accelerations; the arm's are the torque ratio's.
            {solution.model == DynamicsModel::kForwardDynamics &&
                     std::find(robot.platform_joints.begin(), robot.platform_joints.end(), j) ==
                         robot.platform_joints.end()
                 ? 0.0
                 : std::abs(qdd[j]) - robot.acceleration_limits[j],
             "acceleration"}};
        for (const auto& [amount, kind] : excess)
          if (amount > v.max_bound_violation) {
            v.max_bound_violation = amount;
            bound_where = {{robot.name, "joint", joint.name, kind}, {" ", " ", " "}, t};
          }
        if (excess[0].first > v.max_position_excess) {
          v.max_position_excess = excess[0].first;
          position_where = {{robot.name, "joint", joint.name, "position"}, {" ", " ", " "}, t};
        }
        const double limits[] = {joint.velocity_limit, robot.acceleration_limits[j]};
        for (int kind = 1; kind <= 2; ++kind) {
          const double fraction = excess[kind].first / limits[kind - 1];
          if (fraction > v.max_rate_excess) {
            v.max_rate_excess = fraction;
            v.rate_limit = limits[kind - 1];
            rate_where = {
                {robot.name, "joint", joint.name, excess[kind].second}, {" ", " ", " "}, t};
          }
        }
      }
      if (!torques) {
        dynamics::forward_kinematics(model, ws, q);
      } else {
        const Eigen::VectorXd tau = dynamics::rnea(model, ws, q, qd, qdd);
        // A workpiece's weight at the holders adds torques linear in its mass: tau + m tau_per_kg.
        // The torque ratio counts the workpieces' actual weight (the paper's wrench, Sec. V B).
        tau_per_kg.setZero();
        tau_load = tau;
        for (const Holder& h : holders) {
          const auto& J = dynamics::frame_jacobian(model, ws, h.frame,
                                                   dynamics::ReferenceFrame::kLocalWorldAligned);
          tau_per_kg -= J.topRows<3>().transpose() * (h.share * model.gravity());
          tau_load -= J.topRows<3>().transpose() * (h.share * h.mass * model.gravity());
        }
        for (int j = 0; j < model.nv(); ++j) {
          const double ratio = std::abs(tau_load[j]) / model.joint(j).effort_limit;
          if (ratio > v.max_torque_ratio) {
            v.max_torque_ratio = ratio;
            torque_where = {{robot.name, "joint", model.joint(j).name}, {" ", " ", " "}, t};
          }
          if (solution.model == DynamicsModel::kForwardDynamics && ratio > v.max_effort_ratio &&
              std::find(robot.platform_joints.begin(), robot.platform_joints.end(), j) ==
                  robot.platform_joints.end()) {
            v.max_effort_ratio = ratio;
            effort_where = {{robot.name, "joint", model.joint(j).name}, {" ", " ", " "}, t};
          }
        }
        for (int j = 0; j < model.nv(); ++j) {
          const double e = model.joint(j).effort_limit, t1 = tau_per_kg[j];
          if (std::abs(t1) < 1e-12) continue;
          const double m = std::max(0.0, (e - (t1 > 0 ? tau[j] : -tau[j])) / std::abs(t1));
          if (m < v.max_payload) {
            v.max_payload = m;
            payload_where = {{robot.name, "joint", model.joint(j).name}, {" ", " ", " "}, t};
          }
        }
      }
      for (size_t c = 0; c < robot.tcp_frames.size(); ++c) {
        const Eigen::Vector3d p = dynamics::frame_placement(model, ws, robot.tcp_frames[c]).p;
        if (i > 0) v.tcp_path_lengths[first_tcp + c] += (p - previous[c]).norm();
        previous[c] = p;
      }
      // Every body is placed at q: the collision spheres read those placements.
      const auto& collision = robot.collision;
      place_spheres(model, ws, collision.self_groups, centers);
      for (size_t pi = self[r]; pi < self[r + 1]; ++pi) {
        const SpherePair& p = pairs[pi];
        const double d = surface_distance(
            p.a.sphere(), centers[static_cast<size_t>(p.ga)][static_cast<size_t>(p.a.index)],
            p.b.sphere(), centers[static_cast<size_t>(p.gb)][static_cast<size_t>(p.b.index)]);
        if (d < v.min_collision_distance) {
          v.min_collision_distance = d;
          collision_where = {{robot.name, p.a.group->name, p.b.group->name}, {" ", "/", " "}, t};
        }
      }
      if (problem.obstacles)
        check_obstacles(*problem.obstacles, spheres, robots[r], static_cast<int>(r), ws, t, v);
    }
    // Each target at the knot that ends its phase: the knot nearest the phase's end time (a
    // re-solve's first phase has fewer intervals than the others).
    for (const auto& target : robots[r].targets) {
      const double end = solution.phase_durations.size() == 0
                             ? solution.t_opt
                             : solution.phase_durations.head(target.waypoint + 1).sum();
      Eigen::Index knot = 0;
      (solution.times.array() - end).abs().minCoeff(&knot);
      dynamics::forward_kinematics(model, ws, solution.q[r].row(knot).transpose());
      const dynamics::SE3 T = dynamics::frame_placement(model, ws, target.frame);
      v.terminal_position_error = std::max(v.terminal_position_error, (T.p - target.pose.p).norm());
      if (target.orientation)
        v.terminal_orientation_error =
            std::max(v.terminal_orientation_error, rotation_error(T.R, target.pose.R).norm());
    }
  }
  // Inter-robot pairs and grasps: every robot at the same time sample.
  std::vector<dynamics::Workspace> ws;
  for (const auto& r : robots) ws.emplace_back(*r.robot->model);
  std::vector<dynamics::SE3> offsets;
  for (const auto& grasp : problem.grasps)
    for (size_t h = 1; h < grasp.holders.size(); ++h)
      offsets.push_back(grasp_offset(problem, grasp, h));
  Eigen::VectorXd q, qd, qdd;
  std::vector<std::vector<std::vector<Eigen::Vector3d>>> centers(robots.size());
  struct {
    size_t grasp = 0, holder = 0;
    double t = -1.0;
  } grasp_at;
  for (int i = 0; i <= samples && (robots.size() > 1 || !offsets.empty()); ++i) {
    const double t = solution.t_opt * i / samples;
    for (size_t r = 0; r < robots.size(); ++r) {
      interpolate(solution, r, t, q, qd, qdd);
      const auto& robot = *robots[r].robot;
      dynamics::forward_kinematics(*robot.model, ws[r], q);
      place_spheres(*robot.model, ws[r], robot.collision.inter_robot_groups, centers[r]);
    }
    for (size_t pi = self.back(); pi < pairs.size(); ++pi) {
      const SpherePair& p = pairs[pi];
      const auto ra = static_cast<size_t>(p.ra), rb = static_cast<size_t>(p.rb);
      const double d = surface_distance(
          p.a.sphere(), centers[ra][static_cast<size_t>(p.ga)][static_cast<size_t>(p.a.index)],
          p.b.sphere(), centers[rb][static_cast<size_t>(p.gb)][static_cast<size_t>(p.b.index)]);
      if (d < v.min_collision_distance) {
        v.min_collision_distance = d;
        collision_where = {
            {robots[ra].robot->name, p.a.group->name, robots[rb].robot->name, p.b.group->name},
            {" ", "/", " "},
            t};
      }
    }
    // Each holder against the first, in the first's TCP frame (rigid) or by distance (paper).
    size_t link = 0;
    for (size_t g = 0; g < problem.grasps.size(); ++g) {
      const auto& grasp = problem.grasps[g];
      const auto& first = grasp.holders.front();
      const auto ri = static_cast<size_t>(first.robot);
      const dynamics::SE3 Ti =
          dynamics::frame_placement(*robots[ri].robot->model, ws[ri], first.frame);
      for (size_t h = 1; h < grasp.holders.size(); ++h, ++link) {
        const auto rj = static_cast<size_t>(grasp.holders[h].robot);
        const dynamics::SE3 Tj =
            dynamics::frame_placement(*robots[rj].robot->model, ws[rj], grasp.holders[h].frame);
        const dynamics::SE3& offset = offsets[link];
        const double position = grasp.form == GraspForm::kRigid
                                    ? (Ti.R.transpose() * (Tj.p - Ti.p) - offset.p).norm()
                                    : std::abs((Tj.p - Ti.p).norm() - offset.p.norm());
        const double angle = rotation_error(Ti.R.transpose() * Tj.R, offset.R).norm();
        if (position > v.max_grasp_position_error || angle > v.max_grasp_orientation_error) {
          v.max_grasp_position_error = std::max(v.max_grasp_position_error, position);
          v.max_grasp_orientation_error = std::max(v.max_grasp_orientation_error, angle);
          grasp_at = {g, h, t};
        }
      }
    }
  }
  if (grasp_at.t >= 0.0)
    v.grasp_where = at_time(
        "grasp " + std::to_string(grasp_at.grasp) + " holder " + std::to_string(grasp_at.holder),
        grasp_at.t);
  bound_where.into(v.bound_where);
  position_where.into(v.position_where);
  rate_where.into(v.rate_where);
  torque_where.into(v.torque_where);
  effort_where.into(v.effort_where);
  payload_where.into(v.payload_where);
  collision_where.into(v.collision_where);
  return v;
}

Verification verify_configuration(const OcpProblem& problem,
                                  const std::vector<Eigen::VectorXd>& q) {
  if (q.size() != problem.robots.size())
    throw Error("verify_configuration: " + std::to_string(q.size()) + " configurations for " +
                std::to_string(problem.robots.size()) + " robots");
  OcpProblem at = problem;
  OcpSolution rest;
  rest.times = Eigen::Vector2d(0.0, 1.0);
  rest.t_opt = 1.0;
  rest.phase_durations = Eigen::VectorXd::Ones(1);
  for (size_t r = 0; r < q.size(); ++r) {
    const auto nv = problem.robots[r].robot->model->nv();
    check_size("verify_configuration", "q", q[r].size(), nv);
    at.robots[r].targets.clear();
    rest.q.push_back(q[r].transpose().replicate(2, 1));
    rest.qd.push_back(Eigen::MatrixXd::Zero(2, nv));
    rest.qdd.push_back(rest.qd.back());
    rest.u.push_back(rest.qd.back());
  }
  return verify(at, rest, 1, /*torques=*/false);
}

// Measured (bench/README.md, "Goal sweeps"): plans whose spheres stay clear bulge up to 1.9 % of
// a velocity limit between knots (robot_a_waypoints, 20 intervals a phase; 1.7 % over robot A's
// 200-goal sweep, 0.5 % on the panel's); plans that pass through themselves between knots, 3.8
// to 18 %. Spheres of INT plans cut the corners of active pairs by 2e-7 m at most, FD's by 2e-5.
VerificationTolerances offline_tolerances() {
  VerificationTolerances t;
  t.rate = 0.03;
  t.collision = 1e-4;
  t.torque = 0.05;  // FD's efforts between knots bulge like its velocities (0.16 % measured)
  return t;
}

std::vector<VerificationFailure> verification_failures(const OcpProblem& problem,
                                                       const OcpSettings& settings,
                                                       const Verification& v,
                                                       const VerificationTolerances& tolerances) {
  std::vector<VerificationFailure> failures;
  auto fail = [&](const char* check, const auto&... words) {
    std::ostringstream s;
    (s << ... << words);
    failures.push_back({check, s.str()});
  };
  if (v.max_position_excess > tolerances.position)
    fail("bounds", v.position_where, " beyond its limit by ", v.max_position_excess);
  if (v.max_rate_excess > tolerances.rate)
    fail("bounds", v.rate_where, " beyond its limit by ", v.max_rate_excess * v.rate_limit, " (",
         100.0 * v.max_rate_excess, " % of it)");
  const double least = settings.collision_margin - settings.start_overlap;
  if (v.min_collision_distance < least - tolerances.collision)
    fail("collision", "collision, ", v.collision_where, " at ", v.min_collision_distance,
         " m (margin ", settings.collision_margin, " m)");
  if (v.min_obstacle_clearance < settings.obstacle_margin - tolerances.obstacle)
    fail("obstacle", "obstacle clearance ", v.min_obstacle_clearance, " m, below the margin ",
         settings.obstacle_margin, " m: ", v.obstacle_where, " (",
         problem.obstacles ? problem.obstacles->source() : std::string("no map"), ")");
  if (v.max_grasp_position_error > tolerances.grasp_position ||
      v.max_grasp_orientation_error > tolerances.grasp_orientation)
    fail("grasp", "grasp error ", v.max_grasp_position_error, " m, ", v.max_grasp_orientation_error,
         " rad at ", v.grasp_where);
  if (v.terminal_position_error > tolerances.terminal_position ||
      v.terminal_orientation_error > tolerances.terminal_orientation)
    fail("target", "the plan ends ", v.terminal_position_error, " m, ",
         v.terminal_orientation_error, " rad from its targets");
  if (settings.model == DynamicsModel::kForwardDynamics &&
      v.max_effort_ratio > 1.0 + tolerances.torque)
    fail("torque", v.effort_where, " at ", v.max_effort_ratio, " times its effort limit");
  return failures;
}

std::string verification_failure(const OcpProblem& problem, const OcpSettings& settings,
                                 const Verification& v, const VerificationTolerances& tolerances) {
  std::string text;
  for (const VerificationFailure& f : verification_failures(problem, settings, v, tolerances))
    text += (text.empty() ? "verification: " : "; ") + f.words;
  return text;
}

Verification verify_motion(const OcpProblem& problem, double period,
                           const std::vector<std::vector<Eigen::VectorXd>>& q,
                           const std::vector<std::vector<Eigen::VectorXd>>& qd) {
  if (q.size() != problem.robots.size() || qd.size() != q.size() || q.empty() ||
      q.front().size() < 2)
    throw Error("verify_motion: states of every robot, two samples at least, are needed");
  OcpSolution motion;
  const auto n = static_cast<Eigen::Index>(q.front().size());
  motion.times = Eigen::VectorXd::LinSpaced(n, 0.0, period * static_cast<double>(n - 1));
  motion.t_opt = motion.times[n - 1];
  motion.phase_durations = Eigen::VectorXd::Constant(1, motion.t_opt);
  for (size_t r = 0; r < q.size(); ++r) {
    const auto nv = problem.robots[r].robot->model->nv();
    if (static_cast<Eigen::Index>(q[r].size()) != n || qd[r].size() != q[r].size())
      throw Error("verify_motion: robots sampled at different instants");
    Eigen::MatrixXd Q(n, nv), QD(n, nv);
    for (Eigen::Index k = 0; k < n; ++k) {
      Q.row(k) = q[r][static_cast<size_t>(k)].transpose();
      QD.row(k) = qd[r][static_cast<size_t>(k)].transpose();
    }
    motion.q.push_back(Q);
    motion.qd.push_back(QD);
    motion.qdd.push_back(Eigen::MatrixXd::Zero(n, nv));
    motion.u.push_back(motion.qdd.back());
  }
  OcpProblem end = problem;
  for (auto& r : end.robots) {
    int last = 0;
    for (const auto& t : r.targets) last = std::max(last, t.waypoint);
    std::vector<FrameTarget> targets;
    for (auto t : r.targets)
      if (t.waypoint == last) {
        t.waypoint = 0;
        targets.push_back(t);
      }
    r.targets = targets;
  }
  return verify(end, motion, 1);
}

}  // namespace tandem::planner
