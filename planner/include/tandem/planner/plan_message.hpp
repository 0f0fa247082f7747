#pragma once
// Plans on the wire: an OcpSolution as trajectory_t (what the planner publishes) and one robot's
// entry back as an OcpSolution (what a robot tracks). Joints are named in the message, so the
// receiver matches them by name, not by position.
#include <string>

#include "tandem/goal_t.hpp"
#include "tandem/planner/ocp.hpp"
#include "tandem/trajectory_t.hpp"

namespace tandem::planner {

/// Every robot of `problem` with its knots (t relative to start_utime; q, qd, qdd; tau the
/// feed-forward torques from RNEA, each robot's grasp share of the workpiece weight included).
tandem::trajectory_t trajectory_message(const OcpProblem& problem, const OcpSolution& plan,
                                        int64_t plan_id, int64_t goal_id, int64_t state_utime,
                                        int64_t start_utime);

/// The targets and grasps of `problem` as a goal for the planner daemon (the grasps' form is not
/// on the wire: the daemon holds workpieces rigidly).
tandem::goal_t goal_message(const OcpProblem& problem, int64_t goal_id, int64_t utime);

/// One robot's entry as a plan for `model` (joints matched by name): empty, or why not (joint
/// count, unknown or repeated joints, ragged arrays).
std::string plan_from_message(const tandem::robot_trajectory_t& msg, const dynamics::Model& model,
                              OcpSolution& plan);

}  // namespace tandem::planner
