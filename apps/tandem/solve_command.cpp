#include <cstdio>
#include <fstream>
#include <iostream>

#include "commands.hpp"
#include "tandem/dynamics/error.hpp"
#include "tandem/planner/scenario.hpp"
#include "tandem/planner/verification.hpp"

namespace tandem::cli {
namespace {

const char* status_name(planner::OcpStatus s) {
  switch (s) {
    case planner::OcpStatus::kSolved:
      return "solved";
    case planner::OcpStatus::kUnreachable:
      return "unreachable";
    case planner::OcpStatus::kInvalidStart:
      return "invalid start";
    case planner::OcpStatus::kSolverFailed:
      return "solver failed";
  }
  return "?";
}

// One row per knot: t, then q, qd, qdd of every robot, with a header naming each column.
void write_csv(const std::string& path, const planner::Scenario& scenario,
               const planner::OcpSolution& s) {
  std::ofstream out(path);
  if (!out) throw Error(path + ": cannot write the CSV file");
  out << "t";
  for (const auto& r : scenario.problem)
    for (const char* kind : {"q", "qd", "qdd"})
      for (const auto& j : r.robot->model->joints())
        out << "," << r.robot->name << "." << kind << "." << j.name;
  out << "\n";
  out.precision(17);
  for (Eigen::Index k = 0; k < s.times.size(); ++k) {
    out << s.times[k];
    for (size_t r = 0; r < scenario.problem.size(); ++r)
      for (const Eigen::MatrixXd* m : {&s.q[r], &s.qd[r], &s.qdd[r]})
        for (Eigen::Index j = 0; j < m->cols(); ++j) out << "," << (*m)(k, j);
    out << "\n";
  }
}

}  // namespace

int solve_command(const Args& args) {
  std::string scenario_file, csv;
  for (size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--csv" && i + 1 < args.size()) {
      csv = args[++i];
    } else if (scenario_file.empty() && args[i].rfind("--", 0) != 0) {
      scenario_file = args[i];
    } else {
      std::cerr << "usage: tandem solve SCENARIO.yaml [--csv FILE]\n";
      return 2;
    }
  }
  if (scenario_file.empty()) {
    std::cerr << "usage: tandem solve SCENARIO.yaml [--csv FILE]\n";
    return 2;
  }
  const planner::Scenario scenario = planner::load_scenario(scenario_file);
  const planner::OcpSolution s = planner::solve_ocp(scenario.problem, scenario.settings);
  std::printf("scenario %s: %s\n", scenario.name.c_str(), status_name(s.status));
  if (s.status != planner::OcpStatus::kSolved) {
    std::printf("  %s\n", s.message.c_str());
    return 1;
  }
  std::printf("  t_opt %.6f s, %d Ipopt iterations (status %d), solve %.1f ms\n", s.t_opt,
              s.iterations, s.ipopt_status, 1e3 * s.solve_time);
  std::printf("  %d collision constraints in the NLP after %d screening round(s)\n",
              s.collision_rows, s.screening_rounds);
  const planner::Verification v = planner::verify(scenario.problem, s);
  std::printf("verification at %d samples (10x the grid):\n", v.samples);
  std::printf("  worst bound excess      %+.3e (%s)\n", v.max_bound_violation,
              v.bound_where.c_str());
  std::printf("  least sphere distance   %+.4f m (%s)\n", v.min_collision_distance,
              v.collision_where.c_str());
  std::printf("  largest |tau| / effort  %.3f (%s)\n", v.max_torque_ratio, v.torque_where.c_str());
  std::printf("  waypoint pose error     %.2e m, %.2e rad\n", v.terminal_position_error,
              v.terminal_orientation_error);
  std::printf("  largest payload         %.2f kg at the TCPs (%s)\n", v.max_payload,
              v.payload_where.c_str());
  std::printf("  TCP path length        ");
  for (double l : v.tcp_path_lengths) std::printf(" %.4f m", l);
  std::printf("\n");
  if (!csv.empty()) {
    write_csv(csv, scenario, s);
    std::printf("trajectory written to %s\n", csv.c_str());
  }
  return 0;
}

}  // namespace tandem::cli
