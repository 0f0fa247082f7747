#include "ocp/phase_durations.hpp"

namespace tandem::planner::internal {

PhaseDurations::PhaseDurations(const Layout& layout, int row0)
    : Term("phase durations"), L_(layout), row0_(row0) {}

void PhaseDurations::declare_rows(std::vector<Index>& rows) const {
  for (int p = 0; p < L_.phases(); ++p)
    for (int i = 0; i + 1 < L_.intervals(p); ++i) rows.push_back(row(p, i));
}

bool PhaseDurations::value(const Number* x, Number* g) {
  for (int p = 0; p < L_.phases(); ++p)
    for (int i = 0; i + 1 < L_.intervals(p); ++i) {
      const int k = L_.pk(p) + i;
      g[row(p, i)] = x[L_.h(k)] - x[L_.h(k + 1)];
    }
  return true;
}

void PhaseDurations::declare_jacobian(Sparsity& s) const {
  for (int p = 0; p < L_.phases(); ++p)
    for (int i = 0; i + 1 < L_.intervals(p); ++i) {
      const int k = L_.pk(p) + i;
      s.add(row(p, i), L_.h(k));
      s.add(row(p, i), L_.h(k + 1));
    }
}

bool PhaseDurations::jacobian(const Number*, Entries& e) {
  for (int p = 0; p < L_.phases(); ++p)
    for (int i = 0; i + 1 < L_.intervals(p); ++i) {
      const int k = L_.pk(p) + i;
      e.put(row(p, i), L_.h(k), 1.0);
      e.put(row(p, i), L_.h(k + 1), -1.0);
    }
  return true;
}

}  // namespace tandem::planner::internal
