
#include <iostream>

#include "commands.hpp"
#include "tandem/planner/ocp.hpp"
#include "tandem/sim/command_line.hpp"

namespace {

constexpr const char* kUsage = R"(usage: tandem COMMAND [ARGS]

commands:
  demo [--scenario FILE] [--out DIR] [--no-plots]
                             the planner daemon and the mock robots over memq:// drive the
                             cooperative panel scenario to its goal: summary, LCM log, plots
  solve SCENARIO.yaml [--csv FILE] [--json FILE] [--publish CHANNEL]
                             solve a scenario's OCP, print t_opt, iterations, solve time and the
                             verification at 10x the grid; --csv writes the trajectory, --json
                             the whole problem (every number) and the result, --publish sends
                             the plan once as trajectory_t on $TANDEM_LCM_URL (for tandem-sim)
  bench table1 [--shooting]  the paper's Table I for robot A: solve time, iterations, t_opt
                             over 10 seeded random reachable targets, and the cooperative panel;
                             --shooting adds the SA+FD row (multiple shooting, FD), minutes
  bench goals SCENARIO.yaml [--count N] [--seed S] [--starts K] [--threads T]
              [--time-limit S] [--daemon] [--planner PLANNER.yaml] [--csv FILE] [--dump DIR]
                             a goal sweep: N seeded random reachable goals, each solved from where
                             the last one left the robots, from the start, and by K-start
                             multi-start; success rate, failures by reason, t_opt, solve time,
                             iterations; --dump writes each failed goal as a scenario YAML
  bench replan [--goals N] [--whole-errors]
                             the real-time loop's figures (daemon and mock robots in lockstep
                             over memq://): cold and warm solve times, memory; N > 1: a soak
  soak SCENARIO.yaml --planner-pid PID [--minutes M] [--goal-timeout S]
                             goal after goal to the tandem-planner and tandem-sim processes on
                             $TANDEM_LCM_URL, watching the planner's memory and heartbeats
                             (bench/soak runs it all in a private network namespace)
  model FILE.urdf|FILE.yaml  print a model: joints, limits, masses, frames (and TCPs, spheres)
  eval FILE.urdf             read states from stdin, one per line: q qd qdd tau (4 nv numbers);
                             print per state, as JSON lines, frame poses and Jacobians, RNEA,
                             ABA and the mass matrix

exit status: 0 done, 1 the run failed (not solved, goal not reached), 2 bad input or usage
(a message on stderr names the file, field or argument)
)";

}  // namespace

int main(int argc, char** argv) {
  tandem::planner::keep_solver_memory_on_heap();
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    std::cout << kUsage;
    return argc < 2 ? 2 : 0;
  }
  const std::string command = argv[1];
  return tandem::sim::guarded_main("tandem " + command, [&] {
    const tandem::cli::Args args(argv + 2, argv + argc);
    if (command == "demo") return tandem::cli::demo_command(args);
    if (command == "model") return tandem::cli::model_command(args);
    if (command == "eval") return tandem::cli::eval_command(args);
    if (command == "solve") return tandem::cli::solve_command(args);
    if (command == "bench") return tandem::cli::bench_command(args);
    if (command == "soak") return tandem::cli::soak_command(args);
    std::cerr << "tandem: unknown command '" << command << "'\n" << kUsage;
    return 2;
  });
}
