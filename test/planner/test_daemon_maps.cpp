// Obstacle maps through the planner daemon on memq://: a good octomap_t becomes the map in
// force; corrupt or invalid ones (bytes that do not decode, a wrong resolution field, a tree
// beyond the size limits, a wrong frame, garbage tree data) are refused with a status naming the
// problem, and the map in force stays.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <fstream>
#include <lcm/lcm-cpp.hpp>

#include "expect_error.hpp"
#include "tandem/messaging/checked_subscriber.hpp"
#include "tandem/planner/daemon.hpp"
#include "test_problems.hpp"

namespace tandem::planner {
namespace {

// A 0.2 m cube of 0.05 m voxels with its lower corner at `lo`.
octomap::OcTree cube(const Eigen::Vector3d& lo) {
  octomap::OcTree tree(0.05);
  for (int x = 0; x < 4; ++x)
    for (int y = 0; y < 4; ++y)
      for (int z = 0; z < 4; ++z) {
        const Eigen::Vector3d c = lo + 0.05 * (Eigen::Vector3d(x, y, z).array() + 0.5).matrix();
        tree.updateNode(octomap::point3d(static_cast<float>(c.x()), static_cast<float>(c.y()),
                                         static_cast<float>(c.z())),
                        true);
      }
  tree.updateInnerOccupancy();
  return tree;
}

struct Daemon {
  description::RobotDescription robot = test::robot("robot_a");
  lcm::LCM lcm{"memq://"};
  ReplannerSettings settings = [] {
    ReplannerSettings s;
    s.maps.max_voxels = 10'000;
    return s;
  }();
  PlannerDaemon daemon{lcm, {&robot}, settings};
  std::vector<std::string> statuses;
  messaging::CheckedSubscriber<tandem::planner_status_t> status{
      lcm, PlannerChannels{}.status,
      [this](const tandem::planner_status_t& m, const std::string&) {
        if (!m.message.empty()) statuses.push_back(m.message);
      },
      [](const std::string& e, const std::string&) { ADD_FAILURE() << e; }};

  template <typename T>
  void send(const std::string& channel, const T& msg) {
    const std::vector<std::uint8_t> bytes = messaging::encode_to_vector(msg);
    send_bytes(channel, bytes);
  }
  void send_bytes(const std::string& channel, const std::vector<std::uint8_t>& bytes) {
    lcm.publish(channel, bytes.data(), static_cast<unsigned>(bytes.size()));
    daemon.spin_once(0);
    while (lcm.handleTimeout(0) > 0) {
    }
  }
};

TEST(DaemonMaps, BadMapsAreRefusedNamingTheProblemAndTheLastMapStays) {
  Daemon d;
  const std::string channel = PlannerChannels{}.octomap;
  // A map before any state waits for one: the self filter needs where the robots are.
  d.send(channel, octomap_message(cube({1.0, 1.0, 0.5}), true, 100));
  EXPECT_EQ(d.daemon.replanner().map(), nullptr);
  d.send(PlannerChannels{}.state, test::home_state(d.robot, 1'000'000));
  const auto good = d.daemon.replanner().map();
  ASSERT_NE(good, nullptr);
  EXPECT_EQ(good->size(), 64u);
  ASSERT_FALSE(d.statuses.empty());
  EXPECT_NE(d.statuses.back().find("map: octomap_t of utime 100, 64 occupied voxels"),
            std::string::npos)
      << d.statuses.back();

  auto refused = [&](const std::vector<std::uint8_t>& bytes, const std::string& fragment) {
    const size_t before = d.statuses.size();
    d.send_bytes(channel, bytes);
    ASSERT_EQ(d.statuses.size(), before + 1) << fragment;
    const std::string& s = d.statuses.back();
    EXPECT_NE(s.find("map refused"), std::string::npos) << s;
    EXPECT_NE(s.find(fragment), std::string::npos) << s;
    EXPECT_NE(s.find("the map in force stays (octomap_t of utime 100)"), std::string::npos) << s;
    EXPECT_EQ(d.daemon.replanner().map(), good) << fragment;
  };
  auto bytes_of = [](const tandem::octomap_t& m) { return messaging::encode_to_vector(m); };
  const tandem::octomap_t valid = octomap_message(cube({-1.0, 1.0, 0.5}), true, 200);

  std::vector<std::uint8_t> corrupt = bytes_of(valid);
  corrupt[0] ^= 0xff;
  refused(corrupt, "fingerprint");
  corrupt = bytes_of(valid);
  corrupt.resize(corrupt.size() / 2);
  refused(corrupt, "truncated");
  tandem::octomap_t m = valid;
  m.resolution = 0.1;
  refused(bytes_of(m), "octomap_t.resolution: 0.1 m disagrees with the tree's 0.05 m");
  m = valid;
  m.frame = "camera";
  refused(bytes_of(m), "octomap_t.frame: 'camera'");
  m = valid;
  for (size_t i = m.data.size() / 2; i < m.data.size(); ++i) m.data[i] = 0xff;
  refused(bytes_of(m), "octomap_t.data");
  // 32 x 32 x 16 voxels, pruned into a few large nodes: beyond the limit of 10000.
  octomap::OcTree huge(0.05);
  for (double x = 0.025; x < 1.6; x += 0.05)
    for (double y = 0.025; y < 1.6; y += 0.05)
      for (double z = 2.025; z < 2.8; z += 0.05)
        huge.updateNode(
            octomap::point3d(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)),
            true);
  huge.updateInnerOccupancy();
  huge.prune();
  refused(bytes_of(octomap_message(huge, true, 300)), "more than 10000 occupied voxels");

  // A good map replaces the old one; the same obstacles again change nothing and say nothing.
  d.send(channel, valid);
  const auto next = d.daemon.replanner().map();
  ASSERT_NE(next, good);
  EXPECT_EQ(next->source(), "octomap_t of utime 200");
  const size_t before = d.statuses.size();
  d.send(channel, octomap_message(cube({-1.0, 1.0, 0.5}), true, 300));
  EXPECT_EQ(d.daemon.replanner().maps(), 3);
  EXPECT_EQ(d.statuses.size(), before);
}

// The robot's own voxels are not obstacles: a map that sees the robot at its state is taken
// with the robot filtered out, and the robot's start stays valid for a goal.
TEST(DaemonMaps, TheRobotsOwnVoxelsAreFilteredAtTheirNewestState) {
  Daemon d;
  d.send(PlannerChannels{}.state, test::home_state(d.robot, 1'000'000));
  // A slab through the platform (at the origin, 0.44 m spheres) and a cube far from it.
  octomap::OcTree tree = cube({1.5, 1.5, 0.5});
  for (double x = -0.3; x < 0.3; x += 0.05)
    tree.updateNode(octomap::point3d(static_cast<float>(x + 0.025), 0.025f, 0.425f), true);
  tree.updateInnerOccupancy();
  d.send(PlannerChannels{}.octomap, octomap_message(tree, true, 100));
  ASSERT_NE(d.daemon.replanner().map(), nullptr) << d.statuses.back();
  EXPECT_EQ(d.daemon.replanner().map()->size(), 64u);
}

TEST(DaemonMaps, ThePlannerYamlSetsTheChannelAndTheMapOptions) {
  const PlannerConfig shipped =
      load_planner_config(std::string(TANDEM_SOURCE_DIR) + "/config/planner/cooperative.yaml");
  EXPECT_EQ(shipped.channels.octomap, "TANDEM_OCTOMAP");
  EXPECT_EQ(shipped.replan.maps.self_filter, 0.05);
  EXPECT_EQ(shipped.replan.maps.max_voxels, 1u << 20);
  EXPECT_EQ(shipped.replan.obstacle_tolerance, 0.002);
  const std::string file = ::testing::TempDir() + "planner_maps.yaml";
  auto write = [&](const std::string& text) {
    std::ofstream(file) << "robots: [" << TANDEM_SOURCE_DIR << "/config/robots/robot_a.yaml]\n"
                        << text;
  };
  write("lcm: {channels: {octomap: MAPS}}\nmaps: {floor: 0.1, max_voxels: 1000}\n");
  const PlannerConfig c = load_planner_config(file);
  EXPECT_EQ(c.channels.octomap, "MAPS");
  EXPECT_EQ(c.replan.maps.floor, 0.1);
  EXPECT_EQ(c.replan.maps.max_voxels, 1000u);
  write("maps: {resolution: 0.1}\n");
  testing::expect_error([&] { load_planner_config(file); }, {file, "resolution"});
  write("maps: {self_filter: -1}\n");
  testing::expect_error([&] { load_planner_config(file); }, {file, "self_filter"});
}

}  // namespace
}  // namespace tandem::planner
