#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <iterator>
#include <lcm/lcm-cpp.hpp>
#include <optional>
#include <vector>

#include "commands.hpp"
#include "json.hpp"
#include "tandem/dynamics/error.hpp"
#include "tandem/messaging/checked.hpp"
#include "tandem/planner/obstacle_map.hpp"
#include "tandem/planner/plan_message.hpp"
#include "tandem/planner/pose_error.hpp"
#include "tandem/planner/scenario.hpp"
#include "tandem/planner/verification.hpp"
#include "tandem/sim/command_line.hpp"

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

// One row per knot: t, then q, qd, qdd, u (the controls) of every robot, with a header naming each
// column.
void write_csv(const std::string& path, const planner::Scenario& scenario,
               const planner::OcpSolution& s) {
  std::ofstream out(path);
  if (!out) throw Error(path + ": cannot write the CSV file");
  out << "t";
  for (const auto& r : scenario.problem.robots)
    for (const char* kind : {"q", "qd", "qdd", "u"})
      for (const auto& j : r.robot->model->joints())
        out << "," << r.robot->name << "." << kind << "." << j.name;
  out << "\n";
  out.precision(17);
  for (Eigen::Index k = 0; k < s.times.size(); ++k) {
    out << s.times[k];
    for (size_t r = 0; r < scenario.problem.robots.size(); ++r)
      for (const Eigen::MatrixXd* m : {&s.q[r], &s.qd[r], &s.qdd[r], &s.u[r]})
        for (Eigen::Index j = 0; j < m->cols(); ++j) out << "," << (*m)(k, j);
    out << "\n";
  }
}

void write_groups(std::FILE* f, const dynamics::Model& model,
                  const std::vector<dynamics::SphereGroup>& groups) {
  std::fprintf(f, "[");
  for (size_t g = 0; g < groups.size(); ++g) {
    std::fprintf(f, g ? ",{\"name\":" : "{\"name\":");
    json::string(f, groups[g].name);
    std::fprintf(f, ",\"frame\":");
    json::string(f, model.frame(groups[g].frame).name);
    std::fprintf(f, ",\"spheres\":[");
    for (size_t s = 0; s < groups[g].spheres.size(); ++s) {
      std::fprintf(f, s ? ",{\"center\":" : "{\"center\":");
      json::vector(f, groups[g].spheres[s].center);
      std::fprintf(f, ",\"radius\":");
      json::number(f, groups[g].spheres[s].radius);
      std::fprintf(f, "}");
    }
    std::fprintf(f, "]}");
  }
  std::fprintf(f, "]");
}

// "q", "qd", "qdd", "u" (the controls: qdd with INT, platform accelerations and arm efforts
// with FD): per robot, knot after knot.
void write_trajectories(std::FILE* f, const planner::OcpSolution& s) {
  const std::pair<const char*, const std::vector<Eigen::MatrixXd>*> parts[] = {
      {"q", &s.q}, {"qd", &s.qd}, {"qdd", &s.qdd}, {"u", &s.u}};
  for (size_t i = 0; i < std::size(parts); ++i) {
    std::fprintf(f, i ? ",\"%s\":[" : "\"%s\":[", parts[i].first);
    for (size_t r = 0; r < parts[i].second->size(); ++r) {
      if (r) std::fprintf(f, ",");
      json::matrix(f, (*parts[i].second)[r]);
    }
    std::fprintf(f, "]");
  }
}

void write_grasps(std::FILE* f, const planner::OcpProblem& problem) {
  std::fprintf(f, "[");
  for (size_t g = 0; g < problem.grasps.size(); ++g) {
    const auto& grasp = problem.grasps[g];
    std::fprintf(f, g ? ",{\"form\":\"%s\",\"mass\":" : "{\"form\":\"%s\",\"mass\":",
                 grasp.form == planner::GraspForm::kRigid ? "rigid" : "paper");
    json::number(f, grasp.mass);
    std::fprintf(f, ",\"holders\":[");
    for (size_t h = 0; h < grasp.holders.size(); ++h) {
      const auto& holder = grasp.holders[h];
      std::fprintf(f, h ? ",{\"robot\":%d,\"frame\":" : "{\"robot\":%d,\"frame\":", holder.robot);
      json::string(
          f,
          problem.robots[static_cast<size_t>(holder.robot)].robot->model->frame(holder.frame).name);
      std::fprintf(f, "}");
    }
    // Each other holder's pose in the first's TCP frame at the start: what the grasp keeps.
    std::fprintf(f, "],\"relative\":[");
    for (size_t h = 1; h < grasp.holders.size(); ++h) {
      const dynamics::SE3 offset = planner::grasp_offset(problem, grasp, h);
      std::fprintf(f, h > 1 ? ",{\"position\":" : "{\"position\":");
      json::vector(f, offset.p);
      std::fprintf(f, ",\"rotation\":");
      json::matrix(f, offset.R);
      std::fprintf(f, ",\"distance\":");
      json::number(f, offset.p.norm());
      std::fprintf(f, "}");
    }
    std::fprintf(f, "]}");
  }
  std::fprintf(f, "]");
}

// Every number that defines the problem, then the result: enough to rebuild and solve exactly
// the same OCP elsewhere (bench/ compares with CasADi from it) and to compare the answers.
void write_json(const std::string& path, const planner::Scenario& scenario,
                const planner::OcpSolution& s, const planner::Verification* v) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw Error(path + ": cannot write the JSON file");
  const auto& o = scenario.settings;
  std::fprintf(f, "{\"scenario\":");
  json::string(f, scenario.name);
  std::fprintf(f, ",\"gravity\":");
  json::vector(f, scenario.problem.robots.front().robot->model->gravity());
  std::fprintf(f, ",\"settings\":{\"intervals\":%d,\"cost\":\"%s\",\"effort_weight\":", o.intervals,
               o.cost == planner::Cost::kTime ? "time" : "time_and_effort");
  json::number(f, o.effort_weight);
  std::fprintf(f, ",\"transcription\":\"%s\",\"model\":\"%s\",\"tolerance\":",
               o.transcription == planner::Transcription::kHermiteSimpson ? "hermite_simpson"
                                                                          : "trapezoidal",
               o.model == planner::DynamicsModel::kForwardDynamics ? "fd" : "int");
  json::number(f, o.tolerance);
  std::fprintf(f, ",\"barrier_init\":");
  json::number(f, o.barrier_init);
  std::fprintf(f, ",\"mumps_pivot_order\":%d,\"max_iterations\":%d,\"exact_hessian\":%s",
               o.mumps_pivot_order, o.max_iterations, o.exact_hessian ? "true" : "false");
  std::fprintf(f, ",\"max_final_time\":");
  json::number(f, o.max_final_time);
  std::fprintf(f, ",\"collision_margin\":");
  json::number(f, o.collision_margin);
  std::fprintf(f, ",\"obstacle_margin\":");
  json::number(f, o.obstacle_margin);
  std::fprintf(f,
               ",\"self_collision\":%s,\"inter_robot_collision\":%s,"
               "\"orientation_branch_bound\":",
               o.self_collision ? "true" : "false", o.inter_robot_collision ? "true" : "false");
  json::number(f, planner::kOrientationBranchBound);
  std::fprintf(f, "},\"robots\":[");
  for (size_t r = 0; r < scenario.problem.robots.size(); ++r) {
    const auto& entry = scenario.problem.robots[r];
    const auto& robot = *entry.robot;
    const auto& model = *robot.model;
    std::fprintf(f, r ? ",{\"name\":" : "{\"name\":");
    json::string(f, robot.name);
    std::fprintf(f, ",\"urdf\":");
    json::string(f, robot.urdf_file);
    std::fprintf(f, ",\"joints\":[");
    for (int j = 0; j < model.nv(); ++j) {
      if (j) std::fprintf(f, ",");
      json::string(f, model.joint(j).name);
    }
    std::fprintf(f, "],\"platform_joints\":[");
    for (size_t j = 0; j < robot.platform_joints.size(); ++j) {
      if (j) std::fprintf(f, ",");
      json::string(f, model.joint(robot.platform_joints[j]).name);
    }
    std::fprintf(f, "],\"lower\":");
    json::vector(f, model.lower_limits());
    std::fprintf(f, ",\"upper\":");
    json::vector(f, model.upper_limits());
    std::fprintf(f, ",\"velocity\":");
    json::vector(f, model.velocity_limits());
    std::fprintf(f, ",\"acceleration\":");
    json::vector(f, robot.acceleration_limits);
    std::fprintf(f, ",\"effort\":");
    json::vector(f, model.effort_limits());
    std::fprintf(f, ",\"q0\":");
    json::vector(f, entry.q0);
    std::fprintf(f, ",\"targets\":[");
    for (size_t t = 0; t < entry.targets.size(); ++t) {
      const auto& target = entry.targets[t];
      std::fprintf(f, t ? ",{\"frame\":" : "{\"frame\":");
      json::string(f, model.frame(target.frame).name);
      std::fprintf(f, ",\"waypoint\":%d,\"position\":", target.waypoint);
      json::vector(f, target.pose.p);
      std::fprintf(f, ",\"rotation\":");
      if (target.orientation)
        json::matrix(f, target.pose.R);
      else
        std::fprintf(f, "null");
      std::fprintf(f, "}");
    }
    std::fprintf(f, "],\"self_groups\":");
    write_groups(f, model, robot.collision.self_groups);
    std::fprintf(f, ",\"self_pairs\":[");
    for (size_t p = 0; p < robot.collision.self_pairs.size(); ++p)
      std::fprintf(f, p ? ",[%d,%d]" : "[%d,%d]", robot.collision.self_pairs[p].first,
                   robot.collision.self_pairs[p].second);
    std::fprintf(f, "],\"inter_robot_groups\":");
    write_groups(f, model, robot.collision.inter_robot_groups);
    std::fprintf(f, "}");
  }
  std::fprintf(f, "],\"grasps\":");
  write_grasps(f, scenario.problem);
  if (const auto& map = scenario.problem.obstacles) {
    // The map by its source and the numbers that make its voxels obstacles.
    std::fprintf(f, ",\"obstacles\":{\"map\":");
    json::string(f, map->source());
    std::fprintf(f, ",\"resolution\":");
    json::number(f, map->resolution());
    std::fprintf(f, ",\"floor\":");
    json::number(f, map->options().floor);
    std::fprintf(f, ",\"self_filter\":");
    json::number(f, map->options().self_filter);
    std::fprintf(f, ",\"occupied_voxels\":%zu}", map->size());
  }
  if (s.guess) {
    std::fprintf(f, ",\"initial_guess\":{\"phase_durations\":");
    json::vector(f, s.guess->phase_durations);
    std::fprintf(f, ",");
    write_trajectories(f, *s.guess);
    std::fprintf(f, "}");
  }
  std::fprintf(f, ",\"result\":{\"status\":\"%s\",\"message\":", status_name(s.status));
  json::string(f, s.message);
  std::fprintf(f, ",\"ipopt_status\":%d,\"iterations\":%d,\"solve_time\":", s.ipopt_status,
               s.iterations);
  json::number(f, s.solve_time);
  std::fprintf(f, ",\"setup_time\":");
  json::number(f, s.setup_time);
  std::fprintf(f, ",\"t_opt\":");
  json::number(f, s.t_opt);
  std::fprintf(f, ",\"times\":");
  json::vector(f, s.times);
  std::fprintf(f, ",");
  write_trajectories(f, s);
  if (!s.qdd_mid.empty()) {
    std::fprintf(f, ",\"qdd_mid\":[");
    for (size_t r = 0; r < s.qdd_mid.size(); ++r) {
      if (r) std::fprintf(f, ",");
      json::matrix(f, s.qdd_mid[r]);
    }
    std::fprintf(f, "]");
  }
  if (v) {
    std::fprintf(f, ",\"verification\":{\"max_bound_violation\":");
    json::number(f, v->max_bound_violation);
    std::fprintf(f, ",\"min_collision_distance\":");
    json::number(f, v->min_collision_distance);
    std::fprintf(f, ",\"min_obstacle_clearance\":");
    json::number(f, v->min_obstacle_clearance);
    std::fprintf(f, ",\"max_torque_ratio\":");
    json::number(f, v->max_torque_ratio);
    std::fprintf(f, ",\"max_payload\":");
    json::number(f, v->max_payload);
    std::fprintf(f, ",\"max_grasp_position_error\":");
    json::number(f, v->max_grasp_position_error);
    std::fprintf(f, ",\"max_grasp_orientation_error\":");
    json::number(f, v->max_grasp_orientation_error);
    std::fprintf(f, "}");
  }
  std::fprintf(f, "}}\n");
  std::fclose(f);
}

}  // namespace

// Sends the plan once as trajectory_t, to start now: the robots (tandem-sim) follow it without a
// planner daemon.
void publish(const std::string& channel, const planner::Scenario& scenario,
             const planner::OcpSolution& s, std::optional<int64_t> start_utime) {
  const char* env = std::getenv("TANDEM_LCM_URL");
  const std::string url = env ? env : "memq://";
  lcm::LCM lcm(url);
  if (!lcm.good()) throw Error("cannot open LCM at '" + url + "'");
  const int64_t now = start_utime.value_or(std::chrono::duration_cast<std::chrono::microseconds>(
                                               std::chrono::system_clock::now().time_since_epoch())
                                               .count());
  const std::vector<std::uint8_t> bytes =
      messaging::encode_to_vector(planner::trajectory_message(scenario.problem, s, 1, 0, now, now));
  if (lcm.publish(channel, bytes.data(), static_cast<unsigned>(bytes.size())) != 0)
    throw Error("publishing on '" + channel + "' at '" + url + "' failed");
  std::printf("plan published on %s (%zu bytes) at %s\n", channel.c_str(), bytes.size(),
              url.c_str());
}

int solve_command(const Args& args) {
  std::string scenario_file, csv, json_file, channel;
  std::optional<int64_t> start_utime;  // of the published plan; default: now
  int repeat = 1;
  for (size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--csv" && i + 1 < args.size()) {
      csv = args[++i];
    } else if (args[i] == "--json" && i + 1 < args.size()) {
      json_file = args[++i];
    } else if (args[i] == "--publish" && i + 1 < args.size()) {
      channel = args[++i];
    } else if (args[i] == "--repeat" && i + 1 < args.size()) {
      repeat = static_cast<int>(sim::parse_integer(args[++i], "--repeat", 1, 1000000));
    } else if (args[i] == "--start-utime" && i + 1 < args.size()) {
      start_utime = sim::parse_integer(args[++i], "--start-utime");
    } else if (scenario_file.empty() && args[i].rfind("--", 0) != 0) {
      scenario_file = args[i];
    } else {
      std::cerr << "usage: tandem solve SCENARIO.yaml [--csv FILE] [--json FILE] [--repeat R] "
                   "[--publish CHANNEL [--start-utime US]]\n";
      return 2;
    }
  }
  if (scenario_file.empty()) {
    std::cerr << "usage: tandem solve SCENARIO.yaml [--csv FILE] [--json FILE] [--repeat R] "
                 "[--publish CHANNEL [--start-utime US]]\n";
    return 2;
  }
  const planner::Scenario scenario = planner::load_scenario(scenario_file);
  planner::OcpSolution s = planner::solve_ocp(scenario.problem, scenario.settings);
  // --repeat: the same solve again from scratch (solver, NLP, guess), for its time: the median
  // of all is reported, as a benchmark of another solver called R times in one process would.
  std::vector<double> times{s.solve_time};
  for (int r = 1; r < repeat && s.status == planner::OcpStatus::kSolved; ++r)
    times.push_back(planner::solve_ocp(scenario.problem, scenario.settings).solve_time);
  if (times.size() > 1) {
    std::sort(times.begin(), times.end());
    s.solve_time = times[times.size() / 2];
  }
  std::printf("scenario %s: %s\n", scenario.name.c_str(), status_name(s.status));
  if (s.status != planner::OcpStatus::kSolved) {
    std::printf("  %s\n", s.message.c_str());
    if (!json_file.empty()) write_json(json_file, scenario, s, nullptr);
    return 1;
  }
  std::printf("  t_opt %.6f s, %d Ipopt iterations (status %d), solve %.1f ms (+ %.1f ms setup)\n",
              s.t_opt, s.iterations, s.ipopt_status, 1e3 * s.solve_time, 1e3 * s.setup_time);
  if (times.size() > 1)
    std::printf("  (solve time: the median of %zu solves, %.1f to %.1f ms)\n", times.size(),
                1e3 * times.front(), 1e3 * times.back());
  std::printf("  %d collision constraints in the NLP after %d screening round(s)\n",
              s.collision_rows, s.screening_rounds);
  if (scenario.problem.obstacles)
    std::printf("  %d of them against %zu occupied voxels of %s\n", s.obstacle_rows,
                scenario.problem.obstacles->size(), scenario.problem.obstacles->source().c_str());
  const planner::Verification v = planner::verify(scenario.problem, s);
  std::printf("verification at %d samples (10x the grid):\n", v.samples);
  std::printf("  worst bound excess      %+.3e (%s)\n", v.max_bound_violation,
              v.bound_where.c_str());
  std::printf("  least sphere distance   %+.4f m (%s)\n", v.min_collision_distance,
              v.collision_where.c_str());
  if (scenario.problem.obstacles)
    std::printf("  least obstacle distance %+.4f m (%s; margin %.3f m)\n", v.min_obstacle_clearance,
                v.obstacle_where.empty() ? "no voxel nearby" : v.obstacle_where.c_str(),
                scenario.settings.obstacle_margin);
  std::printf("  largest |tau| / effort  %.3f (%s)\n", v.max_torque_ratio, v.torque_where.c_str());
  std::printf("  waypoint pose error     %.2e m, %.2e rad\n", v.terminal_position_error,
              v.terminal_orientation_error);
  std::printf("  largest payload         %.2f kg at the TCPs (%s)\n", v.max_payload,
              v.payload_where.c_str());
  if (!scenario.problem.grasps.empty())
    std::printf("  cooperative error       %.2e m, %.2e rad (%s)\n", v.max_grasp_position_error,
                v.max_grasp_orientation_error, v.grasp_where.c_str());
  std::printf("  TCP path length        ");
  for (double l : v.tcp_path_lengths) std::printf(" %.4f m", l);
  std::printf("\n");
  if (!json_file.empty()) {
    write_json(json_file, scenario, s, &v);
    std::printf("problem and result written to %s\n", json_file.c_str());
  }
  if (!csv.empty()) {
    write_csv(csv, scenario, s);
    std::printf("trajectory written to %s\n", csv.c_str());
  }
  if (!channel.empty()) publish(channel, scenario, s, start_utime);
  return 0;
}

}  // namespace tandem::cli
