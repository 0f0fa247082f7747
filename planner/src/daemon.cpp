#include "tandem/planner/daemon.hpp"

#include <malloc.h>
#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <sstream>
#include <thread>

#include "tandem/description/yaml.hpp"
#include "tandem/dynamics/error.hpp"
#include "tandem/messaging/auth.hpp"
#include "tandem/messaging/checked.hpp"
#include "tandem/messaging/quote.hpp"
#include "tandem/planner/scenario.hpp"

namespace tandem::planner {

using description::YamlField;

namespace {

int64_t wall_micros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

int64_t steady_micros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// The fingerprint an LCM message starts with (0 when it is shorter).
std::uint64_t fingerprint(const void* data, std::uint32_t size) {
  if (size < 8) return 0;
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | static_cast<const std::uint8_t*>(data)[i];
  return v;
}

// A stderr line of bounded length.
void log_line(const std::string& what) {
  constexpr std::size_t kMax = 4096;
  std::fprintf(stderr, "tandem-planner: %s%s\n", what.substr(0, kMax).c_str(),
               what.size() > kMax ? "..." : "");
}

}  // namespace

std::vector<std::uint8_t> load_auth_key(const std::string& file) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) throw Error(file + ": cannot read the key file");
  if (!S_ISREG(st.st_mode)) throw Error(file + ": the key file is not a regular file");
  if (st.st_size > 4096) throw Error(file + ": the key file is larger than 4 KiB");
  if ((st.st_mode & 077) != 0)
    throw Error(file + ": the key file may be read by others than its owner (chmod 600 it)");
  std::ifstream in(file, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in && !in.eof()) throw Error(file + ": cannot read the key file");
  std::vector<std::uint8_t> key;
  const std::string error = messaging::parse_key(text, key);
  if (!error.empty()) throw Error(file + ": " + error);
  return key;
}

PlannerConfig load_planner_config(const std::string& file) {
  const YamlField root = YamlField::load_file(file);
  root.allow_keys({"lcm", "robots", "replan", "ocp", "maps", "limits", "auth"});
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
    rp->allow_keys({"period",
                    "deadline_fraction",
                    "cold_time_limit",
                    "min_horizon",
                    "state_timeout",
                    "position_band",
                    "velocity_band",
                    "position_slack",
                    "velocity_slack",
                    "goal_position_tolerance",
                    "goal_orientation_tolerance",
                    "settle_time",
                    "status_period",
                    "obstacle_tolerance",
                    "map_replan_budget",
                    "map_replan_attempts",
                    "future_tolerance",
                    "clock_jump_states",
                    "effort_slack",
                    "refusals_per_second"});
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
          {"settle_time", &s.settle_time, 0.0, 600.0},
          {"status_period", &s.status_period, 1e-3, 600.0},
          {"obstacle_tolerance", &s.obstacle_tolerance, 0.0, 1.0},
          {"map_replan_budget", &s.map_replan_budget, 0.1, 100.0},
          {"future_tolerance", &s.future_tolerance, 1e-3, 60.0},
          {"effort_slack", &s.effort_slack, 0.0, 100.0}})
      if (const auto v = rp->optional(key)) *value = v->as_double(lo, hi);
    for (auto [key, value, lo, hi] :
         {std::tuple{"map_replan_attempts", &s.map_replan_attempts, 1, 100},
          {"clock_jump_states", &s.clock_jump_states, 1, 1000},
          {"refusals_per_second", &s.refusals_per_second, 1, 10000}})
      if (const auto v = rp->optional(key)) *value = v->as_int(lo, hi);
  }
  if (const auto limits = root.optional("limits")) {
    limits->allow_keys({"max_message_bytes", "max_string_bytes", "max_waypoints", "max_poses",
                        "max_grasps", "max_holders", "max_queued_bytes"});
    InputLimits& l = c.replan.limits;
    for (auto [key, value, lo, hi] :
         {std::tuple{"max_message_bytes", &l.max_message_bytes, 1024, messaging::kMaxMessageBytes},
          {"max_string_bytes", &l.max_string_bytes, 16, 1 << 20},
          {"max_waypoints", &l.max_waypoints, 1, 10000},
          {"max_poses", &l.max_poses, 1, 1000},
          {"max_grasps", &l.max_grasps, 0, 100},
          {"max_holders", &l.max_holders, 2, 100}})
      if (const auto v = limits->optional(key)) *value = v->as_int(lo, hi);
    if (const auto v = limits->optional("max_queued_bytes"))
      l.max_queued_bytes = static_cast<std::size_t>(v->as_int(1 << 20, INT32_MAX));
  }
  if (const auto auth = root.optional("auth")) {
    auth->allow_keys({"key_file", "window"});
    const YamlField key = (*auth)["key_file"];
    const std::filesystem::path p(key.as_string());
    try {
      c.auth.key = load_auth_key(
          p.is_absolute() ? p.string() : (std::filesystem::path(file).parent_path() / p).string());
    } catch (const Error& e) {
      key.fail(e.what());
    }
    if (const auto v = auth->optional("window")) c.auth.window = v->as_double(0.1, 3600.0);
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
                             const ReplannerSettings& settings, const PlannerChannels& channels,
                             AuthSettings auth)
    : lcm_(lcm),
      channels_(channels),
      replanner_(std::move(robots), settings, *this),
      states_(
          lcm, channels.state,
          [this](const tandem::robot_state_t& msg, const std::string&) {
            // Stamped as it arrives: in run() it waits in the queue while a solve runs.
            const std::optional<int64_t> received =
                clock_ ? std::optional<int64_t>(clock_()) : std::nullopt;
            if (receiving_)
              last_receipt_ = std::chrono::steady_clock::now().time_since_epoch().count();
            deliver(
                [this, msg, received] {
                  if (received)
                    replanner_.on_state(msg, *received);
                  else
                    replanner_.on_state(msg);
                  state_handled_ = true;
                },
                static_cast<std::size_t>(msg.getEncodedSize()), true);
          },
          [this](const std::string& error, const std::string& channel) {
            deliver([this, error, channel] { replanner_.on_bad_message(channel, error); },
                    error.size());
          },
          {settings.limits.max_message_bytes,
           static_cast<std::size_t>(settings.limits.max_string_bytes)}),
      limits_{settings.limits.max_message_bytes,
              static_cast<std::size_t>(settings.limits.max_string_bytes)},
      maps_(
          lcm, channels.octomap,
          [this](const tandem::octomap_t& msg, const std::string&) {
            deliver(
                [this, msg] {
                  replanner_.on_map(msg);
                  map_handled_ = true;
                },
                msg.data.size());
          },
          [this](const std::string& error, const std::string& channel) {
            deliver(
                [this, error, channel] {
                  replanner_.on_bad_map("bad message on " + channel + ": " + error);
                },
                error.size());
          },
          limits_),
      auth_(std::move(auth)),
      last_signed_(wall_micros()),
      next_heartbeat_(std::chrono::steady_clock::now()),
      last_state_(next_heartbeat_) {
  // A plain function with a context, as CheckedSubscriber does: the goal channel carries goal_t
  // or, signed, signed_goal_t.
  goals_ = lcm_.subscribeFunction(channels.goal, &PlannerDaemon::receive_goal, this);
}

PlannerDaemon::~PlannerDaemon() {
  lcm_.unsubscribe(goals_);
}

void PlannerDaemon::set_clock(Replanner::Clock clock) {
  clock_ = clock;
  replanner_.set_clock(std::move(clock));
}

void PlannerDaemon::guarded(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    error(e.what());
  } catch (...) {
    error("an exception of unknown type");
  }
}

void PlannerDaemon::error(const std::string& what) {
  log_line("caught: " + what);
  try {
    replanner_.on_error(what);
  } catch (const std::exception& e) {
    log_line(std::string("and reporting it threw: ") + e.what());
  } catch (...) {
    log_line("and reporting it threw");
  }
}

void PlannerDaemon::deliver(std::function<void()> handle, std::size_t bytes, bool state) {
  if (!receiving_) {
    guarded(handle);
    return;
  }
  const std::lock_guard<std::mutex> lock(inbox_mutex_);
  if (inbox_.bytes + bytes > replanner_.settings().limits.max_queued_bytes) {
    ++inbox_.dropped;
  } else {
    inbox_.events.push_back(std::move(handle));
    inbox_.bytes += bytes;
    inbox_.states |= state;
  }
  inbox_ready_.notify_one();
}

void PlannerDaemon::receive_goal(const lcm::ReceiveBuffer* rbuf, const std::string& channel,
                                 PlannerDaemon* self) {
  // Nothing may be thrown through LCM's C code.
  try {
    self->on_goal_bytes(rbuf->data, rbuf->data_size, channel);
  } catch (const std::exception& e) {
    log_line(std::string("caught receiving a goal: ") + e.what());
  } catch (...) {
    log_line("caught receiving a goal: an exception of unknown type");
  }
}

void PlannerDaemon::refuse_goal(const std::string& message, std::optional<int64_t> goal_id) {
  deliver([this, message, goal_id] { replanner_.on_refused("goal signature", message, goal_id); },
          message.size());
}

void PlannerDaemon::on_goal_bytes(const void* data, std::uint32_t size,
                                  const std::string& channel) {
  const int length =
      static_cast<int>(std::min<std::uint32_t>(size, static_cast<std::uint32_t>(INT32_MAX)));
  auto bad = [&](const std::string& error) {
    deliver([this, error, channel] { replanner_.on_bad_message(channel, error); }, error.size());
  };
  tandem::goal_t goal{};
  if (fingerprint(data, size) == static_cast<std::uint64_t>(tandem::signed_goal_t::getHash())) {
    tandem::signed_goal_t signed_goal{};
    if (const std::string e =
            messaging::decode_checked(data, length, signed_goal, limits_.max_bytes);
        !e.empty())
      return bad(e);
    if (auth_.key.empty())
      return refuse_goal("a signed goal, but this planner has no key (auth.key_file): refused",
                         std::nullopt);
    if (const std::string e = messaging::open_signed_goal(signed_goal, auth_.key, limits_, goal);
        !e.empty())
      return refuse_goal("goal refused: " + e, std::nullopt);
    // Against replays: later than the last one taken, and near the planner's wall clock.
    const int64_t now = wall_micros();
    const std::string who = "goal " + std::to_string(goal.goal_id) + " refused: signed at utime " +
                            std::to_string(signed_goal.utime);
    const double off = 1e-6 * (static_cast<double>(signed_goal.utime) - static_cast<double>(now));
    if (std::abs(off) > auth_.window)
      return refuse_goal(
          who + ", " + std::to_string(off) + " s from the planner's clock (more than auth.window)",
          goal.goal_id);
    if (signed_goal.utime <= last_signed_)
      return refuse_goal(who + ", not after the last signed goal taken or the planner's start (" +
                             std::to_string(last_signed_) + "): a replay?",
                         goal.goal_id);
    last_signed_ = signed_goal.utime;
  } else {
    std::string e = messaging::decode_checked(data, length, goal, limits_.max_bytes);
    if (e.empty()) e = messaging::check_string_lengths(goal, limits_.max_string_bytes);
    if (!e.empty()) return bad(e);
    if (!auth_.key.empty())
      return refuse_goal("goal " + std::to_string(goal.goal_id) +
                             " refused: not signed (this planner takes goals and cancels only "
                             "as signed_goal_t under its key, auth.key_file)",
                         goal.goal_id);
  }
  deliver(
      [this, goal] {
        replanner_.on_goal(goal);
        goal_handled_ = true;
      },
      static_cast<std::size_t>(goal.getEncodedSize()));
}

template <typename T>
void PlannerDaemon::send(const std::string& channel, const T& msg) {
  // A message that cannot be encoded is a bug of ours, not a reason to stop: logged.
  std::vector<std::uint8_t> bytes;
  try {
    bytes = messaging::encode_to_vector(msg);
  } catch (const std::exception& e) {
    log_line("cannot send on " + channel + ": " + e.what());
    return;
  }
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
  hb.utime = wall_micros();
  hb.process = "tandem-planner";
  hb.seq = ++heartbeat_seq_;
  send(channels_.heartbeat, hb);
}

void PlannerDaemon::spin_once(int timeout_ms) {
  state_handled_ = map_handled_ = goal_handled_ = false;
  busy_ = {};
  // At most this many messages a call, so that a flood cannot keep it from planning.
  constexpr int kMaxMessages = 10000;
  int handled = 0;
  try {
    if (lcm_.handleTimeout(timeout_ms) > 0)
      while (++handled < kMaxMessages && lcm_.handleTimeout(0) > 0) {
      }
  } catch (const std::exception& e) {
    log_line(std::string("caught receiving: ") + e.what());
  }
  // Once, on the newest states of all that queued up: behind a long solve hundreds of states
  // wait, and updating on each solved goals and re-solves from old ones, into plans that had
  // begun by the time they were published.
  if (state_handled_ || map_handled_ || goal_handled_) {
    const auto start = std::chrono::steady_clock::now();
    guarded([this] { replanner_.update(); });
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
    guarded([&] { replanner_.on_silence(silence); });
    silence_reported_ = true;
  }
  if (state_handled_) silence_reported_ = false;
  if (heartbeat_thread_ || now < next_heartbeat_) return;
  next_heartbeat_ = now + std::chrono::seconds(1);
  heartbeat();
}

void PlannerDaemon::run(const std::atomic<bool>& stop) {
  if (!clock_) set_clock(steady_micros);
  replanner_.set_stop(&stop);
  replanner_.set_map_worker(true);
  heartbeat_thread_ = true;
  receiving_ = true;
  last_receipt_ = std::chrono::steady_clock::now().time_since_epoch().count();
  // Publishes (from here and the heartbeat thread) are serialised by send().
  std::thread beat([&] {
    auto next = std::chrono::steady_clock::now();
    while (!stop.load()) {
      if (std::chrono::steady_clock::now() >= next) {
        try {
          heartbeat();
        } catch (const std::exception& e) {
          log_line(std::string("caught in the heartbeat: ") + e.what());
        }
        next += std::chrono::seconds(1);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  std::thread receive([&] {
    while (!stop.load()) {
      try {
        lcm_.handleTimeout(50);
      } catch (const std::exception& e) {
        log_line(std::string("caught receiving: ") + e.what());
      }
    }
  });
  while (!stop.load()) {
    Inbox in;
    {
      std::unique_lock<std::mutex> lock(inbox_mutex_);
      inbox_ready_.wait_for(lock, std::chrono::milliseconds(50), [&] { return !inbox_.empty(); });
      std::swap(in, inbox_);
    }
    // Every message in order (a goal is solved from the states that came before it), then once
    // from the newest states.
    for (const auto& event : in.events) guarded(event);
    if (in.dropped > 0)
      guarded([&] {
        replanner_.on_refused("queue", std::to_string(in.dropped) +
                                           " messages dropped: the queue for the planning "
                                           "thread was full (limits.max_queued_bytes)");
      });
    if (!in.empty()) guarded([this] { replanner_.update(); });
    const std::chrono::steady_clock::time_point last{
        std::chrono::steady_clock::duration(last_receipt_.load())};
    const double silence =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - last).count();
    if (in.states) silence_reported_ = false;
    if (!silence_reported_ && silence > replanner_.settings().state_timeout) {
      guarded([&] { replanner_.on_silence(silence); });
      silence_reported_ = true;
    }
  }
  receive.join();
  beat.join();
  receiving_ = false;
  heartbeat_thread_ = false;
}

}  // namespace tandem::planner
