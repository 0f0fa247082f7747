#include <octomap/OcTree.h>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include <sys/wait.h>

#include "commands.hpp"
#include "tandem/planner/scenario.hpp"
#include "tandem/sim/closed_loop.hpp"
#include "tandem/sim/command_line.hpp"

namespace tandem::cli {
namespace {

const char* kUsage =
    "usage: tandem demo [--scenario FILE.yaml] [--out DIR] [--no-plots] [--processes]\n"
    "                   [--moving-box CX CY CZ SX SY SZ VX VY VZ [--box-time T]] [--map-rate HZ]\n"
    "  the planner daemon and the mock robots in one process over memq://, driving the\n"
    "  scenario (default: the cooperative panel) to its goal; writes DIR/demo.lcm and plots.\n"
    "  The scenario's obstacle map and the moving box (size S m, centred at C at time T,\n"
    "  moving at V m/s) are published to the daemon as octomap_t at HZ (default 5).\n"
    "  --processes: tandem-planner, tandem-sim, lcm-logger and tools/tandem-goal as processes\n"
    "  over UDP multicast in a private network namespace (tools/netns-run), in real time\n";

}  // namespace

// The README's main command: the real-time loop on the cooperative panel scenario.
int demo_command(const Args& args) {
  std::string scenario_file = std::string(TANDEM_CONFIG_DIR) + "/scenarios/cooperative_panel.yaml";
  std::string out = "demo-output";
  bool plots = true, processes = false;
  sim::ClosedLoopOptions options;
  for (size_t i = 0; i < args.size(); ++i) {
    // ---- obstacle maps ----
    if (args[i] == "--moving-box")
      options.obstacles.box = sim::parse_moving_box(args, i, "--moving-box");
    else if (args[i] == "--box-time" && options.obstacles.box && i + 1 < args.size())
      options.obstacles.box->appear = sim::parse_number(args[++i], "--box-time");
    else if (args[i] == "--map-rate" && i + 1 < args.size())
      options.obstacles.rate = sim::parse_number(args[++i], "--map-rate");
    // ---- end obstacle maps ----
    else if (args[i] == "--scenario" && i + 1 < args.size())
      scenario_file = args[++i];
    else if (args[i] == "--out" && i + 1 < args.size())
      out = args[++i];
    else if (args[i] == "--no-plots")
      plots = false;
    else if (args[i] == "--processes")
      processes = true;
    else {
      std::cerr << kUsage;
      return 2;
    }
  }
  if (processes) {
    // The planner YAML of the scenario's robots: both robots, or robot A alone.
    const planner::Scenario s = planner::load_scenario(scenario_file);
    const std::string config = std::string(TANDEM_CONFIG_DIR) + "/planner/" +
                               (s.problem.robots.size() > 1 ? "cooperative" : "robot_a") + ".yaml";
    const std::string tools = TANDEM_TOOLS_DIR;
    const std::string command = tools + "/netns-run " + tools + "/demo-processes '" +
                                TANDEM_PLANNER_BIN + "' '" + TANDEM_SIM_BIN + "' '" +
                                scenario_file + "' '" + config + "' '" + out + "'";
    std::printf("tandem demo --processes: %s\n", command.c_str());
    std::fflush(stdout);
    const int status = std::system(command.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
  }
  const planner::Scenario scenario = planner::load_scenario(scenario_file);
  std::filesystem::create_directories(out);
  // ---- obstacle maps: the daemon learns the scenario's map only from the messages ----
  if (scenario.problem.obstacles)
    options.obstacles.map =
        std::make_shared<const octomap::OcTree>(scenario.problem.obstacles->octree());
  // ---- end obstacle maps ----
  options.planner.ocp = planner::replanning(scenario.settings);
  // Re-solves every 0.1 s, each within the period: a 50 ms period would leave room for one of the
  // cooperative NLP's iterations (docs/design.md).
  options.planner.period = 0.1;
  options.planner.deadline_fraction = 1.0;
  options.log_file = out + "/demo.lcm";
  std::printf(
      "tandem demo: %s — planner daemon and mock robots over memq://, lockstep on the "
      "simulated clock\n",
      scenario.name.c_str());
  std::fflush(stdout);
  const sim::ClosedLoopResult r = sim::run_closed_loop(scenario, options);
  std::printf("  outcome: %s\n", r.outcome.c_str());
  if (r.reached) std::printf("  time to goal: %.3f s (simulated)\n", r.time_to_goal);
  std::printf("  plans published: %d (1 cold solve %.0f ms, first plan %.0f ms after the goal)\n",
              r.plans, r.cold_times.empty() ? 0.0 : 1e3 * r.cold_times.front(),
              1e3 * r.first_plan_wall);
  std::printf(
      "  re-solves: %zu, median %.1f ms, worst %.1f ms (wall); iterations median %.0f\n",
      r.resolve_times.size(), 1e3 * sim::percentile(r.resolve_times, 0.5),
      1e3 * sim::percentile(r.resolve_times, 1.0),
      sim::percentile(std::vector<double>(r.resolve_iterations.begin(), r.resolve_iterations.end()),
                      0.5));
  const planner::Verification& v = r.executed;
  std::printf("  final pose error: %.2e m, %.2e rad\n", v.terminal_position_error,
              v.terminal_orientation_error);
  std::printf(
      "  executed motion: worst collision distance %.4f m (%s), limits exceeded by at "
      "most %.2e (%s)\n",
      v.min_collision_distance, v.collision_where.c_str(), std::max(0.0, v.max_bound_violation),
      v.bound_where.c_str());
  std::printf("  cooperative error: %.2e m, %.2e rad\n", v.max_grasp_position_error,
              v.max_grasp_orientation_error);
  std::printf("  largest message: %d bytes; log: %s\n", r.largest_message,
              options.log_file.c_str());
  // ---- obstacle maps ----
  if (r.maps_published > 0)
    std::printf(
        "  obstacle maps: %d published, %d map-triggered replans; executed motion's least "
        "clearance %.4f m (%s)\n",
        r.maps_published, r.map_replans, r.obstacle_clearance, r.obstacle_where.c_str());
  // ---- end obstacle maps ----
  for (const auto& e : r.robot_errors) std::printf("  robots refused: %s\n", e.c_str());
  if (plots) {
    const std::string command = "python3 " + std::string(TANDEM_TOOLS_DIR) + "/plot-log '" +
                                options.log_file + "' --out '" + out + "'";
    if (std::system(command.c_str()) != 0)
      std::printf("  plots: `%s` failed (scripts/setup.sh --tools installs what it needs)\n",
                  command.c_str());
  }
  return r.reached ? 0 : 1;
}

}  // namespace tandem::cli
