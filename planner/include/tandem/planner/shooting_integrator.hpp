#pragma once
// One interval of multiple shooting (the paper's comparison method, SA): x' = f(x, u) with
// x = [q; qd] (size 2 nv) and u constant, integrated from x0 over [0, h] by SUNDIALS CVODES with
// forward sensitivities. Models: the integrator chain (INT, eq. 10: qdd = u) and the FD model
// (eq. 9: dynamics::hybrid_dynamics, u = [platform accelerations; arm efforts] in joint order).
//
// Created once per problem size and reused: each call re-initialises the CVODES memory
// (CVodeReInit, CVodeSensReInit) and allocates nothing itself. CVODES allocates every vector,
// the dense matrix, linear and nonlinear solvers at construction; measured with a counting
// malloc, integrate() then makes no heap allocation.
#include <Eigen/Core>
#include <memory>
#include <span>

#include "tandem/dynamics/hybrid_split.hpp"
#include "tandem/dynamics/model.hpp"
#include "tandem/dynamics/workspace.hpp"

namespace tandem::planner {

enum class LinearMultistep {
  kAdams,  ///< Adams-Moulton, orders 1-12 (non-stiff)
  kBdf,    ///< backward differentiation formulas, orders 1-5 (stiff)
};

enum class SensitivityCorrector {
  kStaggered,     ///< states converge first, then all sensitivities (one f_x per step)
  kSimultaneous,  ///< states and sensitivities in one Newton iteration
};

struct ShootingSettings {
  double rtol = 1e-8;   ///< relative tolerance of states and sensitivities
  double atol = 1e-10;  ///< absolute tolerance (rad, m, rad/s, m/s and per unit of parameter)
  /// Adams and staggered: rigid bodies without damping oscillate rather than decay, and
  /// measured on robot A (FD, h = 30 ms, rtol 1e-8) Adams took half of BDF's steps (44 vs 86,
  /// 6.5 vs 11 ms) and the simultaneous corrector twice the time of the staggered one.
  LinearMultistep method = LinearMultistep::kAdams;
  SensitivityCorrector corrector = SensitivityCorrector::kStaggered;
  /// Sensitivities in the local error test: without it, steps follow the states only and the
  /// sensitivities are less accurate than the tolerances say.
  bool sensitivity_error_control = true;
  long max_steps = 20000;  ///< CVODES steps per interval
  /// false: states only (a simulator's step), dx_dx0() and dx_du() are not computed.
  bool sensitivities = true;

  /// Throws tandem::Error naming the field for a non-positive or non-finite value.
  void validate() const;
};

enum class ShootingStatus {
  kSuccess,
  kInvalidInput,  ///< a size, a non-finite value or a negative duration; nothing integrated
  kTooMuchWork,   ///< max_steps reached before h
  kFailed,        ///< CVODES failed (error test, convergence, non-finite dynamics), see message()
};

/// Integrates one shooting interval with sensitivities. Not copyable; one per thread.
class ShootingIntegrator {
 public:
  /// INT: the integrator chain of nv joints, nu = nv. Throws tandem::Error for nv < 1 or bad
  /// settings.
  explicit ShootingIntegrator(int nv, const ShootingSettings& settings = {});
  /// FD: platform joints of `split` follow their accelerations, the others their efforts;
  /// nu = nv. Throws tandem::Error for a split of another size or bad settings.
  ShootingIntegrator(std::shared_ptr<const dynamics::Model> model, dynamics::HybridSplit split,
                     const ShootingSettings& settings = {});
  ~ShootingIntegrator();
  ShootingIntegrator(ShootingIntegrator&&) noexcept;
  ShootingIntegrator& operator=(ShootingIntegrator&&) noexcept;

  int nv() const;
  int nx() const { return 2 * nv(); }
  int nu() const { return nv(); }

  /// Integrates from x0 (size nx) with the control u (size nu) over h >= 0 seconds, FD with
  /// the external `wrenches` (world-aligned, at frames; kept by reference during the call). On
  /// success x(), dx_dx0(), dx_du() and dx_dh() hold the results; never throws (it runs inside
  /// NLP callbacks), bad input is a status with message().
  ShootingStatus integrate(const Eigen::Ref<const Eigen::VectorXd>& x0,
                           const Eigen::Ref<const Eigen::VectorXd>& u, double h,
                           std::span<const dynamics::FrameWrench> wrenches = {});

  const Eigen::VectorXd& x() const;       ///< x(h), size nx
  const Eigen::MatrixXd& dx_dx0() const;  ///< nx x nx
  const Eigen::MatrixXd& dx_du() const;   ///< nx x nu
  const Eigen::VectorXd& dx_dh() const;   ///< f(x(h), u), size nx
  /// Why the last call failed, in words; empty after success.
  const char* message() const;

  /// Counters of the last call (CVODES' own): steps, evaluations of f, of the sensitivity
  /// right-hand side and of the Jacobian.
  struct Statistics {
    long steps = 0;
    long rhs_evaluations = 0;
    long sensitivity_rhs_evaluations = 0;
    long jacobian_evaluations = 0;
  };
  Statistics statistics() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tandem::planner
