#pragma once
// The sphere pairs the planner keeps apart, enumerated once for the OCP's collision rows, the
// multiple-shooting NLP and verification alike.
#include <vector>

#include "tandem/dynamics/collision.hpp"
#include "tandem/planner/ocp.hpp"

namespace tandem::planner {

/// Two spheres: of one robot (ra == rb, a self pair; groups index its self_groups) or of two
/// (ra < rb, inter-robot; groups index their inter_robot_groups).
struct SpherePair {
  int ra, rb;
  int ga, gb;
  dynamics::SphereRef a, b;
};

/// Per robot its self pairs (`self`), then per pair of robots every sphere of each one's
/// inter-robot groups against every one of the other's (`inter`), in that order.
std::vector<SpherePair> sphere_pairs(const std::vector<OcpRobot>& robots, bool self, bool inter);

}  // namespace tandem::planner
