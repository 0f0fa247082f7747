#pragma once
// The multiple-shooting transcription (the paper's SA, Table I) behind solve_ocp and
// make_ocp_nlp for Transcription::kMultipleShooting. Private to the planner.
#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <string>
#include <vector>

#include "tandem/planner/ocp.hpp"

namespace tandem::planner::internal {

/// Empty when `settings` can transcribe `problem`; otherwise why not, in words. Multiple shooting
/// supports one robot without grasps: Table I's SA rows are robot A alone.
std::string describe_transcription_problem(const OcpProblem& problem, const OcpSettings& settings);

/// The multiple-shooting NLP of a problem that passed solve_ocp's checks, with every self pair
/// at every node after the start, and its starting point in `x0`. `guess` is the collocation
/// guess (knot positions, velocities and accelerations, phase durations) on the same grid.
Ipopt::SmartPtr<Ipopt::TNLP> make_shooting_nlp(const OcpProblem& problem,
                                               const OcpSettings& settings,
                                               const OcpSolution& guess, std::vector<double>& x0);

/// Solves the multiple-shooting NLP from `guess` with `app` (options set and initialised by
/// solve_ocp; the Hessian is switched to limited-memory here).
OcpSolution solve_shooting(const OcpProblem& problem, const OcpSettings& settings,
                           const OcpSolution& guess, Ipopt::IpoptApplication& app);

}  // namespace tandem::planner::internal
