#pragma once
// The planner daemon's LCM side: robot states, goals, obstacle maps and (undecodable) messages in
// through checked decoding, plans, status messages and a heartbeat out. The loop itself is the
// Replanner's; this binds it to a transport, so that a test or the demo can run it on memq://.
#include <atomic>
#include <chrono>
#include <lcm/lcm-cpp.hpp>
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
  /// spin_once until `stop` is set (by a signal handler), the heartbeats from a thread of their
  /// own, so that a long solve does not stop them.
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
};

}  // namespace tandem::planner
