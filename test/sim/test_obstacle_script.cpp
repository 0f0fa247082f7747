// The maps the simulated world publishes (what tandem-sim's --map, --moving-box and --map-rate
// send): decoded as the daemon decodes them, the box where its script puts it at each map's
// time, on the static map, at the rate asked for.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cmath>

#include "expect_error.hpp"
#include "tandem/messaging/checked_subscriber.hpp"
#include "tandem/planner/obstacle_map.hpp"
#include "tandem/sim/obstacle_script.hpp"

namespace tandem::sim {
namespace {

// Runs the script from 0 to `until` s in 1 ms steps; what arrives on its channel, decoded.
std::vector<tandem::octomap_t> run(const ObstacleScript& script, double until) {
  lcm::LCM lcm("memq://");
  std::vector<tandem::octomap_t> maps;
  messaging::CheckedSubscriber<tandem::octomap_t> sub(
      lcm, script.channel,
      [&](const tandem::octomap_t& m, const std::string&) { maps.push_back(m); },
      [](const std::string& e, const std::string&) { ADD_FAILURE() << e; });
  MapPublisher publisher(lcm, script, 1'000'000);
  for (int step = 0; step <= static_cast<int>(std::lround(until * 1e3)); ++step) {
    publisher.publish_due(1e-3 * step);
    while (lcm.handleTimeout(0) > 0) {
    }
  }
  EXPECT_EQ(publisher.published(), static_cast<int>(maps.size()));
  return maps;
}

TEST(ObstacleScript, AMovingBoxOnTheRoomAtItsRate) {
  ObstacleScript script;
  script.map = load_octree(std::string(TANDEM_SOURCE_DIR) + "/config/maps/room.bt");
  MovingBox box;
  box.center = {1.0, 0.0, 1.0};
  box.size = Eigen::Vector3d::Constant(0.2);
  box.velocity = {0.0, -0.5, 0.0};
  box.appear = 0.3;
  script.box = box;
  const auto maps = run(script, 1.0);
  // Every 0.2 s from the start, and one more when the box appears.
  ASSERT_EQ(maps.size(), 7u);
  const std::vector<double> times = {0.0, 0.2, 0.3, 0.4, 0.6, 0.8, 1.0};
  const std::size_t room = planner::make_obstacle_map(*script.map)->size();
  for (size_t i = 0; i < maps.size(); ++i) {
    EXPECT_EQ(maps[i].utime, 1'000'000 + std::llround(times[i] * 1e6));
    EXPECT_EQ(maps[i].frame, "world");
    EXPECT_EQ(maps[i].binary, 1);
    const auto map = planner::obstacle_map_from_message(maps[i]);
    EXPECT_DOUBLE_EQ(map->resolution(), 0.05);
    const Eigen::Vector3d at = box.center + (times[i] - box.appear) * box.velocity;
    planner::ObstacleDistance d;
    map->distance(at, 1.0, d);
    if (times[i] < box.appear) {
      EXPECT_EQ(map->size(), room);
      EXPECT_GT(d.distance, 0.3) << "no box yet";
      continue;
    }
    EXPECT_EQ(map->size(), room + 64) << "a 0.2 m box of 0.05 m voxels";
    EXPECT_LT(d.distance, -0.05) << "the box's centre at t = " << times[i];
    // Its faces within half a voxel of where they belong.
    map->distance(at + Eigen::Vector3d(0.125, 0.0, 0.0), 1.0, d);
    EXPECT_NEAR(d.distance, 0.025, 0.0251);
  }
}

TEST(ObstacleScript, RateZeroSendsTheStartAndTheBoxOnly) {
  ObstacleScript script;
  MovingBox box;
  box.center = {0.5, 0.5, 0.5};
  box.size = {0.1, 0.3, 0.05};
  box.appear = 0.25;
  script.box = box;
  script.rate = 0.0;
  const auto maps = run(script, 1.0);
  ASSERT_EQ(maps.size(), 2u);
  EXPECT_EQ(planner::obstacle_map_from_message(maps[0])->size(), 0u);
  EXPECT_EQ(planner::obstacle_map_from_message(maps[1])->size(), 2u * 6u * 1u);
}

TEST(ObstacleScript, BadScriptsAndArgumentsAreRefused) {
  lcm::LCM lcm("memq://");
  ObstacleScript script;
  script.rate = -1.0;
  testing::expect_error([&] { MapPublisher(lcm, script, 0); },
                        {"the map rate is -1 Hz, expected [0, 100]"});
  std::vector<std::string> args = {"--moving-box", "1", "2", "3", "0.1", "0.1", "x"};
  size_t i = 0;
  testing::expect_error([&] { parse_moving_box(args, i, "--moving-box"); },
                        {"--moving-box", "'x'", "not a number"});
  args = {"--moving-box", "1", "2"};
  i = 0;
  testing::expect_error([&] { parse_moving_box(args, i, "--moving-box"); }, {"nine numbers"});
  testing::expect_error([] { load_octree("/nonexistent.bt"); }, {"/nonexistent.bt"});
}

TEST(ObstacleScript, AbsurdBoxesRatesAndResolutionsAreRefused) {
  lcm::LCM lcm("memq://");
  const auto with_box = [](Eigen::Vector3d size) {
    ObstacleScript script;
    MovingBox box;
    box.size = size;
    script.box = box;
    return script;
  };
  testing::expect_error(
      [&] {
        MapPublisher(lcm, with_box({1e9, 1.0, 1.0}), 0);
      },
      {"the moving box of 1e+09 x 1 x 1 m spans up to", "more than the 2097152"});
  testing::expect_error(
      [&] {
        MapPublisher(lcm, with_box({-1.0, 1.0, 1.0}), 0);
      },
      {"a finite size >= 0"});
  testing::expect_error(
      [&] {
        MapPublisher(lcm, with_box({NAN, 1.0, 1.0}), 0);
      },
      {"a finite size >= 0"});
  testing::expect_error(
      [&] {
        MapPublisher(lcm, with_box({INFINITY, 1.0, 1.0}), 0);
      },
      {"a finite size >= 0"});
  // The limit is in voxels: 6.4 m at 5 cm is 129^3 > 2^21, 6.3 m is 127^3 within.
  testing::expect_error([&] { MapPublisher(lcm, with_box(Eigen::Vector3d::Constant(6.4)), 0); },
                        {"spans up to"});
  EXPECT_NO_THROW(MapPublisher(lcm, with_box(Eigen::Vector3d::Constant(6.3)), 0));
  ObstacleScript fine = with_box({0.1, 0.1, 0.1});
  fine.resolution = 1e-9;
  testing::expect_error([&] { MapPublisher(lcm, fine, 0); },
                        {"the resolution is 1e-09 m, expected [0.001, 10]"});
  fine.resolution = 0.05;
  fine.rate = 1e9;
  testing::expect_error([&] { MapPublisher(lcm, fine, 0); },
                        {"the map rate is 1e+09 Hz, expected [0, 100]"});
}

TEST(ObstacleScript, ABoxBeyondTheOctreesKeysCostsNothing) {
  // Far out, or moved out at a speed that overflows: no voxel, at once (the loop of x += res
  // never ended where res was below the spacing of the doubles).
  ObstacleScript script;
  MovingBox box;
  box.center = {1e20, 0.0, 0.0};
  box.size = {1.0, 1.0, 1.0};
  script.box = box;
  EXPECT_EQ(script.tree(0.0).size(), 0u);
  script.box->center = {0.0, 0.0, 0.0};
  script.box->velocity = {1e308, 0.0, 0.0};
  EXPECT_EQ(script.tree(10.0).size(), 0u);
  EXPECT_GT(script.tree(0.0).size(), 0u);
  // Half in the octree's range (+-1638.4 m at 5 cm): the half within is there.
  script.box->velocity.setZero();
  script.box->center = {1638.4, 0.0, 1.0};
  script.box->size = {0.2, 0.1, 0.1};
  EXPECT_EQ(planner::make_obstacle_map(script.tree(0.0))->size(), 2u * 2u * 2u);
}

}  // namespace
}  // namespace tandem::sim
