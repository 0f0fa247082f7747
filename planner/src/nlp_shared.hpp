#pragma once
// What the transcriptions' TNLPs share (collocation in ocp/collocation_nlp.cpp, multiple
// shooting in shooting_nlp.cpp) besides their terms. Private to the planner.
#include <IpTNLP.hpp>
#include <vector>

namespace tandem::planner::internal {

/// The sparsity computed once (rows, cols) into Ipopt's arrays of nele entries.
inline void copy_sparsity(const std::vector<Ipopt::Index>& rows,
                          const std::vector<Ipopt::Index>& cols, Ipopt::Index nele,
                          Ipopt::Index* i_row, Ipopt::Index* j_col) {
  for (Ipopt::Index e = 0; e < nele; ++e) {
    i_row[e] = rows[static_cast<size_t>(e)];
    j_col[e] = cols[static_cast<size_t>(e)];
  }
}

}  // namespace tandem::planner::internal
