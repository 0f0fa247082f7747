#include "tandem/planner/daemon.hpp"

#include <malloc.h>

#include <filesystem>
#include <mutex>
#include <thread>

#include "tandem/description/yaml.hpp"
#include "tandem/dynamics/error.hpp"
#include "tandem/messaging/checked.hpp"
#include "tandem/planner/scenario.hpp"

namespace tandem::planner {

using description::YamlField;

PlannerConfig load_planner_config(const std::string& file) {
  const YamlField root = YamlField::load_file(file);
  root.allow_keys({"lcm", "robots", "replan", "ocp", "maps"});
  PlannerConfig c;
  c.file = file;
  if (const auto lcm = root.optional("lcm")) {
    lcm->allow_keys({"url", "channels"});
    if (const auto url = lcm->optional("url")) c.lcm_url = url->as_string();
    if (const auto ch = lcm->optional("channels")) {
      ch->allow_keys({"state", "goal", "trajectory", "status", "heartbeat", "octomap"});
      for (auto [key, value] : {std::pair{"state", &c.channels.state},
                                {"goal", &c.channels.goal},
                                {"trajectory", &c.channels.trajectory},
                                {"status", &c.channels.status},
                                {"heartbeat", &c.channels.heartbeat},
                                {"octomap", &c.channels.octomap}})
        if (const auto v = ch->optional(key)) *value = v->as_string();
    }
  }
  const YamlField robots = root["robots"];
  if (robots.size() == 0) robots.fail("at least one robot is needed");
  for (size_t i = 0; i < robots.size(); ++i) {
    const YamlField r = robots.at(i);
    const std::filesystem::path p(r.as_string());
    const std::string path =
        p.is_absolute() ? p.string() : (std::filesystem::path(file).parent_path() / p).string();
    try {
      c.robots.push_back(std::make_unique<description::RobotDescription>(
          description::load_robot_description(path)));
    } catch (const Error& e) {
      r.fail(e.what());
    }
  }
  if (const auto rp = root.optional("replan")) {
    rp->allow_keys({"period", "deadline_fraction", "cold_time_limit", "min_horizon",
                    "state_timeout", "position_band", "velocity_band", "position_slack",
                    "velocity_slack", "goal_position_tolerance", "goal_orientation_tolerance",
                    "goal_velocity_tolerance", "settle_time", "status_period", "obstacle_tolerance",
                    "map_replan_budget", "map_replan_attempts"});
    ReplannerSettings& s = c.replan;
    for (auto [key, value, lo, hi] :
         {std::tuple{"period", &s.period, 1e-3, 10.0},
          {"deadline_fraction", &s.deadline_fraction, 0.01, 10.0},
          {"cold_time_limit", &s.cold_time_limit, 1e-3, 600.0},
          {"min_horizon", &s.min_horizon, 0.0, 10.0},
          {"state_timeout", &s.state_timeout, 1e-3, 60.0},
          {"position_band", &s.position_band, 0.0, 1.0},
          {"velocity_band", &s.velocity_band, 0.0, 10.0},
          {"position_slack", &s.position_slack, 0.0, 1.0},
          {"velocity_slack", &s.velocity_slack, 0.0, 1.0},
          {"goal_position_tolerance", &s.goal_position_tolerance, 1e-9, 1.0},
          {"goal_orientation_tolerance", &s.goal_orientation_tolerance, 1e-9, 3.2},
          {"goal_velocity_tolerance", &s.goal_velocity_tolerance, 1e-9, 10.0},
          {"settle_time", &s.settle_time, 0.0, 600.0},
          {"status_period", &s.status_period, 1e-3, 600.0},
          {"obstacle_tolerance", &s.obstacle_tolerance, 0.0, 1.0},
          {"map_replan_budget", &s.map_replan_budget, 0.1, 100.0}})
      if (const auto v = rp->optional(key)) *value = v->as_double(lo, hi);
    if (const auto v = rp->optional("map_replan_attempts"))
      s.map_replan_attempts = v->as_int(1, 100);
  }
  if (const auto maps = root.optional("maps")) {
    maps->allow_keys({"floor", "self_filter", "max_voxels", "max_buckets"});
    ObstacleMapOptions& m = c.replan.maps;
    if (const auto v = maps->optional("floor")) m.floor = v->as_double(-1e3, 1e3);
    if (const auto v = maps->optional("self_filter")) m.self_filter = v->as_double(0.0, 1.0);
    if (const auto v = maps->optional("max_voxels"))
      m.max_voxels = static_cast<std::size_t>(v->as_int(1, 2'000'000'000));
    if (const auto v = maps->optional("max_buckets"))
      m.max_buckets = static_cast<std::size_t>(v->as_int(1, 2'000'000'000));
  }
  if (const auto ocp = root.optional("ocp")) load_ocp_settings(*ocp, c.replan.ocp);
  return c;
}

PlannerDaemon::PlannerDaemon(lcm::LCM& lcm,
                             std::vector<const description::RobotDescription*> robots,
                             const ReplannerSettings& settings, const PlannerChannels& channels)
    : lcm_(lcm),
      channels_(channels),
      replanner_(std::move(robots), settings, *this),
      states_(
          lcm, channels.state,
          [this](const tandem::robot_state_t& msg, const std::string&) {
            if (receiving_) {
              last_receipt_ = std::chrono::steady_clock::now().time_since_epoch().count();
              // Only the newest good state of a robot is kept; the others go in order, for
              // their statuses (a bad state, or one older than the one kept: stale).
              const bool bad = !replanner_.state_error(msg).empty();
              const std::lock_guard<std::mutex> lock(inbox_mutex_);
              const auto kept = inbox_.states.find(msg.robot_id);
              if (bad || (kept != inbox_.states.end() && msg.utime < kept->second.utime))
                inbox_.events.push_back([this, msg] { replanner_.on_state(msg); });
              else
                inbox_.states[msg.robot_id] = msg;
              inbox_ready_.notify_one();
              return;
            }
            replanner_.on_state(msg);
            state_handled_ = true;
            silence_reported_ = false;
          },
          [this](const std::string& error, const std::string& channel) {
            deliver([this, error, channel] { replanner_.on_bad_message(channel, error); });
          }),
      goals_(
          lcm, channels.goal,
          [this](const tandem::goal_t& msg, const std::string&) {
            deliver([this, msg] {
              replanner_.on_goal(msg);
              goal_handled_ = true;
            });
          },
          [this](const std::string& error, const std::string& channel) {
            deliver([this, error, channel] { replanner_.on_bad_message(channel, error); });
          }),
      maps_(
          lcm, channels.octomap,
          [this](const tandem::octomap_t& msg, const std::string&) {
            deliver([this, msg] {
              replanner_.on_map(msg);
              map_handled_ = true;
            });
          },
          [this](const std::string& error, const std::string& channel) {
            deliver([this, error, channel] {
              replanner_.on_bad_map("bad message on " + channel + ": " + error);
            });
          }),
      next_heartbeat_(std::chrono::steady_clock::now()),
      last_state_(next_heartbeat_) {}

void PlannerDaemon::deliver(std::function<void()> handle) {
  if (!receiving_) {
    handle();
    return;
  }
  const std::lock_guard<std::mutex> lock(inbox_mutex_);
  inbox_.events.push_back(std::move(handle));
  inbox_ready_.notify_one();
}

template <typename T>
void PlannerDaemon::send(const std::string& channel, const T& msg) {
  const std::vector<std::uint8_t> bytes = messaging::encode_to_vector(msg);
  // Not every LCM provider serialises concurrent publishes (lcm-proj/lcm#614).
  const std::lock_guard<std::mutex> lock(publish_mutex_);
  lcm_.publish(channel, bytes.data(), static_cast<unsigned>(bytes.size()));
}

void PlannerDaemon::publish(const tandem::trajectory_t& plan) {
  send(channels_.trajectory, plan);
}

void PlannerDaemon::publish(const tandem::planner_status_t& status) {
  last_status_ = status;
  send(channels_.status, status);
}

void PlannerDaemon::heartbeat() {
  // The solves allocate and free arrays of other sizes every cycle (MUMPS's, the NLP's): glibc
  // keeps what is freed, and the footprint crept up goal after goal (robot A and B: 56 -> 135 MB
  // in 18 goals). Handing the free pages back once a second keeps it flat.
  malloc_trim(0);
  tandem::heartbeat_t hb{};
  hb.utime = std::chrono::duration_cast<std::chrono::microseconds>(
                 std::chrono::system_clock::now().time_since_epoch())
                 .count();
  hb.process = "tandem-planner";
  hb.seq = ++heartbeat_seq_;
  send(channels_.heartbeat, hb);
}

void PlannerDaemon::spin_once(int timeout_ms) {
  state_handled_ = map_handled_ = goal_handled_ = false;
  busy_ = {};
  if (lcm_.handleTimeout(timeout_ms) > 0)
    while (lcm_.handleTimeout(0) > 0) {
    }
  // Once, on the newest states of all that queued up: behind a long solve hundreds of states
  // wait, and updating on each solved goals and re-solves from old ones, into plans that had
  // begun by the time they were published.
  if (state_handled_ || map_handled_ || goal_handled_) {
    const auto start = std::chrono::steady_clock::now();
    replanner_.update();
    busy_ += std::chrono::steady_clock::now() - start;
  }
  const auto now = std::chrono::steady_clock::now();
  // The robots are silent while this waits for states, not while it solves a goal.
  if (state_handled_)
    last_state_ = now;
  else
    last_state_ += busy_;
  const double silence = std::chrono::duration<double>(now - last_state_).count();
  if (!silence_reported_ && silence > replanner_.settings().state_timeout) {
    replanner_.on_silence(silence);
    silence_reported_ = true;
  }
  if (heartbeat_thread_ || now < next_heartbeat_) return;
  next_heartbeat_ = now + std::chrono::seconds(1);
  heartbeat();
}

void PlannerDaemon::run(const std::atomic<bool>& stop) {
  heartbeat_thread_ = true;
  receiving_ = true;
  last_receipt_ = std::chrono::steady_clock::now().time_since_epoch().count();
  // Publishes (from here and the heartbeat thread) are serialised by send().
  std::thread beat([&] {
    auto next = std::chrono::steady_clock::now();
    while (!stop.load()) {
      if (std::chrono::steady_clock::now() >= next) {
        heartbeat();
        next += std::chrono::seconds(1);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  std::thread receive([&] {
    while (!stop.load()) lcm_.handleTimeout(50);
  });
  while (!stop.load()) {
    Inbox in;
    {
      std::unique_lock<std::mutex> lock(inbox_mutex_);
      inbox_ready_.wait_for(lock, std::chrono::milliseconds(50), [&] { return !inbox_.empty(); });
      std::swap(in, inbox_);
    }
    // The newest states first: a goal is solved from them.
    for (const auto& [id, state] : in.states) replanner_.on_state(state);
    for (const auto& event : in.events) event();
    if (!in.empty()) replanner_.update();
    const std::chrono::steady_clock::time_point last{
        std::chrono::steady_clock::duration(last_receipt_.load())};
    const double silence =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - last).count();
    if (!in.states.empty()) silence_reported_ = false;
    if (!silence_reported_ && silence > replanner_.settings().state_timeout) {
      replanner_.on_silence(silence);
      silence_reported_ = true;
    }
  }
  receive.join();
  beat.join();
  receiving_ = false;
  heartbeat_thread_ = false;
}

}  // namespace tandem::planner
