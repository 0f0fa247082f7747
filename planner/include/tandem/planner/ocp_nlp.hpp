#pragma once
// The NLP behind solve_ocp, for tests of its derivatives and for tools: Ipopt's TNLP interface
// evaluates every function, Jacobian and Hessian that Ipopt sees.
#include <IpTNLP.hpp>
#include <string>
#include <vector>

#include "tandem/planner/ocp.hpp"

namespace tandem::planner {

/// The transcription of `problem` with every candidate collision pair active at every knot (no
/// screening), and its initial guess in `guess`. Null, with `error` saying why, for a problem
/// that solve_ocp would reject before Ipopt runs.
Ipopt::SmartPtr<Ipopt::TNLP> make_ocp_nlp(const OcpProblem& problem, const OcpSettings& settings,
                                          std::vector<double>& guess, std::string& error);

}  // namespace tandem::planner
