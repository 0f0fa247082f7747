#pragma once
// The planner daemon's LCM side: robot states, goals, obstacle maps and (undecodable) messages in
// through checked decoding, plans, status messages and a heartbeat out. The loop itself is the
// Replanner's; this binds it to a transport, so that a test or the demo can run it on memq://.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "tandem/lcmtypes/all.hpp"
#include "tandem/messaging/checked_subscriber.hpp"
#include "tandem/planner/replanner.hpp"

namespace tandem::planner {

struct PlannerChannels {
  std::string state = "TANDEM_ROBOT_STATE";
  std::string goal = "TANDEM_GOAL";
  std::string trajectory = "TANDEM_TRAJECTORY";
  std::string status = "TANDEM_PLANNER_STATUS";
  std::string heartbeat = "TANDEM_HEARTBEAT";
  std::string octomap = "TANDEM_OCTOMAP";
};

/// A planner YAML (config/planner/): robots, LCM URL and channels, the replanner's settings, the
/// OCP's and the obstacle maps' (`maps:`). Errors name the file and field.
struct PlannerConfig {
  std::string file;
  std::string lcm_url;  ///< empty: $TANDEM_LCM_URL
  PlannerChannels channels;
  std::vector<std::unique_ptr<description::RobotDescription>> robots;
  ReplannerSettings replan;
};
PlannerConfig load_planner_config(const std::string& file);

class PlannerDaemon : public ReplannerSink {
 public:
  PlannerDaemon(lcm::LCM& lcm, std::vector<const description::RobotDescription*> robots,
                const ReplannerSettings& settings, const PlannerChannels& channels = {});

  /// Handles the messages that arrived (waiting up to timeout_ms for the first), then sends a
  /// heartbeat when one is due (once a second of wall time).
  void spin_once(int timeout_ms);
  /// Until `stop` is set (by a signal handler): messages are received on a thread of their own
  /// and kept, the newest state of each robot and every goal and map in order, while this thread
  /// plans; heartbeats come from a third. So a long solve neither stops the heartbeats nor leaves
  /// a backlog behind (LCM drops what its buffers cannot hold, the newest first: after a 5 s
  /// cold solve the states left were 5 s old, and the next goal was planned from them).
  void run(const std::atomic<bool>& stop);

  void publish(const tandem::trajectory_t& plan) override;
  void publish(const tandem::planner_status_t& status) override;

  Replanner& replanner() { return replanner_; }
  int64_t heartbeats() const { return heartbeat_seq_.load(); }
  const tandem::planner_status_t& last_status() const { return last_status_; }

 private:
  template <typename T>
  void send(const std::string& channel, const T& msg);

  lcm::LCM& lcm_;
  PlannerChannels channels_;
  Replanner replanner_;
  messaging::CheckedSubscriber<tandem::robot_state_t> states_;
  messaging::CheckedSubscriber<tandem::goal_t> goals_;
  messaging::CheckedSubscriber<tandem::octomap_t> maps_;
  void heartbeat();
  std::atomic<int64_t> heartbeat_seq_{0};
  std::atomic<bool> heartbeat_thread_{false};
  std::mutex publish_mutex_;
  std::chrono::steady_clock::time_point next_heartbeat_;
  /// When the last state arrived, and whether its absence since was reported.
  std::chrono::steady_clock::time_point last_state_;
  bool silence_reported_ = false;
  bool state_handled_ = false;                  ///< in this spin_once
  bool map_handled_ = false;                    ///< in this spin_once
  bool goal_handled_ = false;                   ///< in this spin_once
  std::chrono::steady_clock::duration busy_{};  ///< in this spin_once, solving
  tandem::planner_status_t last_status_{};
  // run(): what the receiving thread kept for the planning one.
  struct Inbox {
    std::map<std::string, tandem::robot_state_t> states;  ///< the newest, by robot_id
    std::vector<std::function<void()>> events;            ///< goals, maps, bad messages
    bool empty() const { return states.empty() && events.empty(); }
  };
  // Runs `handle` now (spin_once), or keeps it for the planning thread (run).
  void deliver(std::function<void()> handle);
  std::atomic<bool> receiving_{false};
  std::mutex inbox_mutex_;
  std::condition_variable inbox_ready_;
  Inbox inbox_;
  std::atomic<std::chrono::steady_clock::rep> last_receipt_{0};  ///< of a state, run()
};

}  // namespace tandem::planner
