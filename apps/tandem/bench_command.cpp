#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "commands.hpp"
#include "tandem/description/robot.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "tandem/planner/ocp.hpp"
#include "tandem/planner/scenario.hpp"
#include "tandem/planner/verification.hpp"
#include "tandem/sim/closed_loop.hpp"
#include "tandem/sim/command_line.hpp"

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
  // The paper's Table I beside each row: t_comp ex, mean (s), n_iter ex, mean.
  struct Paper {
    double time_ex, time_mean;
    int iter_ex, iter_mean;
  };
  struct Row {
    const char* name;
    planner::Cost cost;
    double weight;  ///< Q = weight I: the paper's 1e-8 on accelerations (INT), 1e-2 on torques (FD)
    Paper paper;
    planner::Transcription transcription = planner::Transcription::kTrapezoidal;
    planner::DynamicsModel model = planner::DynamicsModel::kIntegrator;
  };
  using planner::Cost, planner::Transcription, planner::DynamicsModel;
  std::vector<Row> rows = {
      {"DC+INT+J1", Cost::kTime, 0.0, {1.24, 1.9, 28, 48}},
      {"DC+INT+J2", Cost::kTimeAndEffort, 1e-8, {1.36, 4.4, 33, 99}},
      {"DC+FD+J1",
       Cost::kTime,
       0.0,
       {58.1, 70.4, 69, 84},
       Transcription::kTrapezoidal,
       DynamicsModel::kForwardDynamics},
      {"DC+FD+J2",
       Cost::kTimeAndEffort,
       1e-2,
       {760.8, 87.0, 769, 104},
       Transcription::kTrapezoidal,
       DynamicsModel::kForwardDynamics},
      {"SA+INT+J1", Cost::kTime, 0.0, {392, 277, 2308, 1560}, Transcription::kMultipleShooting}};
  // SA+FD takes about 5 minutes for the 10 targets (30 s a solve, CVODES on the FD model).
  if (shooting)
    rows.push_back({"SA+FD+J1",
                    Cost::kTime,
                    0.0,
                    {35916, 20090, 517, 294},
                    Transcription::kMultipleShooting,
                    DynamicsModel::kForwardDynamics});
  std::printf(
      "Table I, robot A: 10 seeded random reachable targets from home; N = 40, Ipopt (tol 1e-6); "
      "DC: trapezoidal collocation, exact Hessian with INT, limited-memory with FD; SA: multiple "
      "shooting, CVODES (Adams, rtol 1e-8) with sensitivities, limited-memory Hessian; KKT "
      "solver: Tandem's LDL^T with the exact Hessian, MUMPS with the limited-memory one\n");
  std::printf("%-10s %10s %10s %8s %8s %9s %10s %9s   %s\n", "problem", "t_comp ex", "t_comp mean",
              "n_it ex", "n_it mean", "t_opt", "TCP path", "solved",
              "paper: t_comp ex, mean, n_it ex, mean");
  for (const Row& row : rows) {
    planner::OcpSettings settings;
    settings.cost = row.cost;
    settings.effort_weight = row.weight;
    settings.transcription = row.transcription;
    settings.model = row.model;
    // Ipopt's own default, as the paper ran it (its SA rows average 294 and 1560 iterations).
    settings.max_iterations = 3000;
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
    std::printf(
        "%-10s %8.1f ms %8.1f ms %8d %8.1f %7.3f s %8.3f m %6d/%zu   %.2f s, %.1f s, %d, %d\n",
        row.name, 1e3 * time_ex, 1e3 * time_sum / n, iter_ex, iter_sum / n, topt_sum / n,
        path_sum / n, solved, goals.size(), row.paper.time_ex, row.paper.time_mean,
        row.paper.iter_ex, row.paper.iter_mean);
    for (const auto& f : failures) std::printf("  not solved: %s\n", f.c_str());
  }
  if (!shooting) std::printf("not measured: SA+FD+J1 (--shooting, minutes)\n");
  // The paper's cooperative motion (Sec. V B): DC + INT + J2 only, as there.
  const planner::Scenario panel =
      planner::load_scenario(config + "/scenarios/cooperative_panel.yaml");
  const planner::OcpSolution s = planner::solve_ocp(panel.problem, panel.settings);
  if (s.status != planner::OcpStatus::kSolved) {
    std::printf("cooperative panel (A + B), DC+INT+J2: not solved: %s\n", s.message.c_str());
    return 1;
  }
  const planner::Verification v = planner::verify(panel.problem, s);
  std::printf(
      "cooperative panel (A + B), DC+INT+J2: t_comp %.1f ms, %d iterations, t_opt %.3f s, "
      "cooperative error %.1e m / %.1e rad, payload up to %.1f kg   paper: 219 s, t_opt 2.02 s, "
      "9 kg\n",
      1e3 * s.solve_time, s.iterations, s.t_opt, v.max_grasp_position_error,
      v.max_grasp_orientation_error, v.max_payload);
  return 0;
}

// The real-time loop's figures: the daemon and the mock robots in lockstep over memq:// (the
// closed loop of tandem demo), the daemon at its default settings (50 ms period, re-solves
// within 80 % of it), robot A alone and the cooperative panel; `goals` > 1 is the soak run (a
// goal that fails is counted and the next one sent). `whole`: tracking bands 0, so that every
// re-solve starts from the measured error, however small (ReplannerSettings::position_band).
int replan(const std::string& config, int goals, bool whole) {
  std::printf("Real-time loop: daemon + mock robots over memq://, period 50 ms, deadline 40 ms%s\n",
              whole ? ", tracking errors fed back whole" : "");
  std::printf("%-24s %6s %9s %9s %9s %9s %9s %8s %8s %7s\n", "scenario", "goals", "cold",
              "1st plan", "re-solves", "median", "p99", "worst", "it med", "RSS");
  for (const char* name : {"robot_a_point_to_point", "cooperative_panel"}) {
    const planner::Scenario scenario =
        planner::load_scenario(config + "/scenarios/" + name + ".yaml");
    sim::ClosedLoopOptions options;
    options.planner.ocp = planner::replanning(scenario.settings);
    options.goals = goals;
    options.keep_going = goals > 1;
    if (whole) options.planner.position_band = options.planner.velocity_band = 0.0;
    options.timeout = 10.0 * goals;
    const sim::ClosedLoopResult r = sim::run_closed_loop(scenario, options);
    std::vector<double> iterations(r.resolve_iterations.begin(), r.resolve_iterations.end());
    std::printf(
        "%-24s %3d/%-2d %7.1f ms %7.1f ms %9zu %6.1f ms %6.1f ms %5.1f ms %8.0f %5ld MB\n", name,
        r.goals_reached, goals, 1e3 * sim::percentile(r.cold_times, 0.5), 1e3 * r.first_plan_wall,
        r.resolve_times.size(), 1e3 * sim::percentile(r.resolve_times, 0.5),
        1e3 * sim::percentile(r.resolve_times, 0.99), 1e3 * sim::percentile(r.resolve_times, 1.0),
        sim::percentile(iterations, 0.5), r.rss_kb.empty() ? 0L : r.rss_kb.back() / 1024);
    if (goals > 1 && !r.rss_kb.empty())
      std::printf(
          "  soak: %.0f s wall, %d goals failed, RSS after goal 1 %ld kB, after goal %d %ld kB; "
          "%lld heartbeats\n",
          r.wall_time, r.goals_failed, r.rss_kb.front(), r.goals_reached, r.rss_kb.back(),
          static_cast<long long>(r.heartbeats));
    if (!r.reached)
      std::printf("  not reached: %s\n", (r.failure.empty() ? r.outcome : r.failure).c_str());
  }
  return 0;
}

}  // namespace

int bench_command(const Args& args) {
  const char* usage =
      "usage: tandem bench table1 [--shooting] | tandem bench replan [--goals N] "
      "[--whole-errors]\n";
  if (!args.empty() && args[0] == "replan") {
    int goals = 1;
    bool whole = false;
    for (size_t i = 1; i < args.size(); ++i) {
      if (args[i] == "--goals" && i + 1 < args.size()) {
        goals = static_cast<int>(sim::parse_integer(args[++i], "--goals", 1, 1000000));
      } else if (args[i] == "--whole-errors") {
        whole = true;
      } else {
        std::cerr << usage;
        return 2;
      }
    }
    return replan(TANDEM_CONFIG_DIR, goals, whole);
  }
  const bool shooting = args.size() == 2 && args[1] == "--shooting";
  if (args.empty() || args[0] != "table1" || (args.size() == 2 && !shooting) || args.size() > 2) {
    std::cerr << usage;
    return 2;
  }
  return table1(TANDEM_CONFIG_DIR, shooting);
}

}  // namespace tandem::cli
