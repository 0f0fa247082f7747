#include "tandem/planner/obstacle_filter.hpp"

#include <algorithm>
#include <cmath>

#include "tandem/dynamics/kinematics.hpp"

namespace tandem::planner {

std::vector<ObstacleSphere> obstacle_spheres(const OcpProblem& problem) {
  std::vector<ObstacleSphere> spheres;
  for (size_t r = 0; r < problem.robots.size(); ++r)
    for (const auto& group : problem.robots[r].robot->collision.self_groups)
      for (int s = 0; s < static_cast<int>(group.spheres.size()); ++s)
        spheres.push_back({static_cast<int>(r), {&group, s}});
  return spheres;
}

SelfFilter self_filter(const OcpProblem& problem, double pad) {
  SelfFilter filter;
  std::vector<dynamics::Workspace> ws;
  for (const auto& r : problem.robots) {
    ws.emplace_back(*r.robot->model);
    dynamics::forward_kinematics(*r.robot->model, ws.back(), r.q0);
  }
  for (const ObstacleSphere& s : obstacle_spheres(problem)) {
    const auto r = static_cast<size_t>(s.robot);
    filter.balls.push_back(
        {dynamics::sphere_center(*problem.robots[r].robot->model, ws[r], s.sphere),
         s.sphere.sphere().radius + pad});
  }
  auto tcp = [&](const GraspHolder& h) {
    const auto r = static_cast<size_t>(h.robot);
    return dynamics::frame_placement(*problem.robots[r].robot->model, ws[r], h.frame).p;
  };
  const double step = 0.25 * std::max(1e-3, pad);
  for (const Grasp& grasp : problem.grasps)
    for (size_t h = 1; pad > 0.0 && h < grasp.holders.size(); ++h) {
      const Eigen::Vector3d a = tcp(grasp.holders.front()), b = tcp(grasp.holders[h]);
      const int n = static_cast<int>(std::ceil((b - a).norm() / step));
      for (int i = 0; i <= n; ++i)
        filter.balls.push_back({a + (b - a) * (n ? static_cast<double>(i) / n : 0.0), pad});
    }
  return filter;
}

}  // namespace tandem::planner
