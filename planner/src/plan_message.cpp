#include "tandem/planner/plan_message.hpp"

#include "tandem/dynamics/rnea.hpp"

namespace tandem::planner {

tandem::trajectory_t trajectory_message(const OcpProblem& problem, const OcpSolution& plan,
                                        int64_t plan_id, int64_t goal_id, int64_t state_utime,
                                        int64_t start_utime) {
  tandem::trajectory_t msg{};
  msg.plan_id = plan_id;
  msg.goal_id = goal_id;
  msg.state_utime = state_utime;
  msg.start_utime = start_utime;
  msg.utime = start_utime;
  for (size_t r = 0; r < problem.robots.size(); ++r) {
    const auto& robot = *problem.robots[r].robot;
    const auto& model = *robot.model;
    std::vector<dynamics::FrameWrench> load;
    for (const auto& grasp : problem.grasps)
      for (const auto& h : grasp.holders)
        if (h.robot == static_cast<int>(r)) {
          dynamics::FrameWrench w;
          w.frame = h.frame;
          w.wrench.head<3>() =
              grasp.mass / static_cast<double>(grasp.holders.size()) * model.gravity();
          load.push_back(w);
        }
    dynamics::Workspace ws(model);
    tandem::robot_trajectory_t t{};
    t.robot_id = robot.name;
    t.num_joints = model.nv();
    for (const auto& j : model.joints()) t.joint_names.push_back(j.name);
    t.num_knots = static_cast<int32_t>(plan.times.size());
    for (Eigen::Index k = 0; k < plan.times.size(); ++k) {
      t.t.push_back(plan.times[k]);
      const Eigen::VectorXd q = plan.q[r].row(k).transpose(), qd = plan.qd[r].row(k).transpose(),
                            qdd = plan.qdd[r].row(k).transpose();
      const Eigen::VectorXd& tau = dynamics::rnea(model, ws, q, qd, qdd, load);
      t.q.emplace_back(q.data(), q.data() + q.size());
      t.qd.emplace_back(qd.data(), qd.data() + qd.size());
      t.qdd.emplace_back(qdd.data(), qdd.data() + qdd.size());
      t.tau.emplace_back(tau.data(), tau.data() + tau.size());
    }
    msg.robots.push_back(std::move(t));
  }
  msg.num_robots = static_cast<int32_t>(msg.robots.size());
  return msg;
}

std::string plan_from_message(const tandem::robot_trajectory_t& msg, const dynamics::Model& model,
                              OcpSolution& plan) {
  const int nv = model.nv();
  const int knots = msg.num_knots;
  const std::string who = "robot '" + msg.robot_id + "': ";
  if (msg.num_joints != nv)
    return who + std::to_string(msg.num_joints) + " joints, expected " + std::to_string(nv);
  // decode_checked guarantees consistent counts; a message built in code may not have them.
  const auto rows_ok = [&](const std::vector<std::vector<double>>& m) {
    if (m.size() != static_cast<size_t>(knots)) return false;
    for (const auto& row : m)
      if (row.size() != static_cast<size_t>(nv)) return false;
    return true;
  };
  if (knots < 0 || msg.joint_names.size() != static_cast<size_t>(nv) ||
      msg.t.size() != static_cast<size_t>(knots) || !rows_ok(msg.q) || !rows_ok(msg.qd) ||
      !rows_ok(msg.qdd))
    return who + "its arrays do not match num_joints and num_knots";
  // Message joint i is model joint column[i].
  std::vector<int> column(static_cast<size_t>(nv), -1);
  std::vector<bool> seen(static_cast<size_t>(nv), false);
  for (int i = 0; i < nv; ++i) {
    const std::string& name = msg.joint_names[static_cast<size_t>(i)];
    int j = -1;
    for (int k = 0; k < nv; ++k)
      if (model.joint(k).name == name) j = k;
    if (j < 0 || seen[static_cast<size_t>(j)])
      return who + "joint '" + name + "' is " + (j < 0 ? "unknown" : "listed twice");
    seen[static_cast<size_t>(j)] = true;
    column[static_cast<size_t>(i)] = j;
  }
  plan = OcpSolution();
  plan.times.resize(knots);
  Eigen::MatrixXd q(knots, nv), qd(knots, nv), qdd(knots, nv);
  for (int k = 0; k < knots; ++k) {
    plan.times[k] = msg.t[static_cast<size_t>(k)];
    for (int i = 0; i < nv; ++i) {
      const int j = column[static_cast<size_t>(i)];
      q(k, j) = msg.q[static_cast<size_t>(k)][static_cast<size_t>(i)];
      qd(k, j) = msg.qd[static_cast<size_t>(k)][static_cast<size_t>(i)];
      qdd(k, j) = msg.qdd[static_cast<size_t>(k)][static_cast<size_t>(i)];
    }
  }
  plan.q = {q};
  plan.qd = {qd};
  plan.qdd = {qdd};
  plan.t_opt = knots > 0 ? plan.times[knots - 1] : 0.0;
  return "";
}

tandem::goal_t goal_message(const OcpProblem& problem, int64_t goal_id, int64_t utime) {
  tandem::goal_t msg{};
  msg.utime = utime;
  msg.goal_id = goal_id;
  msg.command = tandem::goal_t::GOAL;
  for (const OcpRobot& r : problem.robots) {
    if (r.targets.empty()) continue;
    tandem::robot_goal_t g{};
    g.robot_id = r.robot->name;
    for (const FrameTarget& t : r.targets) {
      if (t.waypoint >= g.num_waypoints) {
        g.waypoints.resize(static_cast<size_t>(t.waypoint + 1));
        g.num_waypoints = t.waypoint + 1;
      }
      tandem::pose_t pose{};
      pose.frame = r.robot->model->frame(t.frame).name;
      for (int i = 0; i < 3; ++i) pose.position[i] = t.pose.p[i];
      const Eigen::Quaterniond q(t.pose.R);
      const double o[4] = {q.w(), q.x(), q.y(), q.z()};
      for (int i = 0; i < 4; ++i) pose.orientation[i] = t.orientation ? o[i] : 0.0;
      auto& w = g.waypoints[static_cast<size_t>(t.waypoint)];
      w.poses.push_back(pose);
      w.num_poses = static_cast<int32_t>(w.poses.size());
    }
    msg.robots.push_back(g);
  }
  msg.num_robots = static_cast<int32_t>(msg.robots.size());
  for (const Grasp& grasp : problem.grasps) {
    tandem::grasp_t g{};
    for (const GraspHolder& h : grasp.holders) {
      const auto& robot = *problem.robots[static_cast<size_t>(h.robot)].robot;
      g.robot_ids.push_back(robot.name);
      g.tcp_frames.push_back(robot.model->frame(h.frame).name);
    }
    g.num_holders = static_cast<int32_t>(g.robot_ids.size());
    g.mass = grasp.mass;
    msg.grasps.push_back(g);
  }
  msg.num_grasps = static_cast<int32_t>(msg.grasps.size());
  return msg;
}

}  // namespace tandem::planner
