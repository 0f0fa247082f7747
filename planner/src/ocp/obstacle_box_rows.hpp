#pragma once
// The robots' spheres against an obstacle map's boxes, at least obstacle_margin from them: one
// row per screened (knot, sphere, box), the rows the driver gives it.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ocp/term.hpp"
#include "tandem/planner/obstacle_filter.hpp"
#include "tandem/planner/obstacle_map.hpp"

namespace tandem::planner::internal {

class ObstacleBoxRows : public Term {
 public:
  struct Row {
    int row, knot, sphere, box;  ///< sphere: index into spheres(); box: into the map's boxes
  };
  /// Without a map (problem.obstacles null) it has no rows.
  ObstacleBoxRows(const OcpProblem& problem, Kinematics& kinematics, const OcpSettings& settings);
  const std::vector<ObstacleSphere>& spheres() const { return spheres_; }
  int boxes() const { return boxes_; }
  void set_rows(std::vector<Row> rows) { rows_ = std::move(rows); }

  /// With the kinematics of a knot in place: the boxes within `threshold` beyond
  /// obstacle_margin (less the collision margin) of sphere s, into out.
  void boxes_near(size_t s, double threshold, std::vector<std::uint32_t>& out);
  /// Sphere s's surface beyond obstacle_margin from box b (m; negative: too close).
  double clearance(size_t s, int b);
  /// Empty when every sphere keeps obstacle_margin from the map; otherwise the closest, in
  /// words.
  std::string start_problem();

  void declare_rows(std::vector<Index>& rows) const override;
  void bounds(Number* g_l, Number* g_u) const override;
  bool value(const Number* x, Number* g) override;
  void declare_jacobian(Sparsity& s) const override;
  bool jacobian(const Number* x, Entries& e) override;
  void hessian_knots(std::vector<int>& knots) const override;
  void knot_hessian(int k, double obj_factor, const Number* lambda, KnotHessian& H) override;

 private:
  /// Signed distance of the row's sphere surface to its box; the gradient into gradient_, the
  /// centre's query into query_, the centre's Jacobian into the workspace's Jp_a.
  double distance(const Row& row);
  Eigen::Vector3d center(size_t s);

  Kinematics& kin_;
  const OcpSettings& settings_;
  std::shared_ptr<const ObstacleMap> map_;
  std::vector<ObstacleSphere> spheres_;
  int boxes_ = 0;
  std::vector<Row> rows_;
  ObstacleDistance query_;
  std::vector<Eigen::VectorXd> gradient_;  ///< per robot
};

}  // namespace tandem::planner::internal
