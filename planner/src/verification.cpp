#include "tandem/planner/verification.hpp"

#include <cmath>
#include <sstream>

#include "tandem/dynamics/collision.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "tandem/dynamics/rnea.hpp"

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
  const Eigen::VectorXd u0 = U.row(k).transpose(), u1 = U.row(k + 1).transpose();
  qdd = u0 + s * (u1 - u0);
  qd = V.row(k).transpose() + u0 * tau + (u1 - u0) * (0.5 * tau * s);
  // Cubic Hermite of positions and velocities at the two knots.
  const double h00 = 2 * s * s * s - 3 * s * s + 1, h10 = s * s * s - 2 * s * s + s;
  const double h01 = -2 * s * s * s + 3 * s * s, h11 = s * s * s - s * s;
  q = h00 * Q.row(k).transpose() + h10 * h * V.row(k).transpose() + h01 * Q.row(k + 1).transpose() +
      h11 * h * V.row(k + 1).transpose();
}

namespace {
std::string at_time(const std::string& what, double t) {
  std::ostringstream s;
  s << what << " at t = " << t << " s";
  return s.str();
}
}  // namespace

Verification verify(const std::vector<OcpRobot>& robots, const OcpSolution& solution,
                    int resample) {
  Verification v;
  v.max_bound_violation = -std::numeric_limits<double>::infinity();
  v.min_collision_distance = std::numeric_limits<double>::infinity();
  v.max_payload = std::numeric_limits<double>::infinity();
  const int samples = static_cast<int>(solution.times.size() - 1) * resample;
  v.samples = samples + 1;
  for (size_t r = 0; r < robots.size(); ++r) {
    const auto& robot = *robots[r].robot;
    const auto& model = *robot.model;
    dynamics::Workspace ws(model);
    Eigen::VectorXd q, qd, qdd, gradient(model.nv()), tau_per_kg(model.nv());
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
            {std::abs(qdd[j]) - robot.acceleration_limits[j], "acceleration"}};
        for (const auto& [amount, kind] : excess)
          if (amount > v.max_bound_violation) {
            v.max_bound_violation = amount;
            v.bound_where = at_time(robot.name + " joint " + joint.name + " " + kind, t);
          }
      }
      const Eigen::VectorXd tau = dynamics::rnea(model, ws, q, qd, qdd);
      for (int j = 0; j < model.nv(); ++j) {
        const double ratio = std::abs(tau[j]) / model.joint(j).effort_limit;
        if (ratio > v.max_torque_ratio) {
          v.max_torque_ratio = ratio;
          v.torque_where = at_time(robot.name + " joint " + model.joint(j).name, t);
        }
      }
      // A payload's weight at the TCPs adds torques linear in its mass: tau + m tau_per_kg.
      tau_per_kg.setZero();
      for (size_t c = 0; c < robot.tcp_frames.size(); ++c) {
        const auto& J = dynamics::frame_jacobian(model, ws, robot.tcp_frames[c],
                                                 dynamics::ReferenceFrame::kLocalWorldAligned);
        const Eigen::Vector3d weight_per_kg = model.gravity() / robot.tcp_frames.size();
        tau_per_kg -= J.topRows<3>().transpose() * weight_per_kg;
        const Eigen::Vector3d p = dynamics::frame_placement(model, ws, robot.tcp_frames[c]).p;
        if (i > 0) v.tcp_path_lengths[first_tcp + c] += (p - previous[c]).norm();
        previous[c] = p;
      }
      for (int j = 0; j < model.nv(); ++j) {
        const double e = model.joint(j).effort_limit, t1 = tau_per_kg[j];
        if (std::abs(t1) < 1e-12) continue;
        const double m = std::max(0.0, (e - (t1 > 0 ? tau[j] : -tau[j])) / std::abs(t1));
        if (m < v.max_payload) {
          v.max_payload = m;
          v.payload_where = at_time(robot.name + " joint " + model.joint(j).name, t);
        }
      }
      // rnea placed every body at q: the collision spheres read those placements.
      const auto& collision = robot.collision;
      for (const auto& [ga, gb] : collision.self_pairs) {
        const auto& A = collision.self_groups[static_cast<size_t>(ga)];
        const auto& B = collision.self_groups[static_cast<size_t>(gb)];
        for (int sa = 0; sa < static_cast<int>(A.spheres.size()); ++sa)
          for (int sb = 0; sb < static_cast<int>(B.spheres.size()); ++sb) {
            const double d = dynamics::sphere_distance(model, ws, {&A, sa}, {&B, sb}, gradient);
            if (d < v.min_collision_distance) {
              v.min_collision_distance = d;
              v.collision_where = at_time(robot.name + " " + A.name + "/" + B.name, t);
            }
          }
      }
    }
    // Each target at the knot that ends its phase.
    const auto phases = std::max<Eigen::Index>(1, solution.phase_durations.size());
    const Eigen::Index per_phase = (solution.times.size() - 1) / phases;
    for (const auto& target : robots[r].targets) {
      dynamics::forward_kinematics(
          model, ws, solution.q[r].row((target.waypoint + 1) * per_phase).transpose());
      const dynamics::SE3 T = dynamics::frame_placement(model, ws, target.frame);
      v.terminal_position_error = std::max(v.terminal_position_error, (T.p - target.pose.p).norm());
      if (target.orientation)
        v.terminal_orientation_error =
            std::max(v.terminal_orientation_error, rotation_error(T.R, target.pose.R).norm());
    }
  }
  // Inter-robot pairs: both robots at the same time sample.
  for (size_t ra = 0; ra < robots.size(); ++ra)
    for (size_t rb = ra + 1; rb < robots.size(); ++rb) {
      const auto& A = *robots[ra].robot;
      const auto& B = *robots[rb].robot;
      dynamics::Workspace wa(*A.model), wb(*B.model);
      Eigen::VectorXd q, qd, qdd, ga(A.model->nv()), gb(B.model->nv());
      for (int i = 0; i <= samples; ++i) {
        const double t = solution.t_opt * i / samples;
        interpolate(solution, ra, t, q, qd, qdd);
        dynamics::forward_kinematics(*A.model, wa, q);
        interpolate(solution, rb, t, q, qd, qdd);
        dynamics::forward_kinematics(*B.model, wb, q);
        for (const auto& GA : A.collision.inter_robot_groups)
          for (const auto& GB : B.collision.inter_robot_groups)
            for (int sa = 0; sa < static_cast<int>(GA.spheres.size()); ++sa)
              for (int sb = 0; sb < static_cast<int>(GB.spheres.size()); ++sb) {
                const double d = dynamics::sphere_distance(*A.model, wa, {&GA, sa}, *B.model, wb,
                                                           {&GB, sb}, ga, gb);
                if (d < v.min_collision_distance) {
                  v.min_collision_distance = d;
                  v.collision_where =
                      at_time(A.name + " " + GA.name + "/" + B.name + " " + GB.name, t);
                }
              }
      }
    }
  return v;
}

}  // namespace tandem::planner
