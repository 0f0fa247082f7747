// SparseLdlt behind the calling convention of Pardiso (pardiso-project.org, >= 4.0), which
// Debian's Ipopt 3.11 can load at run time (linear_solver pardiso: it dlopens "libpardiso.so",
// and a library of that SONAME already loaded is the one it gets). Only what Ipopt's
// PardisoSolverInterface uses is provided: a real symmetric indefinite matrix (MTYPE -2), the
// upper triangle by rows with 1-based indices, phases 11 (analysis), 22 (factorization), 33
// (solve, IPARM(6) = 1: the solution overwrites B) and -1 (release), and the inertia in
// IPARM(22) / IPARM(23).
//
// IPARM(14), the perturbed pivots, is reported 0: on perturbed pivots Ipopt redoes the analysis
// (Pardiso's depends on the values, this one's does not), which here would only repeat it.
// Not reported as a singular matrix (ERROR -4): with perturb_always_cd (OcpSolver sets it)
// Ipopt would then raise its regularization of the Hessian too, and tight solves lose digits.
#include <algorithm>
#include <cstddef>
#include <new>
#include <vector>

#include "tandem/kkt/ldlt.hpp"

namespace {

struct Factorization {
  tandem::kkt::SparseLdlt ldlt;
  std::vector<int> source;     ///< entry -> its index in Ipopt's value array
  std::vector<double> values;  ///< the entries' values, gathered for factor()
};

Factorization*& handle(void** pt) {
  return *reinterpret_cast<Factorization**>(pt);
}

}  // namespace

const char* tandem::kkt::ipopt_linear_solver() {
  return "pardiso";
}

extern "C" {

// Ipopt's loader takes this symbol as the sign of the >= 4.0 interface (the DPARM argument).
void pardiso_ipopt_newinterface() {}

void pardisoinit(void* pt, const int* /*mtype*/, const int* /*solver*/, int* iparm,
                 double* /*dparm*/, int* error) {
  void** p = static_cast<void**>(pt);
  for (int i = 0; i < 64; ++i) p[i] = nullptr;
  for (int i = 0; i < 64; ++i) iparm[i] = 0;
  *error = 0;
}

void pardiso(void** pt, const int* /*maxfct*/, const int* /*mnum*/, const int* mtype,
             const int* phase, const int* n, const double* a, const int* ia, const int* ja,
             const int* /*perm*/, const int* nrhs, int* iparm, const int* /*msglvl*/, double* b,
             double* x, int* error, double* /*dparm*/) {
  *error = 0;
  Factorization*& f = handle(pt);
  try {
    if (*phase == -1) {
      delete f;
      f = nullptr;
      return;
    }
    if (*mtype != -2) {
      *error = -3;  // Pardiso: invalid input (only real symmetric indefinite is provided)
      return;
    }
    if (*phase == 11 || *phase == 12 || *phase == 13) {
      if (*phase == 11 || f == nullptr) {
        delete f;
        f = new Factorization;
        std::vector<int> rows, cols;  // 0-based, of the upper-triangle entries kept
        for (int i = 0; i < *n; ++i)
          for (int k = ia[i] - 1; k < ia[i + 1] - 1; ++k) {
            const int j = ja[k] - 1;
            if (j < i) continue;  // a whole matrix given: its lower triangle repeats the upper
            rows.push_back(i);
            cols.push_back(j);
            f->source.push_back(k);
          }
        f->values.resize(f->source.size());
        f->ldlt.analyse(*n, rows, cols);
      }
    }
    if (f == nullptr) {
      *error = -1;  // Pardiso: input inconsistent (no analysis)
      return;
    }
    if (*phase == 12 || *phase == 13 || *phase == 22 || *phase == 23) {
      for (std::size_t e = 0; e < f->source.size(); ++e) f->values[e] = a[f->source[e]];
      const tandem::kkt::Inertia inertia = f->ldlt.factor(f->values.data());
      iparm[13] = 0;
      iparm[21] = inertia.positive;
      iparm[22] = inertia.negative;
    }
    if (*phase == 13 || *phase == 23 || *phase == 33) {
      // IPARM(6) = 1: the solution overwrites B (Ipopt's setting); 0: it goes to X, B kept.
      double* solution = iparm[5] == 1 ? b : x;
      const auto size = static_cast<std::size_t>(*nrhs) * static_cast<std::size_t>(*n);
      if (solution != b) std::copy(b, b + size, solution);
      for (int r = 0; r < *nrhs; ++r)
        f->ldlt.solve(solution + static_cast<std::size_t>(r) * static_cast<std::size_t>(*n));
      // Refinement steps Pardiso reports; SparseLdlt's own (after perturbed pivots) are not
      // counted, Ipopt only prints this.
      iparm[6] = 0;
    }
  } catch (const std::bad_alloc&) {
    *error = -2;  // Pardiso: not enough memory
  } catch (...) {
    *error = -1;
  }
}

}  // extern "C"
