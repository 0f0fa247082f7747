#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "tandem/description/robot.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "tandem/planner/ocp.hpp"

namespace tandem::cli {
namespace {

// Robot A from its home pose to a TCP pose 0.3 m ahead, 0.2 m to the right, 0.1 m lower and
// turned by 0.3 rad about the vertical: the INT model, trapezoidal collocation, J2.
void solve_reach(const std::string& config) {
  const auto robot = description::load_robot_description(config + "/robots/robot_a.yaml");
  const auto& model = *robot.model;
  dynamics::Workspace ws(model);
  dynamics::forward_kinematics(model, ws, *robot.home);
  const int tcp = robot.tcp_frames[0];
  dynamics::SE3 goal = dynamics::frame_placement(model, ws, tcp);
  goal.p += Eigen::Vector3d(0.3, -0.2, -0.1);
  goal.R = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix() * goal.R;
  planner::OcpSettings settings;
  const planner::OcpSolution s =
      planner::solve_ocp({{{&robot, *robot.home, {{tcp, goal}}}}, {}}, settings);
  std::printf("robot_a reach (INT, trapezoidal, N = %d, J2): ", settings.intervals);
  if (s.status != planner::OcpStatus::kSolved) {
    std::printf("not solved: %s\n", s.message.c_str());
    return;
  }
  dynamics::forward_kinematics(model, ws, s.q[0].row(settings.intervals).transpose());
  const double error = (dynamics::frame_placement(model, ws, tcp).p - goal.p).norm();
  std::printf(
      "t_opt %.4f s, %d Ipopt iterations, solve %.1f ms, final TCP position error %.2e m, "
      "%d collision constraints after %d screening round(s)\n",
      s.t_opt, s.iterations, 1e3 * s.solve_time, error, s.collision_rows, s.screening_rounds);
}

}  // namespace

// The demo shows what is built so far: both robots loaded from their URDF and YAML and printed,
// then a time-optimal reach of robot A.
int demo_command(const Args& args) {
  std::string config = TANDEM_CONFIG_DIR;
  for (size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--config" && i + 1 < args.size()) {
      config = args[++i];
    } else {
      std::cerr << "usage: tandem demo [--config DIR]\n";
      return 2;
    }
  }
  for (const char* robot : {"robot_a", "robot_b"}) {
    print_model_file(config + "/robots/" + robot + ".yaml");
    std::printf("\n");
  }
  solve_reach(config);
  return 0;
}

}  // namespace tandem::cli
