// Writes the room the obstacle scenarios run in as an OctoMap binary tree (.bt):
//
//   make_room_map OUT.bt      (the committed map: config/maps/room.bt)
//
// World frame, z up, 0.05 m voxels; the floor is not in the map (the robots stand on it). The
// robots of the shipped scenarios stand near the origin: robot A at (0, 0) facing +x, robot B (in
// the cooperative panel) at (1.95, 0) facing -x. Around them:
//   - four walls, 0.1 m thick and 2.5 m high, inner faces at x = -1.3 and 3.3, y = -1.8 and 0.75
//     (the wall the panel is set against, 0.25 m beyond the TCP's target at y = 0.5: both
//     platforms end 3 cm from it, the obstacle margin);
//   - a table (0.05 m top at 0.75 m on four legs) at x 0.75..1.35, y -1.45..-0.6, beside the
//     panel's start and below robot A's reach;
//   - a stack of five panels (0.05 m thick, 1.2 x 1.0 m, 0.05 m apart) standing along the
//     -y wall behind robot A.
#include <octomap/OcTree.h>

#include <cmath>
#include <cstdio>
#include <exception>
#include <string>

namespace {

constexpr double kResolution = 0.05;

// Marks every voxel whose centre lies in [lo, hi] (m) occupied.
void box(octomap::OcTree& tree, double x0, double y0, double z0, double x1, double y1, double z1) {
  const double h = 0.5 * kResolution;
  for (double x = std::floor(x0 / kResolution) * kResolution + h; x < x1; x += kResolution)
    for (double y = std::floor(y0 / kResolution) * kResolution + h; y < y1; y += kResolution)
      for (double z = std::floor(z0 / kResolution) * kResolution + h; z < z1; z += kResolution)
        if (x > x0 && y > y0 && z > z0)
          tree.updateNode(
              octomap::point3d(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)),
              true, true);
}

// Exit status 0 done, 2 bad usage or a path it cannot write (as every Tandem program).
int run(const char* out) {
  octomap::OcTree tree(kResolution);
  const double height = 2.5, t = 0.1;
  box(tree, -1.3 - t, -1.8 - t, 0.0, 3.3 + t, -1.8, height);  // -y wall
  box(tree, -1.3 - t, 0.75, 0.0, 3.3 + t, 0.75 + t, height);  // +y wall
  box(tree, -1.3 - t, -1.8, 0.0, -1.3, 0.75, height);         // -x wall
  box(tree, 3.3, -1.8, 0.0, 3.3 + t, 0.75, height);           // +x wall
  box(tree, 0.75, -1.45, 0.70, 1.35, -0.6, 0.75);             // table top
  for (const double x : {0.75, 1.30})
    for (const double y : {-1.45, -0.65}) box(tree, x, y, 0.0, x + 0.05, y + 0.05, 0.70);
  for (int i = 0; i < 5; ++i) {  // panels along the -y wall
    const double y = -1.8 + 0.05 + 0.1 * i;
    box(tree, -1.0, y, 0.0, 0.2, y + 0.05, 1.0);
  }
  tree.updateInnerOccupancy();
  tree.prune();
  if (!tree.writeBinary(std::string(out))) {
    std::fprintf(stderr, "make_room_map: cannot write %s\n", out);
    return 2;
  }
  std::size_t voxels = 0;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it)
    if (tree.isNodeOccupied(*it)) {
      const auto side = static_cast<std::size_t>(std::lround(it.getSize() / kResolution));
      voxels += side * side * side;
    }
  std::printf("%s: %zu occupied voxels of %.2f m, %zu tree nodes\n", out, voxels, kResolution,
              tree.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_room_map OUT.bt\n");
    return 2;
  }
  try {
    return run(argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_room_map: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "make_room_map: an unknown exception\n");
  }
  return 2;
}
