#pragma once
// Small problems with known answers, shared by the planner tests.
#include "tandem/description/robot.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "tandem/dynamics/urdf.hpp"
#include "tandem/robot_state_t.hpp"

namespace tandem::planner::test {

/// One of the project's robots, config/robots/NAME.yaml.
inline description::RobotDescription robot(const std::string& name) {
  return description::load_robot_description(std::string(TANDEM_SOURCE_DIR) + "/config/robots/" +
                                             name + ".yaml");
}

/// A robot at rest at home, as the mock robots publish it.
inline tandem::robot_state_t home_state(const description::RobotDescription& robot, int64_t utime) {
  tandem::robot_state_t s{};
  s.utime = utime;
  s.robot_id = robot.name;
  s.num_joints = robot.model->nv();
  for (int j = 0; j < robot.model->nv(); ++j) {
    s.joint_names.push_back(robot.model->joint(j).name);
    s.q.push_back((*robot.home)[j]);
    s.qd.push_back(0.0);
    s.tau.push_back(0.0);
  }
  return s;
}

/// The pose of robot A's TCP at home, moved by `offset` (m, world) and turned by `yaw` (rad)
/// about the vertical.
inline dynamics::SE3 reach_from_home(const description::RobotDescription& robot,
                                     const Eigen::Vector3d& offset, double yaw) {
  dynamics::Workspace ws(*robot.model);
  dynamics::forward_kinematics(*robot.model, ws, *robot.home);
  dynamics::SE3 goal = dynamics::frame_placement(*robot.model, ws, robot.tcp_frames[0]);
  goal.p += offset;
  goal.R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * goal.R;
  return goal;
}

// One prismatic joint along x (horizontal: gravity does not act along it), a cart of 1 kg,
// velocity limit far away: rest-to-rest in minimum time over d with |qdd| <= a (INT) is
// bang-bang with t_f = 2 sqrt(d / a); with |force| <= effort (FD: not a platform joint, so driven
// by its force) t_f = 2 sqrt(d m / effort).
inline description::RobotDescription slider(double a_max, double effort = 100.0) {
  description::RobotDescription robot;
  robot.name = "slider";
  robot.model = dynamics::build_model_from_urdf_string("<robot name='slider'>" + std::string(R"(
    <link name='world'/>
    <link name='cart'><inertial><mass value='1'/>
      <inertia ixx='0.01' iyy='0.01' izz='0.01' ixy='0' ixz='0' iyz='0'/></inertial></link>
    <link name='tool'/>
    <joint name='x' type='prismatic'><parent link='world'/><child link='cart'/>
      <axis xyz='1 0 0'/><limit lower='-10' upper='10' velocity='100' effort=')") +
                                                           std::to_string(effort) + R"('/></joint>
    <joint name='tool_joint' type='fixed'><parent link='cart'/><child link='tool'/></joint>
  </robot>)",
                                                       "slider");
  robot.tcp_frames = {robot.model->frame_id("tool")};
  robot.acceleration_limits = Eigen::VectorXd::Constant(1, a_max);
  return robot;
}

// A cart moving in the plane (x then y prismatic) with a sphere of 0.2 m around it, and a sphere
// of 0.3 m fixed to the world at (1, -0.05): a little off the straight line from the origin to
// (2, 0), so that the distance gradient has a sideways component to start from.
inline description::RobotDescription planar_cart_and_pillar() {
  description::RobotDescription robot;
  robot.name = "planar_cart";
  robot.model = dynamics::build_model_from_urdf_string(R"(<robot name='planar_cart'>
    <link name='world'/>
    <link name='slide'/>
    <link name='cart'><inertial><mass value='1'/>
      <inertia ixx='0.01' iyy='0.01' izz='0.01' ixy='0' ixz='0' iyz='0'/></inertial></link>
    <joint name='x' type='prismatic'><parent link='world'/><child link='slide'/>
      <axis xyz='1 0 0'/><limit lower='-10' upper='10' velocity='100' effort='100'/></joint>
    <joint name='y' type='prismatic'><parent link='slide'/><child link='cart'/>
      <axis xyz='0 1 0'/><limit lower='-10' upper='10' velocity='100' effort='100'/></joint>
  </robot>)",
                                                       "planar_cart");
  robot.tcp_frames = {robot.model->frame_id("cart")};
  robot.acceleration_limits = Eigen::Vector2d(2.0, 2.0);
  robot.collision.self_groups = {
      {"pillar", robot.model->frame_id("world"), {{{1.0, -0.05, 0.0}, 0.3}}},
      {"cart", robot.model->frame_id("cart"), {{{0.0, 0.0, 0.0}, 0.2}}}};
  robot.collision.self_pairs = {{0, 1}};
  return robot;
}

// The same cart without the pillar, with a sphere of 0.2 m for inter-robot collision.
inline description::RobotDescription planar_cart(const std::string& name) {
  description::RobotDescription robot = planar_cart_and_pillar();
  robot.name = name;
  robot.collision = {};
  robot.collision.inter_robot_groups = {
      {"hull", robot.model->frame_id("cart"), {{{0.0, 0.0, 0.0}, 0.2}}}};
  return robot;
}

// A cart on a rail (x, the platform joint of the FD model) carrying a pendulum (revolute about
// y, 1 kg at 0.5 m, torque-driven under FD), the TCP at the pendulum's tip.
inline description::RobotDescription cart_pendulum() {
  description::RobotDescription robot;
  robot.name = "cart_pendulum";
  robot.model = dynamics::build_model_from_urdf_string(R"(<robot name='cart_pendulum'>
    <link name='world'/>
    <link name='cart'><inertial><mass value='2'/>
      <inertia ixx='0.01' iyy='0.01' izz='0.01' ixy='0' ixz='0' iyz='0'/></inertial></link>
    <link name='arm'><inertial><origin xyz='0 0 0.5'/><mass value='1'/>
      <inertia ixx='0.02' iyy='0.02' izz='0.001' ixy='0' ixz='0' iyz='0'/></inertial></link>
    <link name='tip'/>
    <joint name='x' type='prismatic'><parent link='world'/><child link='cart'/>
      <axis xyz='1 0 0'/><limit lower='-10' upper='10' velocity='5' effort='100'/></joint>
    <joint name='swing' type='revolute'><parent link='cart'/><child link='arm'/>
      <axis xyz='0 1 0'/><limit lower='-3' upper='3' velocity='5' effort='20'/></joint>
    <joint name='tip_joint' type='fixed'><parent link='arm'/><child link='tip'/>
      <origin xyz='0 0 1'/></joint>
  </robot>)",
                                                       "cart_pendulum");
  robot.tcp_frames = {robot.model->frame_id("tip")};
  robot.platform_joints = {0};
  robot.acceleration_limits = Eigen::Vector2d(3.0, 10.0);
  return robot;
}

}  // namespace tandem::planner::test
