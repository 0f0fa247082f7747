// tandem bench goals: a goal sweep. Seeded random goals, reachable by construction
// (planner/goal_sampler.hpp), solved one after another as the daemon would (each from where the
// one before left the robots), from the scenario's start, and by multi-start for the best
// t_opt within reach; the figures that judge a planner on its worst goal.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "tandem/description/yaml.hpp"
#include "tandem/dynamics/error.hpp"
#include "tandem/planner/daemon.hpp"
#include "tandem/planner/goal_sampler.hpp"
#include "tandem/planner/multistart.hpp"
#include "tandem/planner/obstacle_filter.hpp"
#include "tandem/planner/obstacle_map.hpp"
#include "tandem/planner/replanner.hpp"
#include "tandem/planner/scenario.hpp"
#include "tandem/planner/verification.hpp"
#include "tandem/sim/closed_loop.hpp"

namespace tandem::cli {
namespace {

namespace fs = std::filesystem;
using planner::OcpProblem;
using planner::OcpSettings;
using planner::OcpSolution;
using planner::OcpStatus;

struct SweepOptions {
  std::string scenario;
  int count = 20;
  unsigned seed = 1;
  int starts = 8;
  int threads = 1;
  double time_limit = 5.0;  ///< s per cold solve, the daemon's cold_time_limit
  bool daemon = false;      ///< the daemon's settings (planner::replanning) and tolerances
  /// With daemon: the planner YAML whose `replan:` cold search (cold_starts, cold_threads,
  /// cold_search_time) the sweep's search column runs; empty: ReplannerSettings' defaults.
  std::string planner;
  std::string csv, dump;
  /// The figures to reach (a regression set's `figures:`), NaN for none: the share of goals
  /// verified from the last goal (first guess), the share within 1 % of the best of K starts,
  /// the p95 of the cold solve time over its median, its p95 (s).
  double verified = NAN, within_best = NAN, p95_over_median = NAN, p95_time = NAN;
};

// A regression set (bench/goals/*.yaml): the sweep's scenario (relative to the set), count,
// seed, starts, time limit, and the figures to reach.
void load_set(const std::string& file, SweepOptions& o) {
  const description::YamlField root = description::YamlField::load_file(file);
  root.allow_keys(
      {"scenario", "count", "seed", "starts", "time_limit", "daemon", "planner", "figures"});
  o.scenario = (fs::path(file).parent_path() / root["scenario"].as_string()).string();
  o.count = root["count"].as_int(1, 1000000);
  o.seed = static_cast<unsigned>(root["seed"].as_int(0));
  if (auto v = root.optional("starts")) o.starts = v->as_int(0, 1000);
  if (auto v = root.optional("time_limit")) o.time_limit = v->as_double(0.0, 3600.0);
  if (auto v = root.optional("daemon")) o.daemon = v->as_bool();
  if (auto v = root.optional("planner")) {
    o.planner = (fs::path(file).parent_path() / v->as_string()).string();
    o.daemon = true;
  }
  if (auto f = root.optional("figures")) {
    f->allow_keys({"verified", "within_best", "p95_over_median", "p95_time"});
    if (auto v = f->optional("verified")) o.verified = v->as_double(0.0, 1.0);
    if (auto v = f->optional("within_best")) o.within_best = v->as_double(0.0, 1.0);
    if (auto v = f->optional("p95_over_median")) o.p95_over_median = v->as_double(1.0, 1e6);
    if (auto v = f->optional("p95_time")) o.p95_time = v->as_double(0.0, 3600.0);
  }
}

// One solve's outcome, as the sweep counts it.
struct Outcome {
  bool run = false;
  OcpStatus status = OcpStatus::kSolverFailed;
  int ipopt_status = 0, iterations = 0;
  double t_opt = 0.0, time = 0.0;  ///< s; time: setup + Ipopt (multi-start: wall, all starts)
  /// The verification's worst rate excess (fraction of the limit) and least sphere distance
  /// (m) when solved: what the tolerances are measured against.
  double rate_excess = 0.0, collision_distance = 0.0;
  std::string reason;  ///< "" when verified, else the failure's kind
  std::string words;   ///< the solver's or the verification's
  std::string starts;  ///< multi-start: each start's verified t_opt, '-' for none, ';' between
  bool verified() const { return run && reason.empty(); }
};

// Why a solve failed, in a few kinds: the solver's (out of time, Ipopt status n, unreachable,
// invalid start) or the first check verification refused.
std::string reason_of(const OcpSolution& s,
                      const std::vector<planner::VerificationFailure>& failures) {
  switch (s.status) {
    case OcpStatus::kSolved:
    case OcpStatus::kNotVerified:
      return failures.empty() ? "" : "not verified: " + failures.front().check;
    case OcpStatus::kUnreachable:
      return "unreachable";
    case OcpStatus::kInvalidStart:
      return "invalid start";
    case OcpStatus::kSolverFailed:
      return s.message.rfind("out of time", 0) == 0
                 ? "out of time"
                 : "Ipopt status " + std::to_string(s.ipopt_status);
  }
  return "?";
}

Outcome outcome_of(const OcpProblem& problem, const OcpSettings& settings,
                   const planner::VerificationTolerances& tolerances, const OcpSolution& s) {
  Outcome o;
  o.run = true;
  o.status = s.status;
  o.ipopt_status = s.ipopt_status;
  o.iterations = s.iterations;
  o.t_opt = s.t_opt;
  o.time = s.setup_time + s.solve_time;
  std::vector<planner::VerificationFailure> failures;
  o.words = s.message;
  if (s.status == OcpStatus::kSolved || s.status == OcpStatus::kNotVerified) {
    const planner::Verification v =
        planner::verify(problem, s, 10, settings.model == planner::DynamicsModel::kForwardDynamics);
    failures = planner::verification_failures(problem, settings, v, tolerances);
    o.rate_excess = v.max_rate_excess;
    o.collision_distance = v.min_collision_distance;
    o.words = planner::verification_failure(problem, settings, v, tolerances);
  }
  o.reason = reason_of(s, failures);
  return o;
}

// The problem with the obstacle map's self filter made at its own starts, as `tandem solve`
// makes it from a scenario file: a dumped goal then re-solves as the sweep solved it.
void filter_at_start(OcpProblem& problem, const planner::ObstacleMap* map) {
  if (!map) return;
  problem.obstacles = planner::load_obstacle_map(
      map->source(), map->options(), planner::self_filter(problem, map->options().self_filter));
}

// The shortest of 15 to 17 digits that reads back as v.
std::string number(double v) {
  char text[32];
  for (int digits = 15; digits <= 17; ++digits) {
    std::snprintf(text, sizeof text, "%.*g", digits, v);
    if (std::strtod(text, nullptr) == v) break;
  }
  return text;
}

std::string relative_path(const std::string& path, const fs::path& folder) {
  return fs::relative(fs::absolute(path), fs::absolute(folder)).string();
}

// The goal as a scenario YAML in config/scenarios' format, for `tandem solve` to re-solve alone.
void write_scenario(const fs::path& file, const std::string& name, const std::string& comment,
                    const OcpProblem& problem, const OcpSettings& o) {
  std::ofstream out(file);
  if (!out) throw Error(file.string() + ": cannot write the scenario");
  const fs::path folder = file.parent_path();
  out << "# " << comment << "\nname: " << name << "\nrobots:\n";
  for (const auto& r : problem.robots) {
    const auto& model = *r.robot->model;
    out << "  - description: " << relative_path(r.robot->yaml_file, folder) << "\n    start:\n";
    for (int j = 0; j < model.nq(); ++j)
      out << "      " << model.joint(j).name << ": " << number(r.q0[j]) << "\n";
    if (r.targets.empty()) continue;
    out << "    waypoints:\n      -";
    for (size_t t = 0; t < r.targets.size(); ++t) {
      const auto& target = r.targets[t];
      const Eigen::Quaterniond q(target.pose.R);
      out << (t ? "        " : " ") << "- frame: " << model.frame(target.frame).name
          << "\n          position: [" << number(target.pose.p.x()) << ", "
          << number(target.pose.p.y()) << ", " << number(target.pose.p.z()) << "]\n";
      if (target.orientation)
        out << "          orientation: [" << number(q.w()) << ", " << number(q.x()) << ", "
            << number(q.y()) << ", " << number(q.z()) << "]\n";
    }
  }
  if (!problem.grasps.empty()) {
    out << "grasps:\n";
    for (const auto& g : problem.grasps) {
      out << "  - holders:\n";
      for (const auto& h : g.holders) {
        const auto& robot = *problem.robots[static_cast<size_t>(h.robot)].robot;
        out << "      - {robot: " << robot.name << ", frame: " << robot.model->frame(h.frame).name
            << "}\n";
      }
      out << "    mass: " << number(g.mass)
          << "\n    form: " << (g.form == planner::GraspForm::kRigid ? "rigid" : "paper") << "\n";
    }
  }
  if (const auto& map = problem.obstacles)
    out << "obstacles:\n  map: " << relative_path(map->source(), folder)
        << "\n  floor: " << number(map->options().floor)
        << "\n  self_filter: " << number(map->options().self_filter) << "\n";
  using planner::Transcription, planner::LinearSolver;
  out << "ocp:\n  intervals: " << o.intervals
      << "\n  cost: " << (o.cost == planner::Cost::kTime ? "time" : "time_and_effort")
      << "\n  effort_weight: " << number(o.effort_weight) << "\n  transcription: "
      << (o.transcription == Transcription::kTrapezoidal      ? "trapezoidal"
          : o.transcription == Transcription::kHermiteSimpson ? "hermite_simpson"
                                                              : "multiple_shooting")
      << "\n  model: " << (o.model == planner::DynamicsModel::kIntegrator ? "int" : "fd")
      << "\n  tolerance: " << number(o.tolerance) << "\n  max_iterations: " << o.max_iterations
      << "\n  barrier_init: " << number(o.barrier_init)
      << "\n  max_final_time: " << number(o.max_final_time)
      << "\n  exact_hessian: " << (o.exact_hessian ? "true" : "false") << "\n  linear_solver: "
      << (o.linear_solver == LinearSolver::kAuto   ? "auto"
          : o.linear_solver == LinearSolver::kLdlt ? "ldlt"
                                                   : "mumps")
      << "\n  self_collision: " << (o.self_collision ? "true" : "false")
      << "\n  collision_margin: " << number(o.collision_margin)
      << "\n  screening_distance: " << number(o.screening_distance)
      << "\n  limit_scale: " << number(o.limit_scale)
      << "\n  position_margin: " << number(o.position_margin)
      << "\n  warm_max_iterations: " << o.warm_max_iterations
      << "\n  obstacle_margin: " << number(o.obstacle_margin)
      << "\n  start_overlap: " << number(o.start_overlap)
      << "\n  max_interval: " << number(o.max_interval)
      << "\n  max_refinements: " << o.max_refinements
      << "\n  max_phase_intervals: " << o.max_phase_intervals
      << "\n  stall_window: " << o.stall_window
      << "\n  posture_weight: " << number(o.posture_weight) << "\n";
}

struct Column {
  std::vector<double> t_opt, time, iterations;
  int verified = 0, run = 0;
  std::map<std::string, int> reasons;
  void add(const Outcome& o) {
    if (!o.run) return;
    ++run;
    time.push_back(o.time);
    iterations.push_back(o.iterations);
    if (o.verified()) {
      ++verified;
      t_opt.push_back(o.t_opt);
    } else {
      ++reasons[o.reason];
    }
  }
};

void print_column(const char* name, const Column& c) {
  using sim::percentile;
  if (c.run == 0) {
    std::printf("%-20s %4d/%-4d\n", name, 0, 0);
    return;
  }
  char t_opt[32] = "      -       -       -";  // t_opt of verified plans only
  if (!c.t_opt.empty())
    std::snprintf(t_opt, sizeof t_opt, "%7.3f %7.3f %7.3f", percentile(c.t_opt, 0.5),
                  percentile(c.t_opt, 0.95), percentile(c.t_opt, 1.0));
  std::printf("%-20s %4d/%-4d %s   %7.3f %7.3f %7.3f   %5.0f %5.0f %5.0f\n", name, c.verified,
              c.run, t_opt, percentile(c.time, 0.5), percentile(c.time, 0.95),
              percentile(c.time, 1.0), percentile(c.iterations, 0.5),
              percentile(c.iterations, 0.95), percentile(c.iterations, 1.0));
}

int sweep(const SweepOptions& options) {
  const planner::Scenario scenario = planner::load_scenario(options.scenario);
  const OcpSettings settings =
      options.daemon ? planner::replanning(scenario.settings) : scenario.settings;
  const planner::VerificationTolerances tolerances =
      options.daemon ? planner::VerificationTolerances{} : planner::offline_tolerances();
  const OcpProblem& base = scenario.problem;
  const size_t robots = base.robots.size();
  planner::GoalSamplerOptions sampler_options;
  sampler_options.seed = options.seed;
  planner::GoalSampler sampler(base, settings, sampler_options);
  std::unique_ptr<std::ofstream> csv;
  if (!options.csv.empty()) {
    csv = std::make_unique<std::ofstream>(options.csv);
    if (!*csv) throw Error(options.csv + ": cannot write the CSV file");
    *csv << "goal,start,status,ipopt_status,verified,reason,t_opt,time,iterations,ratio_to_best,"
            "rate_excess,collision_distance,starts,words\n";
  }
  if (!options.dump.empty()) fs::create_directories(options.dump);
  std::printf(
      "bench goals: %s, %d goals, seed %u, N = %d, %s settings and tolerances, cold solves "
      "within %g s, multi-start K = %d on %d thread(s)\n",
      scenario.name.c_str(), options.count, options.seed, settings.intervals,
      options.daemon ? "the daemon's" : "the scenario's", options.time_limit, options.starts,
      options.threads);

  // Where the robots are: the scenario's start, then where each goal left them.
  std::vector<Eigen::VectorXd> at;
  for (const auto& r : base.robots) at.push_back(r.q0);
  const std::vector<Eigen::VectorXd> home = at;
  Column chain, retry, from_home, multistart, search;
  int rescued = 0, within = 0, compared = 0, search_within = 0, search_compared = 0;
  // Its cold search: the planner YAML's, or the defaults.
  const planner::ReplannerSettings daemon =
      options.planner.empty() ? planner::ReplannerSettings{}
                              : planner::load_planner_config(options.planner).replan;
  std::vector<std::string> failures;
  planner::OcpSolver solver(settings);
  for (int g = 0; g < options.count; ++g) {
    const planner::SampledGoal goal = sampler.next();
    auto problem_from = [&](const std::vector<Eigen::VectorXd>& starts) {
      OcpProblem p = planner::with_goal(base, starts, goal);
      filter_at_start(p, base.obstacles.get());
      return p;
    };
    // As the daemon: cold from where the robots are; once more from a guess at home.
    const OcpProblem problem = problem_from(at);
    const OcpSolution s = solver.solve(problem, options.time_limit);
    const Outcome first = outcome_of(problem, settings, tolerances, s);
    Outcome second;
    OcpSolution s2;
    if (!first.verified()) {
      OcpProblem p = problem;
      for (auto& r : p.robots)
        if (r.robot->home) r.guess_seed = *r.robot->home;
      s2 = solver.solve(p, options.time_limit);
      second = outcome_of(problem, settings, tolerances, s2);
      rescued += second.verified();
    }
    const OcpProblem at_home = problem_from(home);
    const Outcome start =
        outcome_of(at_home, settings, tolerances, solver.solve(at_home, options.time_limit));
    Outcome best;
    if (options.starts > 0) {
      planner::MultiStartOptions m;
      m.starts = options.starts;
      m.threads = options.threads;
      m.seed = options.seed + static_cast<unsigned>(g);
      m.solve_time_limit = options.time_limit;
      m.tolerances = tolerances;
      const planner::MultiStartResult r = planner::solve_multistart(problem, settings, m);
      best.run = true;
      best.time = r.wall_time;
      for (const planner::StartOutcome& o : r.starts)
        best.starts += (best.starts.empty() ? "" : ";") + (o.verified() ? number(o.t_opt) : "-");
      if (r.best_start >= 0) {
        const planner::StartOutcome& b = r.starts[static_cast<size_t>(r.best_start)];
        best.status = b.status;
        best.t_opt = b.t_opt;
        best.iterations = b.iterations;
      } else {
        // The first start's words: the solver's, or the checks its plan failed.
        const planner::StartOutcome& first_start = r.starts.front();
        best.reason = "no start verified";
        best.words = first_start.message;
        if (!first_start.refusal.empty())
          best.words += (best.words.empty() ? "" : "; ") + first_start.refusal;
      }
    }
    // The daemon's cold search (--daemon): its guesses, two at a time, within the goal's
    // budget and, once a plan passes, its search time (search_guesses, as Replanner::
    // plan_goal), the random ones drawn from other seeds than multi-start's.
    Outcome searched;
    OcpSolution searched_plan;
    if (options.daemon) {
      planner::MultiStartOptions m;
      m.starts = daemon.cold_starts;
      m.threads = daemon.cold_threads;
      m.seed = ~(options.seed + static_cast<unsigned>(g));
      m.time_budget = options.time_limit;  // for all its guesses, as the daemon's goal budget
      m.search_time = options.time_limit > 0.0
                          ? std::min(daemon.cold_search_time, options.time_limit)
                          : daemon.cold_search_time;
      m.tolerances = tolerances;
      planner::MultiStartResult r = planner::solve_multistart(problem, settings, m);
      searched = outcome_of(problem, settings, tolerances, r.best);
      searched.time = r.wall_time;
      searched_plan = std::move(r.best);
      if (searched.verified() && best.verified()) {
        ++search_compared;
        search_within += searched.t_opt <= 1.01 * best.t_opt;
      }
    }
    chain.add(first);
    search.add(searched);
    retry.add(second);
    from_home.add(start);
    multistart.add(best);
    double ratio = 0.0;
    if (first.verified() && best.verified()) {
      ratio = first.t_opt / best.t_opt;
      ++compared;
      within += ratio <= 1.01;
    }
    // Reproducers and words for every failure.
    // A failure's words and, from the chain and from the start, its reproducer (the home
    // guess's problem is the chain's: the chain's dump says how both ended).
    auto report = [&](const char* kind, const Outcome& o, const OcpProblem& p) {
      if (!o.run || o.verified()) return;
      const std::string k = kind;
      std::string line = "goal " + std::to_string(g) + " " + k + ": " + o.reason + ": " + o.words;
      if (!options.dump.empty() && (k == "chain" || k == "home")) {
        char name[64];
        std::snprintf(name, sizeof name, "goal_%03d_%s", g, kind);
        const fs::path file = fs::path(options.dump) / (std::string(name) + ".yaml");
        const std::string how = k == "chain"
                                    ? "from where the goal before left the robots: " + o.reason +
                                          "; again with the guess from home: " +
                                          (second.verified() ? "verified" : second.reason)
                                    : "from the scenario's start: " + o.reason;
        write_scenario(file, scenario.name + "_" + name,
                       "tandem bench goals " + options.scenario + " --seed " +
                           std::to_string(options.seed) + ": goal " + std::to_string(g) + ", " +
                           how,
                       p, settings);
        line += " [" + file.string() + "]";
      }
      failures.push_back(line);
    };
    report("chain", first, problem);
    report("chain_home_guess", second, problem);
    report("home", start, at_home);
    report("multistart", best, problem);
    report("search", searched, problem);
    if (csv) {
      auto row = [&](const char* kind, const Outcome& o, double r) {
        if (!o.run) return;
        std::string words = o.words;
        std::replace(words.begin(), words.end(), '"', '\'');
        *csv << g << "," << kind << "," << static_cast<int>(o.status) << "," << o.ipopt_status
             << "," << o.verified() << "," << o.reason << "," << number(o.t_opt) << ","
             << number(o.time) << "," << o.iterations << "," << number(r) << ","
             << number(o.rate_excess) << "," << number(o.collision_distance) << "," << o.starts
             << ",\"" << words << "\"\n";
      };
      row("chain", first, ratio);
      row("chain_home_guess", second, 0.0);
      row("home", start, 0.0);
      row("multistart", best, 0.0);
      row("search", searched, 0.0);
    }
    // The robots end where the plan in force ends (the daemon's: its search's); after a
    // failure they stay.
    const OcpSolution* done = options.daemon      ? (searched.verified() ? &searched_plan : nullptr)
                              : first.verified()  ? &s
                              : second.verified() ? &s2
                                                  : nullptr;
    if (done)
      for (size_t r = 0; r < robots; ++r) {
        const auto& model = *base.robots[r].robot->model;
        at[r] = done->q[r]
                    .row(done->q[r].rows() - 1)
                    .transpose()
                    .cwiseMax(model.lower_limits())
                    .cwiseMin(model.upper_limits());
      }
  }
  const planner::GoalRejections& rejected = sampler.rejections();
  std::printf(
      "sampler: %d goals, %d draws rejected (%d out of reach, %d in collision, %d below "
      "the floor)\n",
      options.count, rejected.inverse_kinematics + rejected.collision + rejected.floor,
      rejected.inverse_kinematics, rejected.collision, rejected.floor);
  std::printf("%-20s %9s   %-23s   %-23s   %-17s\n", "", "verified", "t_opt s: median p95 max",
              "time s: median p95 max", "iterations");
  print_column("from the last goal", chain);
  print_column("  again, home guess", retry);
  print_column("from the start", from_home);
  if (options.starts > 0) {
    char name[32];
    std::snprintf(name, sizeof name, "multi-start, K = %d", options.starts);
    print_column(name, multistart);
  }
  if (options.daemon) {
    char name[40];
    std::snprintf(name, sizeof name, "the daemon's search");
    print_column(name, search);
  }
  std::printf("from the last goal, either guess: %d/%d verified (the home guess rescued %d)\n",
              chain.verified + rescued, chain.run, rescued);
  if (options.starts > 0)
    std::printf("t_opt within 1 %% of the best of %d starts: %d/%d goals\n", options.starts, within,
                compared);
  if (options.daemon && options.starts > 0)
    std::printf(
        "the daemon's search (up to %d guesses, %d at a time, within %g s): t_opt within 1 %% of "
        "the best of %d starts: %d/%d goals\n",
        daemon.cold_starts, daemon.cold_threads, daemon.cold_search_time, options.starts,
        search_within, search_compared);
  for (const auto& [name, column] :
       {std::pair<const char*, const Column*>{"from the last goal", &chain},
        {"again, home guess", &retry},
        {"from the start", &from_home},
        {"multi-start", &multistart},
        {"the daemon's search", &search}})
    for (const auto& [reason, n] : column->reasons)
      std::printf("failures, %s: %s: %d\n", name, reason.c_str(), n);
  for (const auto& f : failures) std::printf("  %s\n", f.c_str());
  // The figures to reach: exit status 1 when one is missed; with --daemon, of its search.
  using sim::percentile;
  const Column& judged = options.daemon ? search : chain;
  const int in = options.daemon ? search_within : within;
  const int of = options.daemon ? search_compared : compared;
  const double median = percentile(judged.time, 0.5), p95 = percentile(judged.time, 0.95);
  const struct {
    const char* name;
    double measured, goal;
    bool at_least;
  } figures[] = {{"verified from the last goal", static_cast<double>(judged.verified) / judged.run,
                  options.verified, true},
                 {"within 1 % of the best start", of ? static_cast<double>(in) / of : 0.0,
                  options.within_best, true},
                 {"cold solve p95 / median", median > 0.0 ? p95 / median : 0.0,
                  options.p95_over_median, false},
                 {"cold solve p95 (s)", p95, options.p95_time, false}};
  int missed = 0;
  for (const auto& f : figures) {
    if (std::isnan(f.goal)) continue;
    const bool ok = f.at_least ? f.measured >= f.goal : f.measured <= f.goal;
    missed += !ok;
    std::printf("figure: %s %.3f, to reach %s %.3f: %s\n", f.name, f.measured,
                f.at_least ? ">=" : "<=", f.goal, ok ? "reached" : "missed");
  }
  return missed ? 1 : 0;
}

}  // namespace

int bench_goals(const Args& args) {
  const char* usage =
      "usage: tandem bench goals SCENARIO.yaml [--count N] [--seed S] [--starts K] [--threads T] "
      "[--time-limit S] [--daemon] [--planner PLANNER.yaml] [--csv FILE] [--dump DIR] | tandem "
      "bench goals --set SET.yaml [options]\n";
  SweepOptions o;
  auto count = [&](size_t& i, int least) {
    const std::string& text = args[++i];
    char* end = nullptr;
    const long v = std::strtol(text.c_str(), &end, 10);
    if (end == text.c_str() || *end != '\0' || v < least || v > 1000000)
      throw Error("bench goals: " + args[i - 1] + " needs a whole number of at least " +
                  std::to_string(least) + ", not '" + text + "'");
    return static_cast<int>(v);
  };
  for (size_t i = 0; i < args.size(); ++i) {
    const bool value = i + 1 < args.size();
    if (args[i] == "--count" && value) {
      o.count = count(i, 1);
    } else if (args[i] == "--seed" && value) {
      o.seed = static_cast<unsigned>(count(i, 0));
    } else if (args[i] == "--starts" && value) {
      o.starts = count(i, 0);
    } else if (args[i] == "--threads" && value) {
      o.threads = count(i, 1);
    } else if (args[i] == "--time-limit" && value) {
      o.time_limit = std::atof(args[++i].c_str());
      if (!(o.time_limit >= 0.0))
        throw Error("bench goals: --time-limit needs seconds >= 0, not '" + args[i] + "'");
    } else if (args[i] == "--set" && value) {
      load_set(args[++i], o);
    } else if (args[i] == "--daemon") {
      o.daemon = true;
    } else if (args[i] == "--planner" && value) {
      o.planner = args[++i];
      o.daemon = true;
    } else if (args[i] == "--csv" && value) {
      o.csv = args[++i];
    } else if (args[i] == "--dump" && value) {
      o.dump = args[++i];
    } else if (o.scenario.empty() && args[i].rfind("--", 0) != 0) {
      o.scenario = args[i];
    } else {
      std::cerr << usage;
      return 2;
    }
  }
  if (o.scenario.empty()) {
    std::cerr << usage;
    return 2;
  }
  return sweep(o);
}

}  // namespace tandem::cli
