#pragma once
// One duration variable per interval, the intervals of a phase kept equal by rows
// h_k - h_k+1 = 0, rather than one per phase: every defect row then touches only its own
// interval's variables and the KKT matrix stays banded.
#include "ocp/term.hpp"

namespace tandem::planner::internal {

class PhaseDurations : public Term {
 public:
  /// Rows from `row0`, K - P of them.
  PhaseDurations(const Layout& layout, int row0);
  /// The row keeping intervals i and i + 1 of phase p equal.
  int row(int p, int i) const { return row0_ + L_.pk(p) - p + i; }
  void declare_rows(std::vector<Index>& rows) const override;
  bool value(const Number* x, Number* g) override;
  void declare_jacobian(Sparsity& s) const override;
  bool jacobian(const Number* x, Entries& e) override;

 private:
  const Layout& L_;
  int row0_;
};

}  // namespace tandem::planner::internal
