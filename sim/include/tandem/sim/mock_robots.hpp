#pragma once
// The robots of a scenario over LCM: plans arrive as trajectory_t, states leave as
// robot_state_t, on a simulated clock (utime = start_utime + simulated time), so that a run with
// a seed is deterministic. Faults on the way out: Gaussian noise on the published state, a
// latency, dropped messages. Every message that cannot be used is reported, never acted on.
#include <deque>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "tandem/lcmtypes/all.hpp"
#include "tandem/messaging/checked_subscriber.hpp"
#include "tandem/planner/scenario.hpp"
#include "tandem/sim/robot_simulator.hpp"

namespace tandem::sim {

struct MockRobotsSettings {
  SimulatorSettings simulator;
  double publish_rate = 200.0;    ///< Hz, robot_state_t per robot
  double position_noise = 0.0;    ///< standard deviation on the published q (m or rad)
  double velocity_noise = 0.0;    ///< on the published qd (m/s or rad/s)
  double latency = 0.0;           ///< s from measurement to publication
  double drop_probability = 0.0;  ///< of each state message
  unsigned seed = 1;
  int64_t start_utime = 0;  ///< us: the utime of simulated time 0
  std::string state_channel = "TANDEM_ROBOT_STATE";
  std::string trajectory_channel = "TANDEM_TRAJECTORY";
};

class MockRobots {
 public:
  /// The robots of `scenario`, at their starts. Throws tandem::Error for bad settings.
  MockRobots(lcm::LCM& lcm, const planner::Scenario& scenario, const MockRobotsSettings& settings);

  /// One control period: takes the messages that arrived, steps every robot, publishes the
  /// states that are due. False when a robot's integration failed (see errors()).
  bool step();
  /// Takes the messages that arrived, without stepping.
  void take_messages();

  double time() const;
  size_t size() const { return robots_.size(); }
  const RobotSimulator& robot(size_t i) const { return *robots_[i].sim; }
  /// Adds dqd to robot i's velocities: a disturbance impulse.
  void add_velocity(size_t i, const Eigen::VectorXd& dqd);
  /// Everything refused so far, in words, oldest first.
  const std::vector<std::string>& errors() const { return errors_; }
  int plans_received() const { return plans_; }
  int states_published() const { return published_; }

 private:
  struct Robot {
    const description::RobotDescription* description;
    std::unique_ptr<RobotSimulator> sim;
  };
  void on_trajectory(const tandem::trajectory_t& msg);
  void publish_due();

  lcm::LCM& lcm_;
  MockRobotsSettings settings_;
  std::vector<Robot> robots_;
  messaging::CheckedSubscriber<tandem::trajectory_t> subscriber_;
  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  std::deque<std::pair<double, tandem::robot_state_t>> outbox_;  ///< (due time, message)
  double next_sample_;  ///< s: states are sampled every 1 / publish_rate
  std::vector<std::string> errors_;
  int plans_ = 0, published_ = 0;
};

}  // namespace tandem::sim
