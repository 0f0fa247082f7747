#include "tandem/sim/mock_robots.hpp"

#include <cmath>

#include "tandem/dynamics/error.hpp"
#include "tandem/messaging/checked.hpp"
#include "tandem/planner/plan_message.hpp"

namespace tandem::sim {

MockRobots::MockRobots(lcm::LCM& lcm, const planner::Scenario& scenario,
                       const MockRobotsSettings& settings)
    : lcm_(lcm),
      settings_(settings),
      subscriber_(
          lcm, settings.trajectory_channel,
          [this](const tandem::trajectory_t& msg, const std::string&) { on_trajectory(msg); },
          [this](const std::string& error, const std::string& channel) {
            errors_.push_back(channel + ": " + error);
          }),
      rng_(settings.seed),
      next_sample_(1.0 / settings.publish_rate) {
  if (!(settings.publish_rate > 0.0) || !(settings.position_noise >= 0.0) ||
      !(settings.velocity_noise >= 0.0) || !(settings.latency >= 0.0) ||
      !(settings.drop_probability >= 0.0 && settings.drop_probability <= 1.0))
    throw Error(
        "simulator: publish_rate must be > 0, noise and latency >= 0, drop_probability in [0, 1]");
  for (const auto& r : scenario.problem.robots)
    robots_.push_back(
        {r.robot, std::make_unique<RobotSimulator>(*r.robot, r.q0, settings.simulator)});
}

double MockRobots::time() const {
  return robots_.empty() ? 0.0 : robots_.front().sim->time();
}

void MockRobots::add_velocity(size_t i, const Eigen::VectorXd& dqd) {
  robots_.at(i).sim->add_velocity(dqd);
}

// A plan replaces the robots' references as a whole, or not at all: one bad robot entry refuses
// the message, so robots of one plan never follow different plans.
void MockRobots::on_trajectory(const tandem::trajectory_t& msg) {
  std::vector<std::pair<size_t, planner::OcpSolution>> plans;
  for (const auto& entry : msg.robots) {
    size_t index = robots_.size();
    for (size_t i = 0; i < robots_.size(); ++i)
      if (robots_[i].description->name == entry.robot_id) index = i;
    if (index == robots_.size()) {
      errors_.push_back("plan " + std::to_string(msg.plan_id) + ": no robot '" + entry.robot_id +
                        "' here");
      return;
    }
    planner::OcpSolution plan;
    std::string error = planner::plan_from_message(entry, *robots_[index].description->model, plan);
    if (error.empty()) error = check_plan(plan, 0, robots_[index].description->model->nv());
    if (!error.empty()) {
      errors_.push_back("plan " + std::to_string(msg.plan_id) + ": " + error);
      return;
    }
    plans.push_back({index, std::move(plan)});
  }
  const double start = static_cast<double>(msg.start_utime - settings_.start_utime) * 1e-6;
  for (auto& [index, plan] : plans) robots_[index].sim->set_trajectory(plan, 0, start);
  ++plans_;
}

void MockRobots::publish_due() {
  while (!outbox_.empty() && outbox_.front().first <= time() + 1e-12) {
    const std::vector<std::uint8_t> bytes = messaging::encode_to_vector(outbox_.front().second);
    lcm_.publish(settings_.state_channel, bytes.data(), static_cast<unsigned>(bytes.size()));
    outbox_.pop_front();
    ++published_;
  }
}

void MockRobots::take_messages() {
  while (lcm_.handleTimeout(0) > 0) {
  }
}

bool MockRobots::step() {
  take_messages();
  bool ok = true;
  for (auto& r : robots_)
    if (!r.sim->step()) {
      errors_.push_back("robot '" + r.description->name + "': " + r.sim->message());
      ok = false;
    }
  if (time() + 1e-12 >= next_sample_) {
    next_sample_ += 1.0 / settings_.publish_rate;
    for (auto& r : robots_) {
      if (uniform_(rng_) < settings_.drop_probability) continue;
      const auto& model = *r.description->model;
      tandem::robot_state_t msg{};
      msg.utime = settings_.start_utime + static_cast<int64_t>(std::llround(time() * 1e6));
      msg.robot_id = r.description->name;
      msg.num_joints = model.nv();
      for (int j = 0; j < model.nv(); ++j) {
        msg.joint_names.push_back(model.joint(j).name);
        msg.q.push_back(r.sim->q()[j] + settings_.position_noise * normal_(rng_));
        msg.qd.push_back(r.sim->qd()[j] + settings_.velocity_noise * normal_(rng_));
        msg.tau.push_back(r.sim->tau()[j]);
      }
      outbox_.push_back({time() + settings_.latency, std::move(msg)});
    }
  }
  publish_due();
  return ok;
}

}  // namespace tandem::sim
