#pragma once
// A problem made ready for the collocation NLP: its checks, the inverse kinematics of every
// waypoint (the guess's configurations), the grasps' tracked guess, the NLP itself.
#include <IpTNLP.hpp>
#include <string>
#include <vector>

#include "ocp/collocation_nlp.hpp"
#include "tandem/planner/ocp.hpp"

namespace tandem::planner::internal {

/// Empty when the robot's start and targets make a problem; otherwise what is wrong, in words.
/// `targets` are the robot's own and those its grasps derive.
std::string describe_start_problem(const OcpRobot& r, const std::vector<FrameTarget>& targets,
                                   int phases);

/// The NLP of a problem with its guess, or null with `failed` saying why (checks, then inverse
/// kinematics of every waypoint).
Ipopt::SmartPtr<CollocationNlp> prepare_nlp(const OcpProblem& problem, const OcpSettings& settings,
                                            std::vector<Ipopt::Number>& guess, OcpSolution& failed);

}  // namespace tandem::planner::internal
