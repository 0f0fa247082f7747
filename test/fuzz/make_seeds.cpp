// Writes the harnesses' seed corpus from what the repository holds (run at build time):
//   lcm/      every message of test/logs/*.lcm (the type by its fingerprint, by its channel for
//             the bytes that are no message), the nested types taken out of the goals and plans,
//             each goal signed (signed_goal_t) and octomap_t messages of the maps below; each
//             prefixed by its type's byte
//   octomap/  config/maps/*.bt, the same trees in .ot (full) format, small trees of both formats
//   urdf/, robot_yaml/, scenario_yaml/, planner_yaml/   the shipped files of config/ and test/data
// Usage: make_seeds SOURCE_DIR OUT_DIR
#include <octomap/OcTree.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "tandem/messaging/auth.hpp"
#include "tandem/messaging/checked.hpp"
#include "tandem/planner/daemon.hpp"
#include "tandem/planner/obstacle_map.hpp"

namespace fs = std::filesystem;
using Types = tandem::messaging::AllMessages<std::tuple>;
using Bytes = std::vector<std::uint8_t>;

namespace {

template <class T, std::size_t I = 0>
constexpr std::uint8_t type_byte() {
  if constexpr (std::is_same_v<std::tuple_element_t<I, Types>, T>)
    return static_cast<std::uint8_t>(I);
  else
    return type_byte<T, I + 1>();
}

class Corpus {
 public:
  explicit Corpus(fs::path dir) : dir_(std::move(dir)) { fs::create_directories(dir_); }
  // Numbered: the parts of one message (its robots, waypoints, poses) share a name.
  void add(const std::string& name, const Bytes& bytes) {
    if (!seen_.insert(bytes).second) return;
    const fs::path file = dir_ / (std::to_string(seen_.size()) + "-" + name);
    std::ofstream out(file, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    if (!out) throw std::runtime_error("cannot write " + file.string());
  }
  template <class T>
  void add_message(const std::string& name, const T& msg) {
    Bytes bytes = tandem::messaging::encode_to_vector(msg);
    bytes.insert(bytes.begin(), type_byte<T>());
    add(name, bytes);
  }
  std::size_t size() const { return seen_.size(); }

 private:
  fs::path dir_;
  std::set<Bytes> seen_;
};

Bytes read(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  return Bytes{std::istreambuf_iterator<char>(in), {}};
}

// The type whose fingerprint the payload starts with, or -1.
template <std::size_t... I>
int fingerprint_type(const std::uint8_t* data, int size, std::index_sequence<I...>) {
  if (size < 8) return -1;
  std::uint64_t hash = 0;
  for (int i = 0; i < 8; ++i) hash = (hash << 8) | data[i];
  int type = -1;
  ((hash == static_cast<std::uint64_t>(std::tuple_element_t<I, Types>::getHash())
        ? void(type = static_cast<int>(I))
        : void()),
   ...);
  return type;
}

// The nested types, as messages of their own.
void add_parts(Corpus& lcm, const std::string& name, const Bytes& payload, int type) {
  if (type == type_byte<tandem::goal_t>()) {
    tandem::goal_t goal;
    if (!tandem::messaging::decode_checked(payload.data(), static_cast<int>(payload.size()), goal)
             .empty())
      return;
    for (const auto& robot : goal.robots) {
      lcm.add_message(name + "-robot_goal", robot);
      for (const auto& waypoint : robot.waypoints) {
        lcm.add_message(name + "-waypoint", waypoint);
        for (const auto& pose : waypoint.poses) lcm.add_message(name + "-pose", pose);
      }
    }
    for (const auto& grasp : goal.grasps) lcm.add_message(name + "-grasp", grasp);
    const std::vector<std::uint8_t> key(32, 0x5a);
    lcm.add_message(name + "-signed", tandem::messaging::sign_goal(goal, 1, key));
  } else if (type == type_byte<tandem::trajectory_t>()) {
    tandem::trajectory_t plan;
    if (tandem::messaging::decode_checked(payload.data(), static_cast<int>(payload.size()), plan)
            .empty())
      for (const auto& robot : plan.robots) lcm.add_message(name + "-robot_trajectory", robot);
  }
}

void add_log(Corpus& lcm, const fs::path& log) {
  const tandem::planner::PlannerChannels channels;
  const std::map<std::string, int> by_channel = {
      {channels.state, type_byte<tandem::robot_state_t>()},
      {channels.goal, type_byte<tandem::goal_t>()},
      {channels.trajectory, type_byte<tandem::trajectory_t>()},
      {channels.status, type_byte<tandem::planner_status_t>()},
      {channels.heartbeat, type_byte<tandem::heartbeat_t>()},
      {channels.octomap, type_byte<tandem::octomap_t>()}};
  lcm::LogFile file(log.string(), "r");
  if (!file.good()) throw std::runtime_error("cannot read " + log.string());
  int n = 0;
  while (const lcm::LogEvent* e = file.readNextEvent()) {
    const auto* data = static_cast<const std::uint8_t*>(e->data);
    int type =
        fingerprint_type(data, e->datalen, std::make_index_sequence<std::tuple_size_v<Types>>{});
    if (type < 0) {
      const auto it = by_channel.find(e->channel);
      if (it == by_channel.end()) continue;
      type = it->second;
    }
    const Bytes payload(data, data + e->datalen);
    const std::string name = log.stem().string() + "-" + std::to_string(n++);
    Bytes seed = payload;
    seed.insert(seed.begin(), static_cast<std::uint8_t>(type));
    lcm.add(name, seed);
    add_parts(lcm, name, payload, type);
  }
}

// A few voxels, a free one, and a block of 4^3 that prunes into one inner node.
octomap::OcTree small_tree() {
  octomap::OcTree tree(0.1);
  for (int x = 0; x < 4; ++x)
    for (int y = 0; y < 4; ++y)
      for (int z = 0; z < 4; ++z)
        tree.updateNode(octomap::point3d(0.05f + 0.1f * x, 0.05f + 0.1f * y, 0.55f + 0.1f * z),
                        true);
  tree.updateNode(octomap::point3d(1.05f, -0.45f, 1.25f), true);
  tree.updateNode(octomap::point3d(-0.35f, 0.25f, 0.05f), false);
  tree.prune();
  return tree;
}

void add_trees(Corpus& octomap, Corpus& lcm, const fs::path& maps) {
  std::vector<std::pair<std::string, std::unique_ptr<octomap::OcTree>>> trees;
  for (const auto& entry : fs::directory_iterator(maps))
    if (entry.path().extension() == ".bt") {
      auto tree = std::make_unique<octomap::OcTree>(0.1);
      if (!tree->readBinary(entry.path().string()))
        throw std::runtime_error("cannot read " + entry.path().string());
      trees.emplace_back(entry.path().stem().string(), std::move(tree));
      const Bytes bytes = read(entry.path());
      octomap.add(entry.path().filename().string(), bytes);
    }
  trees.emplace_back("small", std::make_unique<octomap::OcTree>(small_tree()));
  trees.emplace_back("empty", std::make_unique<octomap::OcTree>(0.05));
  for (const auto& [name, tree] : trees)
    for (const bool binary : {true, false}) {
      const tandem::octomap_t msg = tandem::planner::octomap_message(*tree, binary, 1);
      octomap.add(name + (binary ? ".bt" : ".ot"), msg.data);
      lcm.add_message("octomap-" + name + (binary ? "-binary" : "-full"), msg);
    }
}

void add_files(Corpus& corpus, const fs::path& dir, const std::string& extension) {
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().extension() == extension)
      corpus.add(entry.path().filename().string(), read(entry.path()));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: make_seeds SOURCE_DIR OUT_DIR\n");
    return 2;
  }
  try {
    const fs::path source = argv[1], out = argv[2];
    fs::remove_all(out);
    Corpus lcm(out / "lcm"), octomap(out / "octomap"), urdf(out / "urdf"),
        robot_yaml(out / "robot_yaml"), scenario_yaml(out / "scenario_yaml"),
        planner_yaml(out / "planner_yaml");
    for (const auto& entry : fs::directory_iterator(source / "test/logs"))
      if (entry.path().extension() == ".lcm") add_log(lcm, entry.path());
    add_trees(octomap, lcm, source / "config/maps");
    add_files(urdf, source / "config/robots", ".urdf");
    add_files(urdf, source / "test/data/urdf", ".urdf");
    add_files(robot_yaml, source / "config/robots", ".yaml");
    add_files(scenario_yaml, source / "config/scenarios", ".yaml");
    add_files(planner_yaml, source / "config/planner", ".yaml");
    std::printf(
        "seeds: %zu lcm, %zu octomap, %zu urdf, %zu robot_yaml, %zu scenario_yaml, %zu "
        "planner_yaml\n",
        lcm.size(), octomap.size(), urdf.size(), robot_yaml.size(), scenario_yaml.size(),
        planner_yaml.size());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
