#include <cstdio>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "commands.hpp"
#include "tandem/description/robot.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "tandem/planner/ocp.hpp"
#include "tandem/planner/verification.hpp"

namespace tandem::cli {
namespace {

// Table I of the paper for robot A: 10 seeded random reachable TCP poses (forward kinematics of
// random configurations near home), each solved from home, per configuration of the OCP.
int table1(const std::string& config, bool shooting) {
  const auto robot = description::load_robot_description(config + "/robots/robot_a.yaml");
  const auto& model = *robot.model;
  dynamics::Workspace ws(model);
  const int tcp = robot.tcp_frames[0];
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> u(-0.8, 0.8);
  std::vector<dynamics::SE3> goals;
  while (goals.size() < 10) {
    Eigen::VectorXd q = *robot.home;
    for (int j = 0; j < model.nq(); ++j) q[j] += u(rng);
    q = q.cwiseMax(model.lower_limits()).cwiseMin(model.upper_limits());
    dynamics::forward_kinematics(model, ws, q);
    goals.push_back(dynamics::frame_placement(model, ws, tcp));
  }
  struct Row {
    const char* name;
    planner::Cost cost;
    double weight;
    planner::Transcription transcription = planner::Transcription::kTrapezoidal;
    planner::DynamicsModel model = planner::DynamicsModel::kIntegrator;
  };
  using planner::Transcription, planner::DynamicsModel;
  std::vector<Row> rows = {
      {"DC+INT+J1", planner::Cost::kTime, 0.0},
      {"DC+INT+J2", planner::Cost::kTimeAndEffort, 1e-8},
      {"SA+INT+J1", planner::Cost::kTime, 0.0, Transcription::kMultipleShooting}};
  // SA+FD takes about 5 minutes for the 10 targets (30 s a solve, CVODES on the FD model).
  if (shooting)
    rows.push_back({"SA+FD+J1", planner::Cost::kTime, 0.0, Transcription::kMultipleShooting,
                    DynamicsModel::kForwardDynamics});
  std::printf(
      "Table I, robot A: 10 seeded random reachable targets from home; N = 40, Ipopt (MUMPS, "
      "tol 1e-6); DC: trapezoidal collocation, exact Hessian; SA: multiple shooting, CVODES "
      "(Adams, rtol 1e-8) with sensitivities, limited-memory Hessian\n");
  std::printf("%-10s %10s %10s %8s %8s %9s %10s %9s\n", "problem", "t_comp ex", "t_comp mean",
              "n_it ex", "n_it mean", "t_opt", "TCP path", "solved");
  for (const Row& row : rows) {
    planner::OcpSettings settings;
    settings.cost = row.cost;
    settings.effort_weight = row.weight;
    settings.transcription = row.transcription;
    settings.model = row.model;
    double time_sum = 0.0, iter_sum = 0.0, topt_sum = 0.0, path_sum = 0.0;
    double time_ex = 0.0;
    int iter_ex = 0, solved = 0;
    std::vector<std::string> failures;
    for (size_t g = 0; g < goals.size(); ++g) {
      const planner::OcpProblem problem{{{&robot, *robot.home, {{tcp, goals[g]}}}}, {}};
      const planner::OcpSolution s = planner::solve_ocp(problem, settings);
      if (g == 0) {
        time_ex = s.solve_time;
        iter_ex = s.iterations;
      }
      if (s.status != planner::OcpStatus::kSolved) {
        failures.push_back(std::string(row.name) + " target " + std::to_string(g) + ": " +
                           s.message + " after " + std::to_string(s.iterations) + " iterations");
        continue;
      }
      ++solved;
      time_sum += s.solve_time;
      iter_sum += s.iterations;
      topt_sum += s.t_opt;
      path_sum += planner::verify(problem, s).tcp_path_lengths[0];
    }
    const double n = std::max(solved, 1);
    std::printf("%-10s %8.1f ms %8.1f ms %8d %8.1f %7.3f s %8.3f m %6d/%zu\n", row.name,
                1e3 * time_ex, 1e3 * time_sum / n, iter_ex, iter_sum / n, topt_sum / n,
                path_sum / n, solved, goals.size());
    for (const auto& f : failures) std::printf("  not solved: %s\n", f.c_str());
  }
  std::printf("not yet measured: %sthe DC+FD rows, the cooperative scenario\n",
              shooting ? "" : "SA+FD (--shooting, minutes), ");
  return 0;
}

}  // namespace

int bench_command(const Args& args) {
  const bool shooting = args.size() == 2 && args[1] == "--shooting";
  if (args.empty() || args[0] != "table1" || (args.size() == 2 && !shooting) || args.size() > 2) {
    std::cerr << "usage: tandem bench table1 [--shooting]\n";
    return 2;
  }
  return table1(TANDEM_CONFIG_DIR, shooting);
}

}  // namespace tandem::cli
