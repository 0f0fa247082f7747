// Writes messages encoded by the C++ types to DIR/<type>.bin; python_wire_test.py builds the same
// messages with the generated Python types and checks that both sides produce the same bytes (a
// signed goal: the same MAC).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <tandem/messaging/auth.hpp>
#include <tandem/messaging/checked.hpp>

namespace {

using namespace tandem;

robot_state_t robot_state() {
  robot_state_t m{};
  m.utime = 1700000000123456;
  m.robot_id = "robot_a";
  m.num_joints = 3;
  m.joint_names = {"base_x", "base_y", "arm_1"};
  m.q = {0.5, -1.25, 3.141592653589793};
  m.qd = {0.0, 0.1, -0.2};
  m.tau = {1e-3, -250.0, 7.0};
  return m;
}

pose_t pose(const std::string& frame, double x, double y, double z) {
  pose_t p{};
  p.frame = frame;
  p.position[0] = x;
  p.position[1] = y;
  p.position[2] = z;
  p.orientation[0] = 0.7071067811865476;
  p.orientation[1] = 0.0;
  p.orientation[2] = 0.0;
  p.orientation[3] = 0.7071067811865476;
  return p;
}

goal_t goal() {
  goal_t m{};
  m.utime = 1700000000200000;
  m.goal_id = 42;
  m.command = goal_t::GOAL;
  robot_goal_t a{};
  a.robot_id = "robot_a";
  waypoint_t w0{};
  w0.poses = {pose("tcp_a", 1.0, 2.0, 0.75)};
  w0.num_poses = 1;
  waypoint_t w1{};
  w1.poses = {pose("tcp_a", 1.5, 2.0, 0.5), pose("tcp_a2", -0.25, 0.0, 1.0)};
  w1.num_poses = 2;
  a.waypoints = {w0, w1};
  a.num_waypoints = 2;
  robot_goal_t b{};
  b.robot_id = "robot_b";
  m.robots = {a, b};
  m.num_robots = 2;
  grasp_t g{};
  g.num_holders = 2;
  g.robot_ids = {"robot_a", "robot_b"};
  g.tcp_frames = {"tcp_a", "tcp_b"};
  g.mass = 2.5;
  m.grasps = {g};
  m.num_grasps = 1;
  return m;
}

trajectory_t trajectory() {
  trajectory_t m{};
  m.utime = 1700000000300000;
  m.plan_id = 7;
  m.goal_id = 42;
  m.state_utime = 1700000000250000;
  m.start_utime = 1700000000310000;
  robot_trajectory_t r{};
  r.robot_id = "robot_a";
  r.num_joints = 2;
  r.joint_names = {"j1", "j2"};
  r.num_knots = 3;
  r.t = {0.0, 0.5, 1.0};
  r.q = {{0.0, 1.0}, {0.5, 1.5}, {1.0, 2.0}};
  r.qd = {{0.0, 0.0}, {1.0, 1.0}, {0.0, 0.0}};
  r.qdd = {{4.0, 4.0}, {0.0, 0.0}, {-4.0, -4.0}};
  r.tau = {{10.5, -3.25}, {0.0, 0.125}, {-10.5, 3.25}};
  m.robots = {r};
  m.num_robots = 1;
  return m;
}

planner_status_t planner_status() {
  planner_status_t m{};
  m.utime = 1700000000400000;
  m.plan_id = 7;
  m.goal_id = 42;
  m.state = planner_status_t::EXECUTING;
  m.solve_time = 0.0125;
  m.iterations = 17;
  m.ipopt_status = 0;
  m.t_opt = 3.75;
  m.constraint_violation = 1e-9;
  m.message = "ok";
  m.num_timers = 2;
  m.timer_names = {"nlp_eval", "ipopt"};
  m.timer_seconds = {0.004, 0.008};
  return m;
}

octomap_t octomap() {
  octomap_t m{};
  m.utime = 1700000000500000;
  m.frame = "world";
  m.resolution = 0.05;
  m.id = "OcTree";
  m.binary = 1;
  for (int i = 0; i < 300; ++i) m.data.push_back(static_cast<std::uint8_t>((i * 37) % 256));
  m.num_bytes = static_cast<std::int32_t>(m.data.size());
  return m;
}

heartbeat_t heartbeat() {
  heartbeat_t m{};
  m.utime = 1700000000600000;
  m.process = "planner";
  m.seq = 123456789012;
  return m;
}

// goal() signed with the key 00 01 02 ... 1f: Python's tandem-goal must make the same MAC.
signed_goal_t signed_goal() {
  std::vector<std::uint8_t> key;
  for (int i = 0; i < 32; ++i) key.push_back(static_cast<std::uint8_t>(i));
  return tandem::messaging::sign_goal(goal(), 1700000000700000, key);
}

template <class T>
void write(const std::filesystem::path& dir, const T& msg) {
  const std::vector<std::uint8_t> bytes = tandem::messaging::encode_to_vector(msg);
  const auto name = std::string(tandem::messaging::Reflect<T>::name);
  std::ofstream out(dir / (name.substr(name.rfind('.') + 1) + ".bin"), std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  if (!out.flush()) throw std::runtime_error("cannot write " + name);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DIR\n", argv[0]);
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir);
  write(dir, robot_state());
  write(dir, goal());
  write(dir, trajectory());
  write(dir, planner_status());
  write(dir, octomap());
  write(dir, heartbeat());
  write(dir, pose("tcp_a", 1.0, 2.0, 0.75));
  write(dir, signed_goal());
  return 0;
}
