#include "tandem/planner/sphere_pairs.hpp"

namespace tandem::planner {

std::vector<SpherePair> sphere_pairs(const std::vector<OcpRobot>& robots, bool self, bool inter) {
  std::vector<SpherePair> pairs;
  for (size_t r = 0; r < robots.size() && self; ++r) {
    const auto& collision = robots[r].robot->collision;
    for (const auto& [ga, gb] : collision.self_pairs) {
      const auto& A = collision.self_groups[static_cast<size_t>(ga)];
      const auto& B = collision.self_groups[static_cast<size_t>(gb)];
      for (int sa = 0; sa < static_cast<int>(A.spheres.size()); ++sa)
        for (int sb = 0; sb < static_cast<int>(B.spheres.size()); ++sb)
          pairs.push_back({static_cast<int>(r), static_cast<int>(r), ga, gb, {&A, sa}, {&B, sb}});
    }
  }
  for (size_t ra = 0; ra < robots.size() && inter; ++ra)
    for (size_t rb = ra + 1; rb < robots.size(); ++rb) {
      const auto& groups_a = robots[ra].robot->collision.inter_robot_groups;
      const auto& groups_b = robots[rb].robot->collision.inter_robot_groups;
      for (size_t ga = 0; ga < groups_a.size(); ++ga)
        for (size_t gb = 0; gb < groups_b.size(); ++gb)
          for (int sa = 0; sa < static_cast<int>(groups_a[ga].spheres.size()); ++sa)
            for (int sb = 0; sb < static_cast<int>(groups_b[gb].spheres.size()); ++sb)
              pairs.push_back({static_cast<int>(ra),
                               static_cast<int>(rb),
                               static_cast<int>(ga),
                               static_cast<int>(gb),
                               {&groups_a[ga], sa},
                               {&groups_b[gb], sb}});
    }
  return pairs;
}

}  // namespace tandem::planner
