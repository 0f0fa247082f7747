#pragma once
// What the transcriptions' TNLPs share (collocation in ocp.cpp, multiple shooting in
// shooting_nlp.cpp). Private to the planner.
#include <IpTNLP.hpp>
#include <vector>

#include "ocp/term.hpp"
#include "tandem/planner/ocp.hpp"
#include "tandem/planner/pose_error.hpp"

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

/// The interval durations h_k (variables h_index(k), k < K) within [1e-3, max_final_time] / N;
/// every constraint row an equality, except the branch inequality of each target with
/// orientation (its seventh row: `targets` have `row` and `size`, 7 with orientation) and the
/// collision rows from collision_row0 to m, at least the margin apart.
template <typename HIndex, typename Targets>
void set_shared_bounds(const OcpSettings& settings, int K, HIndex h_index, const Targets& targets,
                       int collision_row0, int m, Ipopt::Number* x_l, Ipopt::Number* x_u,
                       Ipopt::Number* g_l, Ipopt::Number* g_u) {
  for (int k = 0; k < K; ++k) {
    x_l[h_index(k)] = 1e-3 / settings.intervals;
    x_u[h_index(k)] = settings.max_final_time / settings.intervals;
  }
  for (int i = 0; i < m; ++i) g_l[i] = g_u[i] = 0.0;
  for (const auto& t : targets) {
    if (t.size < 7) continue;
    g_l[t.row + 6] = kOrientationBranchBound;
    g_u[t.row + 6] = kNoBound;
  }
  for (int row = collision_row0; row < m; ++row) {
    g_l[row] = settings.collision_margin;
    g_u[row] = kNoBound;
  }
}

}  // namespace tandem::planner::internal
