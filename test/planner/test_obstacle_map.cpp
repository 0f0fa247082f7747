// The obstacle map against independent truths: its boxes against the octree's voxels, its
// distance against brute force over every occupied voxel, the sphere-box distance's gradient and
// Hessian against central differences, the floor and the self filter, and maps in from files and
// octomap_t messages, bad ones rejected with an error that names the field.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <filesystem>
#include <random>

#include "expect_error.hpp"
#include "tandem/planner/obstacle_map.hpp"

namespace tandem::planner {
namespace {

constexpr double kRes = 0.05;

// A cluttered tree: random voxels, a solid 0.4 m block (pruned into large leaves), a slab
// reaching below the floor, and free voxels that must not count.
octomap::OcTree clutter(int seed) {
  octomap::OcTree tree(kRes);
  std::mt19937 rng(static_cast<unsigned>(seed));
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 300; ++i)
    tree.updateNode(octomap::point3d(static_cast<float>(u(rng)), static_cast<float>(u(rng)),
                                     static_cast<float>(0.6 + 0.5 * u(rng))),
                    true);
  for (double x = 0.4; x < 0.8; x += kRes)
    for (double y = -0.8; y < -0.4; y += kRes)
      for (double z = 0.8; z < 1.2; z += kRes)
        tree.updateNode(
            octomap::point3d(static_cast<float>(x + 0.5 * kRes), static_cast<float>(y + 0.5 * kRes),
                             static_cast<float>(z + 0.5 * kRes)),
            true);
  for (double x = -0.8; x < -0.3; x += kRes)
    for (double z = -0.1; z < 0.15; z += kRes)
      tree.updateNode(octomap::point3d(static_cast<float>(x + 0.5 * kRes), 0.525f,
                                       static_cast<float>(z + 0.5 * kRes)),
                      true);
  for (int i = 0; i < 100; ++i)
    tree.updateNode(octomap::point3d(static_cast<float>(u(rng)), static_cast<float>(u(rng)),
                                     static_cast<float>(0.6 + 0.5 * u(rng))),
                    false);
  tree.updateInnerOccupancy();
  tree.prune();
  return tree;
}

// Every finest occupied voxel of the tree above the floor (lower corners).
std::vector<Eigen::Vector3d> brute_voxels(const octomap::OcTree& tree, double floor) {
  std::vector<Eigen::Vector3d> out;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const double size = it.getSize();
    const int side = static_cast<int>(std::lround(size / kRes));
    const Eigen::Vector3d lo(it.getX() - 0.5 * size, it.getY() - 0.5 * size,
                             it.getZ() - 0.5 * size);
    for (int z = 0; z < side; ++z)
      for (int y = 0; y < side; ++y)
        for (int x = 0; x < side; ++x) {
          const Eigen::Vector3d v = lo + kRes * Eigen::Vector3d(x, y, z);
          if (v.z() + kRes > floor + 1e-9) out.push_back(v);
        }
  }
  return out;
}

// The distance of p to the union of the voxels.
double brute_distance(const std::vector<Eigen::Vector3d>& voxels, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& v : voxels)
    best = std::min(best, std::sqrt(box_distance_squared(p, v, Eigen::Vector3d::Constant(kRes))));
  return best;
}

TEST(ObstacleMap, BoxesPartitionTheOccupiedVoxels) {
  const octomap::OcTree tree = clutter(2);
  const auto map = make_obstacle_map(tree);
  const std::vector<Eigen::Vector3d> voxels = brute_voxels(tree, 0.0);
  ASSERT_EQ(map->size(), voxels.size());
  EXPECT_GT(map->size(), 64u * 8u);  // the block, pruned, expanded again
  EXPECT_LT(map->boxes().size(), voxels.size() / 2);
  double volume = 0.0;
  for (const auto& b : map->boxes()) volume += (b.hi - b.lo).prod();
  EXPECT_NEAR(volume, static_cast<double>(voxels.size()) * kRes * kRes * kRes, 1e-9);
  for (const auto& v : voxels) {  // each voxel's centre in exactly one box
    const Eigen::Vector3d c = v.array() + 0.5 * kRes;
    int in = 0;
    for (const auto& b : map->boxes())
      in += (c.array() > b.lo.array()).all() && (c.array() < b.hi.array()).all();
    ASSERT_EQ(in, 1) << c.transpose();
  }
  // A 0.4 m solid block merges whole (it may be cut where random voxels touch it).
  int big = 0;
  for (const auto& b : map->boxes()) big += (b.hi - b.lo).minCoeff() > 0.15;
  EXPECT_GE(big, 1);
}

TEST(ObstacleMap, DistanceIsThatOfTheNearestVoxel) {
  const octomap::OcTree tree = clutter(3);
  const auto map = make_obstacle_map(tree);
  const std::vector<Eigen::Vector3d> voxels = brute_voxels(tree, 0.0);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.3, 1.3);
  ObstacleDistance d;
  int near = 0, clamped = 0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), 0.6 + 0.6 * u(rng));
    const double cap = 0.05 + 0.3 * (u(rng) + 1.3);
    map->distance(p, cap, d);
    const double truth = brute_distance(voxels, p);
    if (truth >= cap) {
      EXPECT_EQ(d.distance, cap) << "at " << p.transpose();
      EXPECT_EQ(d.box, -1);
      EXPECT_TRUE(d.gradient.isZero());
      ++clamped;
      continue;
    }
    ++near;
    if (truth == 0.0) {
      EXPECT_LE(d.distance, 0.0);  // inside: minus the depth
      continue;
    }
    EXPECT_NEAR(d.distance, truth, 1e-12) << "at " << p.transpose();
    EXPECT_NEAR((p - d.closest).norm(), truth, 1e-12);
  }
  EXPECT_GT(near, 500);
  EXPECT_GT(clamped, 500);
}

// Outside, at faces, edges and corners, and inside (away from the kinks: the slab boundaries,
// where the Hessian jumps, and inside the planes where two faces are equally deep).
TEST(ObstacleMap, BoxDistanceDerivativesMatchCentralDifferences) {
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double h = 1e-6;
  ObstacleDistance d, dp, dm;
  int outside = 0, inside = 0, curved = 0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d lo(u(rng), u(rng), u(rng));
    const ObstacleBox box{
        lo, lo + (Eigen::Vector3d(u(rng), u(rng), u(rng)).array() + 1.1).matrix() * 0.3};
    const Eigen::Vector3d p =
        0.5 * (box.lo + box.hi) + 0.5 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    bool near_kink = false;
    for (int a = 0; a < 3; ++a)
      near_kink |= std::abs(p[a] - box.lo[a]) < 1e-4 || std::abs(p[a] - box.hi[a]) < 1e-4;
    box_signed_distance(box, p, d);
    if (d.distance < 0) {  // the two nearest faces
      std::vector<double> depth;
      for (int a = 0; a < 3; ++a) {
        depth.push_back(p[a] - box.lo[a]);
        depth.push_back(box.hi[a] - p[a]);
      }
      std::sort(depth.begin(), depth.end());
      near_kink |= depth[1] - depth[0] < 1e-4;
    }
    if (near_kink) continue;
    EXPECT_NEAR(std::abs(d.distance),
                std::sqrt(box_distance_squared(p, box.lo, box.hi - box.lo)) +
                    (d.distance < 0 ? -d.distance : 0.0),
                1e-12);
    (d.distance < 0 ? inside : outside) += 1;
    curved += d.hessian.norm() > 1e-9;
    for (int a = 0; a < 3; ++a) {
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      e[a] = h;
      box_signed_distance(box, p + e, dp);
      box_signed_distance(box, p - e, dm);
      EXPECT_NEAR((dp.distance - dm.distance) / (2 * h), d.gradient[a], 1e-7) << p.transpose();
      const Eigen::Vector3d column = (dp.gradient - dm.gradient) / (2 * h);
      EXPECT_LT((column - d.hessian.col(a)).norm(), 1e-5 * (1.0 + column.norm()))
          << p.transpose() << " axis " << a;
    }
  }
  EXPECT_GT(outside, 1000);
  EXPECT_GT(inside, 100);
  EXPECT_GT(curved, 500);  // edges and corners, not only faces
}

TEST(ObstacleMap, InsideABoxThePushOutContinuesTheOutsideDistance) {
  const ObstacleBox box{Eigen::Vector3d(0.5, 0.5, 0.5), Eigen::Vector3d(0.55, 0.7, 0.9)};
  ObstacleDistance d;
  box_signed_distance(box, {0.51, 0.6, 0.7}, d);
  EXPECT_NEAR(d.distance, -0.01, 1e-12);
  EXPECT_TRUE(d.gradient.isApprox(Eigen::Vector3d(-1, 0, 0)));
  box_signed_distance(box, {0.49, 0.6, 0.7}, d);
  EXPECT_NEAR(d.distance, 0.01, 1e-12);
  EXPECT_TRUE(d.gradient.isApprox(Eigen::Vector3d(-1, 0, 0)));
}

TEST(ObstacleMap, FloorAndSelfFilterRemoveVoxels) {
  const octomap::OcTree tree = clutter(7);
  ObstacleMapOptions options;
  options.floor = 0.3;
  SelfFilter filter;
  filter.balls.push_back({Eigen::Vector3d(0.6, -0.6, 1.0), 0.25});
  const auto map = make_obstacle_map(tree, options, "filtered", filter);
  std::vector<Eigen::Vector3d> kept;
  for (const auto& v : brute_voxels(tree, 0.3))
    if (!filter.excludes(v, kRes)) kept.push_back(v);
  EXPECT_EQ(map->size(), kept.size());
  EXPECT_LT(kept.size(), brute_voxels(tree, 0.3).size());
  ObstacleDistance d;
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3d p =
        Eigen::Vector3d(0.6, -0.6, 1.0) + Eigen::Vector3d(u(rng), u(rng), u(rng));
    map->distance(p, 2.0, d);
    const double truth = std::min(2.0, brute_distance(kept, p));
    if (truth == 0.0)
      EXPECT_LE(d.distance, 0.0);
    else
      EXPECT_NEAR(d.distance, truth, 1e-12);
  }
}

TEST(ObstacleMap, FilesAndMessagesRoundTrip) {
  const octomap::OcTree tree = clutter(9);
  const std::size_t voxels = make_obstacle_map(tree)->size();
  const auto dir = std::filesystem::temp_directory_path();
  const std::string bt = (dir / "tandem_obstacles_test.bt").string();
  const std::string ot = (dir / "tandem_obstacles_test.ot").string();
  ASSERT_TRUE(tree.writeBinaryConst(bt));
  ASSERT_TRUE(tree.write(ot));
  EXPECT_EQ(load_obstacle_map(bt)->size(), voxels);  // binary keeps occupied/free
  EXPECT_EQ(load_obstacle_map(ot)->size(), voxels);
  for (const bool binary : {true, false}) {
    const auto map = obstacle_map_from_message(octomap_message(tree, binary, 42));
    EXPECT_EQ(map->size(), voxels);
    EXPECT_DOUBLE_EQ(map->resolution(), kRes);
  }
  // An empty map is a map: no obstacles.
  const auto empty = obstacle_map_from_message(octomap_message(octomap::OcTree(0.1), true, 1));
  EXPECT_EQ(empty->size(), 0u);
  ObstacleDistance d;
  empty->distance(Eigen::Vector3d::Zero(), 0.5, d);
  EXPECT_EQ(d.distance, 0.5);
  testing::expect_error([&] { load_obstacle_map((dir / "no_such_map.bt").string()); },
                        {"no_such_map.bt", "cannot open"});
}

TEST(ObstacleMap, BadMessagesAreRejectedNamingTheField) {
  const octomap::OcTree tree = clutter(10);
  const tandem::octomap_t good = octomap_message(tree, true, 7);
  auto rejected = [&](const std::function<void(tandem::octomap_t&)>& edit,
                      const std::vector<std::string>& fragments) {
    tandem::octomap_t m = good;
    edit(m);
    testing::expect_error([&] { obstacle_map_from_message(m); }, fragments);
  };
  rejected([](auto& m) { m.frame = "map"; }, {"octomap_t.frame", "'map'", "world"});
  rejected([](auto& m) { m.id = "ColorOcTree"; }, {"octomap_t.id", "ColorOcTree"});
  rejected([](auto& m) { m.binary = 2; }, {"octomap_t.binary", "0 or 1"});
  rejected([](auto& m) { m.binary = 0; }, {"octomap_t.binary", "writeBinary"});
  rejected([](auto& m) { m.num_bytes += 1; }, {"octomap_t.num_bytes"});
  rejected([](auto& m) { m.resolution = 0.1; }, {"octomap_t.resolution", "disagrees", "0.05"});
  rejected([](auto& m) { m.resolution = std::nan(""); }, {"octomap_t.resolution"});
  rejected([](auto& m) { m.resolution = 1e-9; }, {"octomap_t.resolution"});
  auto set_data = [](tandem::octomap_t& m, std::vector<std::uint8_t> data) {
    m.data = std::move(data);
    m.num_bytes = static_cast<int32_t>(m.data.size());
  };
  rejected([&](auto& m) { set_data(m, {}); }, {"octomap_t.data", "header"});
  rejected(
      [&](auto& m) {
        set_data(m, {'h', 'e', 'l', 'l', 'o', '\n'});
      },
      {"octomap_t.data", "not an OctoMap file"});
  rejected(
      [&](auto& m) {
        m.data.resize(m.data.size() - 3);
        set_data(m, m.data);
      },
      {"octomap_t.data", "truncated"});
  rejected(
      [&](auto& m) {
        m.data.push_back(0);
        set_data(m, m.data);
      },
      {"octomap_t.data", "1 bytes after the tree"});
  // Every node "inner": OctoMap would recurse past its 16 levels on garbage.
  const std::string header = "# Octomap OcTree binary file\nid OcTree\nsize 17\nres 0.05\ndata\n";
  std::vector<std::uint8_t> deep(header.begin(), header.end());
  deep.insert(deep.end(), 64, 0xff);
  rejected([&](auto& m) { set_data(m, deep); }, {"octomap_t.data", "deeper than"});
  const std::string lie = "# Octomap OcTree binary file\nid OcTree\nsize 5\nres 0.05\ndata\n";
  std::vector<std::uint8_t> one(lie.begin(), lie.end());
  one.insert(one.end(), {0x01, 0x00});  // a root with one occupied child: 2 nodes
  rejected([&](auto& m) { set_data(m, one); }, {"octomap_t.data", "size says 5", "holds 2"});
  // A huge expansion: a pruned block of 16^3 voxels against a limit of 1000.
  octomap::OcTree block(kRes);
  for (int x = 0; x < 16; ++x)
    for (int y = 0; y < 16; ++y)
      for (int z = 0; z < 16; ++z)
        block.updateNode(
            octomap::point3d(0.025f + 0.05f * x, 0.025f + 0.05f * y, 2.025f + 0.05f * z), true);
  block.updateInnerOccupancy();
  block.prune();
  ObstacleMapOptions small;
  small.max_voxels = 1000;
  testing::expect_error([&] { obstacle_map_from_message(octomap_message(block, true, 1), small); },
                        {"octomap_t of utime 1", "more than 1000 occupied voxels"});
  octomap::OcTree far(kRes);
  far.updateNode(octomap::point3d(-900.f, -900.f, 1.f), true);
  far.updateNode(octomap::point3d(900.f, 900.f, 1.f), true);
  testing::expect_error([&] { obstacle_map_from_message(octomap_message(far, true, 1)); },
                        {"span", "buckets"});
}

// Random corruption of valid bytes, both formats: an error or a map, never a crash (the address
// sanitizer build runs this too).
TEST(ObstacleMap, CorruptBytesNeverCrash) {
  const octomap::OcTree tree = clutter(11);
  std::mt19937 rng(12);
  int errors = 0;
  for (const bool binary : {true, false}) {
    const tandem::octomap_t good = octomap_message(tree, binary, 7);
    for (int trial = 0; trial < 300; ++trial) {
      tandem::octomap_t m = good;
      std::uniform_int_distribution<std::size_t> at(0, m.data.size() - 1);
      for (int flips = 1 + trial % 4; flips > 0; --flips)
        m.data[at(rng)] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
      if (trial % 5 == 0) m.data.resize(at(rng));
      m.num_bytes = static_cast<int32_t>(m.data.size());
      try {
        obstacle_map_from_message(m);
      } catch (const Error&) {
        ++errors;
      }
    }
  }
  EXPECT_GT(errors, 100);
}

}  // namespace
}  // namespace tandem::planner
