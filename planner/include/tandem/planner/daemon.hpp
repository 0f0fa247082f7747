#pragma once
// The planner daemon's LCM side: robot states, goals, obstacle maps and (undecodable) messages in
// through checked decoding, plans, status messages and a heartbeat out. The loop itself is the
// Replanner's; this binds it to a transport, so that a test or the demo can run it on memq://.
// Nothing that throws leaves its threads: an exception is logged, reported and the loop goes on.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <mutex>
#include <optional>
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

/// Signed goals (messaging/auth.hpp): with a key, goals and cancels are taken only as
/// signed_goal_t with a MAC under it, signed later than the last one taken (and than the
/// daemon's start) and within `window` of the planner's wall clock, so a recorded one cannot be
/// replayed.
struct AuthSettings {
  std::vector<std::uint8_t> key;  ///< empty: goals need no signature (the default)
  double window = 30.0;           ///< s
};
/// The key of a key file (hex, `openssl rand -hex 32`): a regular file of at most 4 KiB that
/// only its owner may read. Throws tandem::Error naming the file.
std::vector<std::uint8_t> load_auth_key(const std::string& file);

/// A planner YAML (config/planner/): robots, LCM URL and channels, the replanner's settings
/// (`replan:`, `limits:`), the OCP's, the obstacle maps' (`maps:`) and signed goals (`auth:`).
/// Errors name the file and field.
struct PlannerConfig {
  std::string file;
  std::string lcm_url;  ///< empty: $TANDEM_LCM_URL
  PlannerChannels channels;
  std::vector<std::unique_ptr<description::RobotDescription>> robots;
  ReplannerSettings replan;
  AuthSettings auth;
};
PlannerConfig load_planner_config(const std::string& file);

class PlannerDaemon : public ReplannerSink {
 public:
  PlannerDaemon(lcm::LCM& lcm, std::vector<const description::RobotDescription*> robots,
                const ReplannerSettings& settings, const PlannerChannels& channels = {},
                AuthSettings auth = {});
  ~PlannerDaemon() override;

  /// The clock (us) states are stamped with as they arrive (Replanner::set_clock): a replay
  /// gives its log's times, so that it is deterministic. spin_once() has none unless given one
  /// (lockstep runs, where the robots' clock is the simulation's); run() takes the steady clock.
  void set_clock(Replanner::Clock clock);

  /// Handles the messages that arrived (waiting up to timeout_ms for the first), then sends a
  /// heartbeat when one is due (once a second of wall time).
  void spin_once(int timeout_ms);
  /// Until `stop` is set (by a signal handler; a solve in progress stops at Ipopt's next
  /// iteration): messages are received on a thread of their own and queued in order, stamped
  /// with their arrival, while this thread plans (on all of them, then once from the newest);
  /// heartbeats come from a third, maps are built on a fourth. So a long solve neither stops the
  /// heartbeats nor leaves a backlog in LCM's buffers (which drop the newest first: after a 5 s
  /// cold solve the states left were 5 s old, and the next goal was planned from them). The
  /// queue holds at most limits.max_queued_bytes; beyond, messages are dropped and counted.
  void run(const std::atomic<bool>& stop);

  void publish(const tandem::trajectory_t& plan) override;
  void publish(const tandem::planner_status_t& status) override;

  Replanner& replanner() { return replanner_; }
  int64_t heartbeats() const { return heartbeat_seq_.load(); }
  const tandem::planner_status_t& last_status() const { return last_status_; }

 private:
  template <typename T>
  void send(const std::string& channel, const T& msg);
  // Runs `f`; what it throws is logged and reported (Replanner::on_error).
  void guarded(const std::function<void()>& f);
  void error(const std::string& what);
  static void receive_goal(const lcm::ReceiveBuffer* rbuf, const std::string& channel,
                           PlannerDaemon* self);
  void on_goal_bytes(const void* data, std::uint32_t size, const std::string& channel);
  void refuse_goal(const std::string& message, std::optional<int64_t> goal_id);

  lcm::LCM& lcm_;
  PlannerChannels channels_;
  Replanner replanner_;
  messaging::CheckedSubscriber<tandem::robot_state_t> states_;
  messaging::DecodeLimits limits_;
  lcm::Subscription* goals_ = nullptr;  ///< goal_t, or signed_goal_t (receive_goal)
  messaging::CheckedSubscriber<tandem::octomap_t> maps_;
  AuthSettings auth_;
  int64_t last_signed_ = 0;  ///< us, wall clock: the newest signed goal's time (or the start)
  Replanner::Clock clock_;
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
  // run(): what the receiving thread queued for the planning one.
  struct Inbox {
    std::vector<std::function<void()>> events;  ///< in order of arrival
    std::size_t bytes = 0;                      ///< of the messages they hold
    int dropped = 0;                            ///< messages dropped, the queue full
    bool states = false;                        ///< a state among them
    bool empty() const { return events.empty() && dropped == 0; }
  };
  // Runs `handle` now (spin_once), or queues it for the planning thread (run); `bytes`: what
  // it holds. Either way guarded.
  void deliver(std::function<void()> handle, std::size_t bytes, bool state = false);
  std::atomic<bool> receiving_{false};
  std::mutex inbox_mutex_;
  std::condition_variable inbox_ready_;
  Inbox inbox_;
  std::atomic<std::chrono::steady_clock::rep> last_receipt_{0};  ///< of a state, run()
};

}  // namespace tandem::planner
