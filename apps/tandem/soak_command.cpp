// `tandem soak`: the soak of the deployed processes. tandem-planner and tandem-sim run as
// processes on the bus of $TANDEM_LCM_URL (bench/soak starts them in a private namespace); this
// sends goal after goal (the scenario's, then back to its start), each when the one before is
// REACHED or FAILED, and watches the planner: its resident memory (from /proc) and its
// heartbeats (gaps on arrival, and numbers skipped).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <lcm/lcm-cpp.hpp>
#include <limits>
#include <string>
#include <vector>

#include "commands.hpp"
#include "tandem/dynamics/error.hpp"
#include "tandem/messaging/checked.hpp"
#include "tandem/planner/daemon.hpp"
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

struct Soak {
  int reached = 0, failed = 0, stuck = 0;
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

int soak(const std::string& scenario_file, int pid, double minutes, double goal_timeout) {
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
  Soak s;
  int64_t goal_id = 0;
  bool due = true;
  messaging::CheckedSubscriber<tandem::planner_status_t> statuses(
      lcm, channels.status,
      [&](const tandem::planner_status_t& msg, const std::string&) {
        if (msg.goal_id != goal_id || due) return;
        if (msg.state == tandem::planner_status_t::REACHED) {
          ++s.reached;
          due = true;
        } else if (msg.state == tandem::planner_status_t::FAILED ||
                   msg.state == tandem::planner_status_t::REJECTED) {
          ++s.failed;
          std::printf("  goal %lld: %s (last solve %.3f s, %d iterations)\n",
                      static_cast<long long>(goal_id), msg.message.c_str(), msg.solve_time,
                      msg.iterations);
          due = true;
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

  std::printf("soak: %s, %.0f min, planner pid %d\n", scenario_file.c_str(), minutes, pid);
  std::printf("%8s %8s %7s %6s %9s %10s %9s\n", "minute", "reached", "failed", "stuck", "RSS kB",
              "heartbeats", "worst gap");
  const auto start = Clock::now();
  auto goal_sent = start, next_sample = start + std::chrono::minutes(1);
  s.rss_kb.push_back(sim::resident_kb(pid));
  while (since(start) < 60.0 * minutes) {
    if (!due && since(goal_sent) > goal_timeout) {
      ++s.stuck;
      std::printf("  goal %lld: no verdict in %.0f s\n", static_cast<long long>(goal_id),
                  goal_timeout);
      due = true;
    }
    if (due) {
      ++goal_id;
      due = false;
      const tandem::goal_t goal =
          planner::goal_message(goal_id % 2 == 1 ? scenario.problem : back, goal_id, wall_utime());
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
      "soak done: %d goals reached, %d failed, %d without verdict; planner RSS %ld kB after the "
      "first minute, %ld kB at the end, at most %ld kB; %lld heartbeats, %lld skipped, worst "
      "gap %.2f s\n",
      s.reached, s.failed, s.stuck, first, s.rss_kb.back(), most,
      static_cast<long long>(s.heartbeats), static_cast<long long>(s.skipped), s.worst_gap);
  return s.reached > 0 && s.skipped == 0 ? 0 : 1;
}

}  // namespace

int soak_command(const Args& args) {
  const char* usage =
      "usage: tandem soak SCENARIO.yaml --planner-pid PID [--minutes M] [--goal-timeout S]\n"
      "  (on the bus of $TANDEM_LCM_URL, with tandem-planner and tandem-sim running: bench/soak)\n";
  if (args.empty()) {
    std::cerr << usage;
    return 2;
  }
  int pid = 0;
  double minutes = 60.0, goal_timeout = 60.0;
  for (size_t i = 1; i < args.size(); ++i) {
    const bool has_value = i + 1 < args.size();
    if (args[i] == "--planner-pid" && has_value)
      pid = static_cast<int>(
          sim::parse_integer(args[++i], "--planner-pid", 1, std::numeric_limits<int>::max()));
    else if (args[i] == "--minutes" && has_value)
      minutes = positive(args[++i], "--minutes");
    else if (args[i] == "--goal-timeout" && has_value)
      goal_timeout = positive(args[++i], "--goal-timeout");
    else {
      std::cerr << usage;
      return 2;
    }
  }
  if (pid == 0) {
    std::cerr << usage;
    return 2;
  }
  return soak(args[0], pid, minutes, goal_timeout);
}

}  // namespace tandem::cli
