#pragma once
// Where a transcription's variables sit: knot after knot a block [q (nt), qd (nt), u (nt)] of all
// robots stacked (robot r at offset[r]), then the interval durations, then (Hermite-Simpson)
// the midpoint controls. Multiple shooting is the same with one robot and no control after the
// last node. Terms address variables through it only.
#include <vector>

namespace tandem::planner::internal {

struct Layout {
  int K = 0;                    ///< intervals
  int nt = 0;                   ///< joints of all robots
  int block = 0;                ///< variables per knot
  int h0 = 0;                   ///< the first interval duration
  int um0 = -1;                 ///< the first midpoint control; -1: none
  std::vector<int> offset;      ///< per robot, its first joint within a knot's q
  std::vector<int> nv;          ///< per robot, its joints
  std::vector<int> phase_knot;  ///< the first knot of each phase, then K

  int robots() const { return static_cast<int>(offset.size()); }
  int phases() const { return static_cast<int>(phase_knot.size()) - 1; }
  /// The first knot of phase p (p = P: the last knot) and phase p's intervals.
  int pk(int p) const { return phase_knot[static_cast<size_t>(p)]; }
  int intervals(int p) const { return pk(p + 1) - pk(p); }
  int q(int k, int r, int j) const { return k * block + offset[static_cast<size_t>(r)] + j; }
  int qd(int k, int r, int j) const { return q(k, r, j) + nt; }
  int u(int k, int r, int j) const { return q(k, r, j) + 2 * nt; }
  /// Joint j of all robots stacked (0 <= j < nt) at knot k.
  int q(int k, int j) const { return k * block + j; }
  int qd(int k, int j) const { return k * block + nt + j; }
  int u(int k, int j) const { return k * block + 2 * nt + j; }
  int h(int k) const { return h0 + k; }
  int um(int k, int j) const { return um0 + k * nt + j; }
};

}  // namespace tandem::planner::internal
