#pragma once
// The NLP behind solve_ocp, for tests of its derivatives and for tools: Ipopt's TNLP interface
// evaluates every function, Jacobian and Hessian that Ipopt sees.
#include <IpTNLP.hpp>
#include <limits>
#include <string>
#include <vector>

#include "tandem/planner/ocp.hpp"

namespace tandem::planner {

/// The transcription of `problem` with every candidate collision pair active at every knot (no
/// screening), and its initial guess in `guess`. Null, with `error` saying why, for a problem
/// that solve_ocp would reject before Ipopt runs. With a finite `screening` (m), only the rows
/// closer than that along the guess: the first round of solve_ocp for settings.screening_distance
/// (an obstacle map's boxes far from the robots never enter).
Ipopt::SmartPtr<Ipopt::TNLP> make_ocp_nlp(
    const OcpProblem& problem, const OcpSettings& settings, std::vector<double>& guess,
    std::string& error, double screening = std::numeric_limits<double>::infinity());

}  // namespace tandem::planner
