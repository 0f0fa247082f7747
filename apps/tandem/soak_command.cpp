// `tandem soak`: the soak of the deployed processes. tandem-planner and tandem-sim run as
// processes on the bus of $TANDEM_LCM_URL (bench/soak starts them in a private namespace); this
// sends goal after goal (the scenario's, then back to its start; or seeded random reachable
// goals, planner/goal_sampler.hpp), each when the one before is REACHED or FAILED (or, for a
// seeded share of the random goals, while the robots still move on the one before), and watches
// the planner: its resident memory (from /proc) and its heartbeats (gaps on arrival, and numbers
// skipped).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <lcm/lcm-cpp.hpp>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "commands.hpp"
#include "tandem/dynamics/error.hpp"
#include "tandem/messaging/checked.hpp"
#include "tandem/planner/daemon.hpp"
#include "tandem/planner/goal_sampler.hpp"
#include "tandem/planner/plan_message.hpp"
#include "tandem/planner/scenario.hpp"
#include "tandem/sim/closed_loop.hpp"
#include "tandem/sim/command_line.hpp"

namespace tandem::cli {
namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

int64_t wall_utime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// Random goals (--random-goals): the sampler's seed, and the share of goals sent while the robots
// still move on the goal before (a seeded draw per goal), after a delay drawn within
// [0.1, 1] s of that goal's first EXECUTING status.
struct RandomGoals {
  std::optional<unsigned> seed;
  double mid_motion = 0.0;
  std::string csv;  ///< one row per goal
};

struct Soak {
  int reached = 0, failed = 0, stuck = 0, unreachable = 0, preempted = 0;
  int64_t heartbeats = 0, skipped = 0, last_seq = 0;
  double worst_gap = 0.0;  ///< s between two heartbeats' arrivals
  Clock::time_point last_beat{};
  std::vector<long> rss_kb;  ///< the planner's, once a minute
};

// A number of minutes or seconds: > 0, and at most a year.
double positive(const std::string& text, const std::string& option) {
  const double x = sim::parse_number(text, option);
  if (!(x > 0.0 && x <= 525600.0))
    throw Error(option + ": " + text + " is out of range (0, 525600]");
  return x;
}

// A verdict's words that say the goal cannot be reached at all (not that it could not be solved).
bool says_unreachable(const std::string& message) {
  return message.find("unreachable") != std::string::npos ||
         message.find("out of reach") != std::string::npos;
}

int soak(const std::string& scenario_file, int pid, double minutes, double goal_timeout,
         const RandomGoals& random) {
  const char* url = std::getenv("TANDEM_LCM_URL");
  if (!url || !*url) {
    std::cerr << "tandem soak: $TANDEM_LCM_URL is not set (run it inside tools/netns-run)\n";
    return 2;
  }
  const planner::Scenario scenario = planner::load_scenario(scenario_file);
  const planner::OcpProblem back = sim::return_problem(scenario.problem);
  lcm::LCM lcm(url);
  if (!lcm.good()) {
    std::cerr << "tandem soak: cannot open LCM at " << url << "\n";
    return 1;
  }
  const planner::PlannerChannels channels;
  std::optional<planner::GoalSampler> sampler;
  const std::vector<Eigen::VectorXd> stay(scenario.problem.robots.size());  // starts: unused
  std::mt19937 rng(random.seed.value_or(0));
  if (random.seed) {
    planner::GoalSamplerOptions o;
    o.seed = *random.seed;
    sampler.emplace(scenario.problem, scenario.settings, o);
  }
  std::unique_ptr<std::ofstream> csv;
  if (!random.csv.empty()) {
    csv = std::make_unique<std::ofstream>(random.csv);
    if (!*csv) throw Error(random.csv + ": cannot write the CSV file");
    *csv << "goal,mid_motion,outcome,seconds,message\n";
  }
  Soak s;
  int64_t goal_id = 0;
  bool due = true;
  // The goal being worked on: sent while the robots move on the one before; the next one to be
  // sent before this one ends (and when, once it is EXECUTING).
  bool sent_mid_motion = false, preempt = false, next_mid_motion = false;
  std::optional<Clock::time_point> preempt_at;
  auto goal_sent = Clock::now();
  auto verdict = [&](const char* outcome, const std::string& message) {
    if (csv) {
      std::string words = message;
      std::replace(words.begin(), words.end(), '"', '\'');
      *csv << goal_id << "," << sent_mid_motion << "," << outcome << "," << since(goal_sent)
           << ",\"" << words << "\"\n";
    }
    preempt_at.reset();
    due = true;
  };
  messaging::CheckedSubscriber<tandem::planner_status_t> statuses(
      lcm, channels.status,
      [&](const tandem::planner_status_t& msg, const std::string&) {
        if (msg.goal_id != goal_id || due) return;
        if (msg.state == tandem::planner_status_t::REACHED) {
          ++s.reached;
          verdict("reached", msg.message);
        } else if (msg.state == tandem::planner_status_t::FAILED ||
                   msg.state == tandem::planner_status_t::REJECTED) {
          const bool unreachable = says_unreachable(msg.message);
          ++(unreachable ? s.unreachable : s.failed);
          std::printf("  goal %lld%s: %s (last solve %.3f s, %d iterations)\n",
                      static_cast<long long>(goal_id), sent_mid_motion ? " (sent mid-motion)" : "",
                      msg.message.c_str(), msg.solve_time, msg.iterations);
          verdict(unreachable ? "unreachable" : "failed", msg.message);
        } else if (msg.state == tandem::planner_status_t::EXECUTING && preempt && !preempt_at) {
          preempt_at = Clock::now() +
                       std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                           std::uniform_real_distribution<double>(0.1, 1.0)(rng)));
        }
      },
      [](const std::string&, const std::string& error) {
        std::printf("  bad status message: %s\n", error.c_str());
      });
  messaging::CheckedSubscriber<tandem::heartbeat_t> beats(
      lcm, channels.heartbeat,
      [&](const tandem::heartbeat_t& msg, const std::string&) {
        const auto now = Clock::now();
        if (s.heartbeats++ > 0) {
          s.worst_gap =
              std::max(s.worst_gap, std::chrono::duration<double>(now - s.last_beat).count());
          s.skipped += std::max<int64_t>(0, msg.seq - s.last_seq - 1);
        }
        s.last_beat = now;
        s.last_seq = msg.seq;
      },
      [](const std::string&, const std::string&) {});

  std::printf("soak: %s, %.0f min, planner pid %d", scenario_file.c_str(), minutes, pid);
  if (random.seed)
    std::printf(", random goals of seed %u, %.0f %% of them sent mid-motion", *random.seed,
                100.0 * random.mid_motion);
  std::printf("\n");
  std::printf("%8s %8s %7s %6s %9s %10s %9s\n", "minute", "reached", "failed", "stuck", "RSS kB",
              "heartbeats", "worst gap");
  const auto start = Clock::now();
  auto next_sample = start + std::chrono::minutes(1);
  s.rss_kb.push_back(sim::resident_kb(pid));
  while (since(start) < 60.0 * minutes) {
    if (!due && since(goal_sent) > goal_timeout) {
      ++s.stuck;
      std::printf("  goal %lld: no verdict in %.0f s\n", static_cast<long long>(goal_id),
                  goal_timeout);
      verdict("no verdict", "");
    }
    if (!due && preempt_at && Clock::now() >= *preempt_at) {
      ++s.preempted;
      next_mid_motion = true;
      verdict("preempted", "");
    }
    if (due) {
      ++goal_id;
      due = false;
      sent_mid_motion = next_mid_motion;
      next_mid_motion = false;
      preempt =
          sampler && std::uniform_real_distribution<double>(0.0, 1.0)(rng) < random.mid_motion;
      const planner::OcpProblem next =
          sampler            ? planner::with_goal(scenario.problem, stay, sampler->next())
          : goal_id % 2 == 1 ? scenario.problem
                             : back;
      const tandem::goal_t goal = planner::goal_message(next, goal_id, wall_utime());
      const std::vector<std::uint8_t> bytes = messaging::encode_to_vector(goal);
      lcm.publish(channels.goal, bytes.data(), static_cast<unsigned>(bytes.size()));
      goal_sent = Clock::now();
    }
    lcm.handleTimeout(50);
    if (Clock::now() >= next_sample) {
      next_sample += std::chrono::minutes(1);
      const long rss = sim::resident_kb(pid);
      if (rss == 0) {
        std::printf("soak: the planner (pid %d) is gone\n", pid);
        return 1;
      }
      s.rss_kb.push_back(rss);
      std::printf("%8zu %8d %7d %6d %9ld %10lld %7.2f s\n", s.rss_kb.size() - 1, s.reached,
                  s.failed, s.stuck, rss, static_cast<long long>(s.heartbeats), s.worst_gap);
      std::fflush(stdout);
    }
  }
  // The first minute is the warm-up (first solves, MUMPS's work arrays): growth counts from it.
  const long first = s.rss_kb.size() > 1 ? s.rss_kb[1] : s.rss_kb.front();
  const long most = *std::max_element(s.rss_kb.begin(), s.rss_kb.end());
  std::printf(
      "soak done: %d goals reached, %d failed, %d unreachable, %d without verdict, %d "
      "preempted by the next; planner RSS %ld kB after the first minute, %ld kB at the end, at "
      "most %ld kB; %lld heartbeats, %lld skipped, worst gap %.2f s\n",
      s.reached, s.failed, s.unreachable, s.stuck, s.preempted, first, s.rss_kb.back(), most,
      static_cast<long long>(s.heartbeats), static_cast<long long>(s.skipped), s.worst_gap);
  return s.reached > 0 && s.skipped == 0 ? 0 : 1;
}

}  // namespace

int soak_command(const Args& args) {
  const char* usage =
      "usage: tandem soak SCENARIO.yaml --planner-pid PID [--minutes M] [--goal-timeout S]\n"
      "         [--random-goals SEED [--mid-motion FRACTION] [--goals-csv FILE]]\n"
      "  (on the bus of $TANDEM_LCM_URL, with tandem-planner and tandem-sim running: bench/soak)\n";
  if (args.empty()) {
    std::cerr << usage;
    return 2;
  }
  int pid = 0;
  double minutes = 60.0, goal_timeout = 60.0;
  RandomGoals random;
  for (size_t i = 1; i < args.size(); ++i) {
    const bool has_value = i + 1 < args.size();
    if (args[i] == "--planner-pid" && has_value)
      pid = static_cast<int>(
          sim::parse_integer(args[++i], "--planner-pid", 1, std::numeric_limits<int>::max()));
    else if (args[i] == "--minutes" && has_value)
      minutes = positive(args[++i], "--minutes");
    else if (args[i] == "--goal-timeout" && has_value)
      goal_timeout = positive(args[++i], "--goal-timeout");
    else if (args[i] == "--random-goals" && has_value)
      random.seed = static_cast<unsigned>(
          sim::parse_integer(args[++i], "--random-goals", 1, std::numeric_limits<unsigned>::max()));
    else if (args[i] == "--mid-motion" && has_value)
      random.mid_motion = sim::parse_number(args[++i], "--mid-motion");
    else if (args[i] == "--goals-csv" && has_value)
      random.csv = args[++i];
    else {
      std::cerr << usage;
      return 2;
    }
  }
  if (pid == 0 || !(random.mid_motion >= 0.0 && random.mid_motion <= 1.0) ||
      (!random.seed && (random.mid_motion > 0.0 || !random.csv.empty()))) {
    std::cerr << usage;
    return 2;
  }
  return soak(args[0], pid, minutes, goal_timeout, random);
}

}  // namespace tandem::cli
