// tandem-sim: the robots of a scenario as mock robots over LCM (see mock_robots.hpp).
#include <malloc.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <sstream>
#include <thread>

#include "tandem/dynamics/error.hpp"
#include "tandem/sim/command_line.hpp"
#include "tandem/sim/mock_robots.hpp"
#include "tandem/sim/obstacle_script.hpp"

namespace {

volatile std::sig_atomic_t stop = 0;

const char* kUsage =
    "usage: tandem-sim SCENARIO.yaml [options]\n"
    "  --lcm URL            LCM provider (default: $TANDEM_LCM_URL, else memq://)\n"
    "  --duration S         simulated seconds to run (default: until SIGINT/SIGTERM)\n"
    "  --speed X            simulated seconds per wall second, 0.001 to 1000, 0 = as fast as\n"
    "                       possible (1)\n"
    "  --rate HZ            robot_state_t per robot and second (200)\n"
    "  --noise Q QD         standard deviations on published q and qd (0 0)\n"
    "  --latency S          from measurement to publication, at most 10 (0)\n"
    "  --drop P             probability that a state message is dropped (0)\n"
    "  --payload KG         mass at the TCPs, unknown to the controller (0)\n"
    "  --impulse T R J DQD  at simulated time T add DQD to joint J's velocity of robot R\n"
    "  --seed N             for noise and drops (1)\n"
    "  --start-utime US     utime of simulated time 0 (default: the wall clock at start)\n"
    "  --wait-for-plan      keep the clock at 0 until the first plan arrives (log tests)\n"
    "  --map FILE           an OctoMap .bt/.ot published as octomap_t (with the box, if any)\n"
    "  --moving-box CX CY CZ SX SY SZ VX VY VZ\n"
    "                       a box of size S (m) centred at C, moving at V (m/s), in the map\n"
    "  --box-time T         simulated time at which the box appears, at C (0)\n"
    "  --map-rate HZ        maps per simulated second, at most 100 (5; 0: once, and when the\n"
    "                       box appears)\n"
    "  --map-resolution M   voxel edge of the box without --map, 0.001 to 10 (0.05); the box\n"
    "                       spans at most 2^21 voxels\n"
    "  --state-channel C, --trajectory-channel C, --octomap-channel C\n"
    "exit status: 0 done, 1 a robot's simulation failed, 2 bad input or usage\n";

constexpr double kMaxLatency = 10.0;  // s: the states in flight are kept until they are due

int run(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help") {
    std::cerr << kUsage;
    return args.empty() ? 2 : 0;
  }
  const char* env_url = std::getenv("TANDEM_LCM_URL");
  std::string url = env_url ? env_url : "memq://";
  double duration = -1.0, speed = 1.0;
  bool wait_for_plan = false;
  struct Impulse {
    double t;
    std::string robot, joint;
    double dqd;
    bool done = false;
  };
  std::vector<Impulse> impulses;
  tandem::sim::MockRobotsSettings settings;
  tandem::sim::ObstacleScript obstacles;
  double box_time = 0.0;
  settings.start_utime = std::chrono::duration_cast<std::chrono::microseconds>(
                             std::chrono::system_clock::now().time_since_epoch())
                             .count();
  for (size_t i = 1; i < args.size(); ++i) {
    auto value = [&](const char* what) {
      if (i + 1 >= args.size()) throw tandem::Error(std::string(what) + " needs a value");
      return args[++i];
    };
    auto number = [&](const char* what) { return tandem::sim::parse_number(value(what), what); };
    // A number within [lo, hi].
    auto within = [&](const char* what, double lo, double hi) {
      const double x = number(what);
      if (x < lo || x > hi) {
        std::ostringstream s;
        s << what << ": " << x << " is out of range [" << lo << ", " << hi << "]";
        throw tandem::Error(s.str());
      }
      return x;
    };
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const std::string& a = args[i];
    if (a == "--lcm")
      url = value("--lcm");
    else if (a == "--duration")
      duration = within("--duration", 0.0, kInf);
    else if (a == "--speed") {
      // 0 or a rate of the clock the wall clock's sleeps can follow.
      speed = number("--speed");
      if (speed != 0.0 && !(speed >= 1e-3 && speed <= 1e3)) {
        std::ostringstream s;
        s << "--speed: " << speed << " is neither 0 nor within [0.001, 1000]";
        throw tandem::Error(s.str());
      }
    } else if (a == "--rate")
      settings.publish_rate = number("--rate");
    else if (a == "--noise") {
      settings.position_noise = number("--noise");
      settings.velocity_noise = number("--noise");
    } else if (a == "--latency")
      settings.latency = within("--latency", 0.0, kMaxLatency);
    else if (a == "--drop")
      settings.drop_probability = number("--drop");
    else if (a == "--payload")
      settings.simulator.payload_mass = number("--payload");
    else if (a == "--seed")
      settings.seed = static_cast<unsigned>(tandem::sim::parse_integer(
          value("--seed"), "--seed", 0, std::numeric_limits<unsigned>::max()));
    else if (a == "--start-utime")
      settings.start_utime = tandem::sim::parse_integer(value("--start-utime"), "--start-utime");
    else if (a == "--wait-for-plan")
      wait_for_plan = true;
    else if (a == "--state-channel")
      settings.state_channel = value("--state-channel");
    else if (a == "--trajectory-channel")
      settings.trajectory_channel = value("--trajectory-channel");
    else if (a == "--octomap-channel")
      obstacles.channel = value("--octomap-channel");
    else if (a == "--map")
      obstacles.map = tandem::sim::load_octree(value("--map"));
    else if (a == "--moving-box")
      obstacles.box = tandem::sim::parse_moving_box(args, i, "--moving-box");
    else if (a == "--box-time")
      box_time = number("--box-time");
    else if (a == "--map-rate")
      obstacles.rate = number("--map-rate");
    else if (a == "--map-resolution")
      obstacles.resolution = number("--map-resolution");
    else if (a == "--impulse") {
      Impulse imp;
      imp.t = number("--impulse");
      imp.robot = value("--impulse");
      imp.joint = value("--impulse");
      imp.dqd = number("--impulse");
      impulses.push_back(imp);
    } else {
      std::cerr << "tandem-sim: unknown option '" << a << "'\n" << kUsage;
      return 2;
    }
  }
  const tandem::planner::Scenario scenario = tandem::planner::load_scenario(args[0]);
  for (const auto& imp : impulses) {
    bool known = false;
    for (const auto& r : scenario.problem.robots)
      for (const auto& joint : r.robot->model->joints())
        known |= r.robot->name == imp.robot && joint.name == imp.joint;
    if (!known)
      throw tandem::Error("--impulse: the scenario has no robot '" + imp.robot +
                          "' with a joint '" + imp.joint + "'");
  }
  lcm::LCM lcm(url);
  if (!lcm.good()) throw tandem::Error("cannot open LCM at '" + url + "'");
  tandem::sim::MockRobots robots(lcm, scenario, settings);
  if (obstacles.box) obstacles.box->appear = box_time;
  tandem::sim::MapPublisher maps(lcm, obstacles, settings.start_utime);
  std::signal(SIGINT, [](int) { stop = 1; });
  std::signal(SIGTERM, [](int) { stop = 1; });
  // The clock starts with the first plan: runs then do not depend on how fast this machine is.
  while (wait_for_plan && !stop && robots.plans_received() == 0) {
    lcm.handleTimeout(100);
    robots.take_messages();
  }
  const auto wall_start = std::chrono::steady_clock::now();
  size_t reported = 0;
  while (!stop && (duration < 0.0 || robots.time() < duration)) {
    for (auto& imp : impulses) {
      if (imp.done || robots.time() < imp.t) continue;
      imp.done = true;
      for (size_t r = 0; r < robots.size(); ++r) {
        const auto& d = scenario.problem.robots[r].robot;
        if (d->name != imp.robot) continue;
        Eigen::VectorXd dqd = Eigen::VectorXd::Zero(d->model->nv());
        dqd[d->model->joint_id(imp.joint)] = imp.dqd;
        robots.add_velocity(r, dqd);
      }
    }
    const bool ok = robots.step();
    maps.publish_due(robots.time());
    for (; reported < robots.errors().size(); ++reported)
      std::fprintf(stderr, "tandem-sim: %s\n", robots.errors()[reported].c_str());
    if (!ok) return 1;
    if (speed > 0.0)
      std::this_thread::sleep_until(wall_start +
                                    std::chrono::duration<double>(robots.time() / speed));
  }
  std::printf(
      "tandem-sim: %.3f s simulated, %d plans received, %d states published, %zu "
      "messages refused, %d maps published\n",
      robots.time(), robots.plans_received(), robots.states_published(), robots.errors().size(),
      maps.published());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // As in `tandem`: keep large work arrays on the heap.
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  return tandem::sim::guarded_main("tandem-sim", [&] { return run(argc, argv); });
}
