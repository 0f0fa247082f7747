// Obstacle maps in the OCP, as tables (bench/README.md has the figures and the command):
//  1. robot A's point-to-point solved without obstacles and in the room (config/maps/room.bt),
//     median of --repetitions solves each, interleaved;
//  2. maps of 10k, 100k and 1M occupied voxels: the same wall and table near robot A, the rest
//     clutter (boxes and wall pieces) beyond its reach: map build time from an octomap_t
//     (checks, OctoMap's read, voxels, boxes, buckets), the boxes and rows the screening keeps,
//     and the cost of one evaluation of the NLP (eval_g + eval_jac_g + eval_h), median of 200.
#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "tandem/planner/obstacle_map.hpp"
#include "tandem/planner/ocp_nlp.hpp"
#include "tandem/planner/scenario.hpp"

namespace {

using namespace tandem::planner;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

constexpr double kRes = 0.05;

// Voxels with lower corners in [lo, hi) (m); returns how many were new.
std::size_t box(octomap::OcTree& tree, double x0, double y0, double z0, double x1, double y1,
                double z1) {
  std::size_t added = 0;
  for (double x = x0; x < x1 - 1e-9; x += kRes)
    for (double y = y0; y < y1 - 1e-9; y += kRes)
      for (double z = z0; z < z1 - 1e-9; z += kRes) {
        const octomap::point3d c(static_cast<float>(x + 0.5 * kRes),
                                 static_cast<float>(y + 0.5 * kRes),
                                 static_cast<float>(z + 0.5 * kRes));
        const octomap::OcTreeNode* n = tree.search(c);
        if (n && tree.isNodeOccupied(n)) continue;
        tree.updateNode(c, true, true);
        ++added;
      }
  return added;
}

// The room's +y wall and table near robot A (about 10k voxels), then clutter from x = 6 m on
// until `voxels`: blocks and wall pieces, or with `specks` single voxels (the worst case of the
// merging: a box each).
octomap::OcTree scaled_map(std::size_t voxels, bool specks, std::size_t& actual) {
  octomap::OcTree tree(kRes);
  actual = box(tree, -1.3, 0.75, 0.0, 3.3, 0.85, 2.5);
  actual += box(tree, 0.75, -1.45, 0.70, 1.35, -0.6, 0.75);
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> cell(0, 599), height(0, 49), size(2, 8), kind(0, 2);
  while (actual < voxels) {
    const double x = 6.0 + kRes * cell(rng), y = -15.0 + kRes * cell(rng), z = kRes * height(rng);
    const double a = kRes * size(rng), b = kRes * size(rng), c = kRes * size(rng);
    if (specks) {
      actual += box(tree, x, y, z, x + kRes, y + kRes, z + kRes);
      continue;
    }
    switch (kind(rng)) {
      case 0:  // a block
        actual += box(tree, x, y, z, x + a, y + b, z + c);
        break;
      case 1:  // a wall piece along x
        actual += box(tree, x, y, 0.0, x + 8 * a, y + 2 * kRes, 2.5);
        break;
      default:  // along y
        actual += box(tree, x, y, 0.0, x + 2 * kRes, y + 8 * b, 2.5);
    }
  }
  tree.updateInnerOccupancy();
  tree.prune();
  return tree;
}

struct Evaluation {
  int rows = 0;
  double seconds = 0.0;  ///< per eval_g + eval_jac_g + eval_h
};

Evaluation time_evaluations(const OcpProblem& problem, const OcpSettings& settings) {
  std::vector<double> x;
  std::string error;
  const Ipopt::SmartPtr<Ipopt::TNLP> nlp =
      make_ocp_nlp(problem, settings, x, error, settings.screening_distance);
  if (!Ipopt::IsValid(nlp)) {
    std::fprintf(stderr, "no NLP: %s\n", error.c_str());
    std::exit(1);
  }
  Ipopt::Index n, m, nnz_j, nnz_h;
  Ipopt::TNLP::IndexStyleEnum style;
  nlp->get_nlp_info(n, m, nnz_j, nnz_h, style);
  std::vector<double> g(static_cast<size_t>(m)), jac(static_cast<size_t>(nnz_j)),
      hess(static_cast<size_t>(nnz_h)), lambda(static_cast<size_t>(m), 0.5);
  std::vector<double> times;
  for (int i = 0; i < 200; ++i) {
    const auto t = Clock::now();
    nlp->eval_g(n, x.data(), true, m, g.data());
    nlp->eval_jac_g(n, x.data(), false, m, nnz_j, nullptr, nullptr, jac.data());
    nlp->eval_h(n, x.data(), false, 1.0, m, lambda.data(), false, nnz_h, nullptr, nullptr,
                hess.data());
    times.push_back(seconds_since(t));
  }
  return {m, median(times)};
}

}  // namespace

int main(int argc, char** argv) {
  int repetitions = 11;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--repetitions") == 0 && i + 1 < argc) {
      repetitions = std::max(1, std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr, "usage: bench_obstacles [--repetitions N]\n");
      return 2;
    }
  }
  const std::string dir = std::string(TANDEM_SOURCE_DIR) + "/config/scenarios/";
  const Scenario free = load_scenario(dir + "robot_a_point_to_point.yaml");
  const Scenario room = load_scenario(dir + "robot_a_point_to_point_room.yaml");

  std::printf("## Robot A point-to-point, %d solves each (interleaved), median\n\n", repetitions);
  std::printf(
      "| problem | solve ms (Ipopt) | whole ms (with set-up) | iterations | rows | "
      "obstacle rows | t_opt s |\n|---|---:|---:|---:|---:|---:|---:|\n");
  std::vector<double> solve[2], whole[2];
  OcpSolution last[2];
  for (int i = 0; i < repetitions; ++i)
    for (int k = 0; k < 2; ++k) {
      const Scenario& s = k == 0 ? free : room;
      const auto t = Clock::now();
      last[k] = solve_ocp(s.problem, s.settings);
      whole[k].push_back(seconds_since(t));
      solve[k].push_back(last[k].solve_time);
      if (last[k].status != OcpStatus::kSolved) {
        std::fprintf(stderr, "%s: %s\n", s.name.c_str(), last[k].message.c_str());
        return 1;
      }
    }
  for (int k = 0; k < 2; ++k)
    std::printf("| %s | %.1f | %.1f | %d | %d | %d | %.4f |\n",
                k == 0 ? "no obstacles" : "room.bt (32060 voxels)", 1e3 * median(solve[k]),
                1e3 * median(whole[k]), last[k].iterations, last[k].collision_rows,
                last[k].obstacle_rows, last[k].t_opt);
  std::printf("\nratio room / none: solve %.2f, whole %.2f\n\n",
              median(solve[1]) / median(solve[0]), median(whole[1]) / median(whole[0]));

  std::printf("## Maps by size: the wall and table near robot A, clutter beyond its reach\n\n");
  std::printf(
      "| occupied voxels | boxes | octomap_t bytes | map build ms | NLP rows | "
      "obstacle rows | evaluation us |\n|---:|---:|---:|---:|---:|---:|---:|\n");
  const Evaluation none = time_evaluations(free.problem, free.settings);
  std::printf("| (no map) | - | - | - | %d | 0 | %.1f |\n", none.rows, 1e6 * none.seconds);
  for (const auto& [target, specks] : {std::pair{10'000u, false}, std::pair{100'000u, false},
                                       std::pair{1'000'000u, false}, std::pair{1'000'000u, true}}) {
    std::size_t voxels = 0;
    const octomap::OcTree tree = scaled_map(target, specks, voxels);
    const tandem::octomap_t msg = octomap_message(tree, true, 0);
    std::vector<double> build;
    std::shared_ptr<const ObstacleMap> map;
    for (int i = 0; i < 3; ++i) {
      const auto t = Clock::now();
      map = obstacle_map_from_message(msg);
      build.push_back(seconds_since(t));
    }
    OcpProblem problem = free.problem;
    problem.obstacles = map;
    const Evaluation e = time_evaluations(problem, free.settings);
    std::printf("| %zu%s | %zu | %zu | %.1f | %d | %d | %.1f |\n", map->size(),
                specks ? " (specks)" : "", map->boxes().size(), msg.data.size(),
                1e3 * median(build), e.rows, e.rows - none.rows, 1e6 * e.seconds);
  }
  return 0;
}
