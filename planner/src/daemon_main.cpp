// tandem-planner CONFIG.yaml [--url URL]: the planner daemon (see planner/README.md).
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>

#include <unistd.h>

#include "tandem/dynamics/error.hpp"
#include "tandem/planner/daemon.hpp"

namespace {
std::atomic<bool> stop{false};
void on_signal(int) {
  stop = true;
}
// SIGHUP, SIGUSR1, SIGUSR2 would end the process (their default): said on stderr and ignored.
// The configuration is read once (a reload would change robots and channels under a running
// loop): restart the daemon to read it again.
void on_ignored(int signal) {
  const char* what = signal == SIGHUP    ? "tandem-planner: SIGHUP ignored (restart to reload)\n"
                     : signal == SIGUSR1 ? "tandem-planner: SIGUSR1 ignored\n"
                                         : "tandem-planner: SIGUSR2 ignored\n";
  const ssize_t written = write(STDERR_FILENO, what, std::strlen(what));
  (void)written;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2 && !(argc == 4 && std::strcmp(argv[2], "--url") == 0)) {
    std::cerr << "usage: tandem-planner CONFIG.yaml [--url LCM_URL]\n";
    return 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  for (const int s : {SIGHUP, SIGUSR1, SIGUSR2}) std::signal(s, on_ignored);
  std::signal(SIGPIPE, SIG_IGN);  // a TCP provider's closed peer is an error, not an end
  tandem::planner::keep_solver_memory_on_heap();
  try {
    tandem::planner::PlannerConfig config = tandem::planner::load_planner_config(argv[1]);
    std::string url = argc == 4 ? argv[3] : config.lcm_url;
    if (url.empty() && std::getenv("TANDEM_LCM_URL")) url = std::getenv("TANDEM_LCM_URL");
    // LCM's default URL is multicast on the host's network: never fall back to it.
    if (url.empty())
      throw tandem::Error(config.file +
                          ": lcm.url is not set and neither is "
                          "$TANDEM_LCM_URL (or give --url)");
    lcm::LCM lcm(url);
    if (!lcm.good()) throw tandem::Error("cannot open LCM at '" + url + "'");
    std::vector<const tandem::description::RobotDescription*> robots;
    for (const auto& r : config.robots) robots.push_back(r.get());
    tandem::planner::PlannerDaemon daemon(lcm, robots, config.replan, config.channels, config.auth);
    std::printf("tandem-planner: %zu robots, LCM %s, states on %s, goals on %s%s\n", robots.size(),
                url.c_str(), config.channels.state.c_str(), config.channels.goal.c_str(),
                config.auth.key.empty() ? "" : " (signed only)");
    std::fflush(stdout);
    daemon.run(stop);
    std::printf("tandem-planner: stopped; %lld plans, %d re-solves, %lld heartbeats\n",
                static_cast<long long>(daemon.replanner().plan_id()), daemon.replanner().replans(),
                static_cast<long long>(daemon.heartbeats()));
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "tandem-planner: " << e.what() << "\n";
    return 1;
  }
}
