#include "tandem/planner/shooting_integrator.hpp"

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <optional>
#include <span>
#include <vector>

#include "tandem/dynamics/error.hpp"
#include "tandem/dynamics/hybrid_dynamics.hpp"
#include "tandem/dynamics/hybrid_dynamics_derivatives.hpp"

namespace tandem::planner {

void ShootingSettings::validate() const {
  auto positive = [](double value, const char* field) {
    if (!(std::isfinite(value) && value > 0.0)) {
      throw Error(std::string("shooting settings: '") + field + "' is " + std::to_string(value) +
                  ", expected a positive finite number");
    }
  };
  positive(rtol, "rtol");
  positive(atol, "atol");
  if (max_steps < 1) {
    throw Error("shooting settings: 'max_steps' is " + std::to_string(max_steps) +
                ", expected at least 1");
  }
}

struct ShootingIntegrator::Impl {
  int nv = 0;
  ShootingSettings settings;
  std::shared_ptr<const dynamics::Model> model;  // null for INT
  std::optional<dynamics::HybridSplit> split;
  std::unique_ptr<dynamics::Workspace> ws;

  Eigen::VectorXd u;                                // the control of the current call
  std::span<const dynamics::FrameWrench> wrenches;  // of the current call
  Eigen::VectorXd x_derivatives;                    // where ws holds the derivatives of qdd
  bool derivatives_valid = false;
  bool integrated = false;  // CVODES ran in the last call (not h = 0 or bad input)

  Eigen::VectorXd x, dx_dh;
  Eigen::MatrixXd dx_dx0, dx_du;
  std::array<char, 512> message{};  // fixed: the error handler runs inside CVODES

  SUNContext context = nullptr;
  N_Vector y = nullptr;
  N_Vector* yS = nullptr;
  SUNMatrix jacobian = nullptr;
  SUNLinearSolver linear_solver = nullptr;
  void* cvode = nullptr;

  int nx() const { return 2 * nv; }
  // Sensitivities with respect to x0 (nx of them), then u (nv).
  int ns() const { return 3 * nv; }
  int corrector() const {
    return settings.corrector == SensitivityCorrector::kStaggered ? CV_STAGGERED : CV_SIMULTANEOUS;
  }

  ~Impl() {
    if (cvode != nullptr) CVodeFree(&cvode);
    if (linear_solver != nullptr) SUNLinSolFree(linear_solver);
    if (jacobian != nullptr) SUNMatDestroy(jacobian);
    if (yS != nullptr) N_VDestroyVectorArray(yS, ns());
    if (y != nullptr) N_VDestroy(y);
    if (context != nullptr) SUNContext_Free(&context);
  }

  void setup();
  ShootingStatus failed(int flag) {
    if (message[0] == '\0')
      std::snprintf(message.data(), message.size(), "CVODES failed with flag %d", flag);
    return flag == CV_TOO_MUCH_WORK ? ShootingStatus::kTooMuchWork : ShootingStatus::kFailed;
  }

  // f(x, u) into xdot (size nx each).
  void rhs(const double* x_in, double* xdot) {
    const Eigen::Map<const Eigen::VectorXd> xs(x_in, nx());
    Eigen::Map<Eigen::VectorXd> xd(xdot, nx());
    xd.head(nv) = xs.tail(nv);
    if (model == nullptr) {
      xd.tail(nv) = u;
    } else {
      xd.tail(nv) =
          dynamics::hybrid_dynamics(*model, *ws, *split, xs.head(nv), xs.tail(nv), u, wrenches);
    }
  }

  // d qdd / d (q, qd, u) at x into ws, once per state: CVODES asks for the Jacobian and the
  // sensitivity right-hand side at the same states.
  void update_derivatives(const double* x_in) {
    const Eigen::Map<const Eigen::VectorXd> xs(x_in, nx());
    if (derivatives_valid && xs == x_derivatives) return;
    dynamics::hybrid_dynamics_derivatives(*model, *ws, *split, xs.head(nv), xs.tail(nv), u,
                                          wrenches);
    x_derivatives = xs;
    derivatives_valid = true;
  }

  // CVODES callbacks: a positive return asks CVODES to retry with a smaller step.
  static int rhs_callback(sunrealtype, N_Vector y_in, N_Vector ydot, void* data) {
    auto& self = *static_cast<Impl*>(data);
    self.rhs(N_VGetArrayPointer(y_in), N_VGetArrayPointer(ydot));
    return Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(ydot), self.nx()).allFinite() ? 0
                                                                                              : 1;
  }

  // f_x = [[0, I], [d qdd / d q, d qdd / d qd]], column-major like SUNDIALS' dense matrix.
  static int jacobian_callback(sunrealtype, N_Vector y_in, N_Vector, SUNMatrix J, void* data,
                               N_Vector, N_Vector, N_Vector) {
    auto& self = *static_cast<Impl*>(data);
    const int n = self.nv;
    Eigen::Map<Eigen::MatrixXd> Jm(SUNDenseMatrix_Data(J), self.nx(), self.nx());
    Jm.setZero();
    Jm.topRightCorner(n, n).setIdentity();
    if (self.model != nullptr) {
      self.update_derivatives(N_VGetArrayPointer(y_in));
      Jm.bottomLeftCorner(n, n) = self.ws->dqdd_dq;
      Jm.bottomRightCorner(n, n) = self.ws->dqdd_dqd;
    }
    return Jm.allFinite() ? 0 : 1;
  }

  // s_j' = f_x s_j + f_u e_(j - nx), the last term for the control sensitivities only.
  static int sensitivity_callback(int ns, sunrealtype, N_Vector y_in, N_Vector, N_Vector* s,
                                  N_Vector* sdot, void* data, N_Vector, N_Vector) {
    auto& self = *static_cast<Impl*>(data);
    const int n = self.nv, nx = self.nx();
    if (self.model != nullptr) self.update_derivatives(N_VGetArrayPointer(y_in));
    bool finite = true;
    for (int j = 0; j < ns; ++j) {
      const Eigen::Map<const Eigen::VectorXd> sj(N_VGetArrayPointer(s[j]), nx);
      Eigen::Map<Eigen::VectorXd> dj(N_VGetArrayPointer(sdot[j]), nx);
      dj.head(n) = sj.tail(n);
      auto acceleration = dj.tail(n);
      if (self.model == nullptr) {
        acceleration.setZero();
        if (j >= nx) acceleration[j - nx] = 1.0;
      } else {
        acceleration.noalias() = self.ws->dqdd_dq * sj.head(n);
        acceleration.noalias() += self.ws->dqdd_dqd * sj.tail(n);
        if (j >= nx) acceleration += self.ws->dqdd_du.col(j - nx);
      }
      finite = finite && acceleration.allFinite();
    }
    return finite ? 0 : 1;
  }

  // Keeps CVODES' error text for message() instead of printing it; warnings are dropped.
  static void error_callback(int code, const char*, const char* function, char* text, void* data) {
    if (code >= 0) return;
    auto& self = *static_cast<Impl*>(data);
    std::snprintf(self.message.data(), self.message.size(), "CVODES %s (flag %d): %s", function,
                  code, text);
  }
};

namespace {

void check(int flag, const char* call) {
  if (flag < 0) {
    throw Error(std::string("shooting integrator: ") + call + " failed with flag " +
                std::to_string(flag));
  }
}

template <typename T>
T check(T object, const char* call) {
  if (object == nullptr) throw Error(std::string("shooting integrator: ") + call + " failed");
  return object;
}

}  // namespace

void ShootingIntegrator::Impl::setup() {
  settings.validate();
  u = Eigen::VectorXd::Zero(nv);
  x_derivatives = Eigen::VectorXd::Zero(nx());
  x = dx_dh = Eigen::VectorXd::Zero(nx());
  dx_dx0 = Eigen::MatrixXd::Identity(nx(), nx());
  dx_du = Eigen::MatrixXd::Zero(nx(), nv);
  if (model != nullptr) ws = std::make_unique<dynamics::Workspace>(*model);

  check(SUNContext_Create(nullptr, &context), "SUNContext_Create");
  y = check(N_VNew_Serial(nx(), context), "N_VNew_Serial");
  N_VConst(0.0, y);
  if (settings.sensitivities) {
    yS = check(N_VCloneVectorArray(ns(), y), "N_VCloneVectorArray");
    for (int j = 0; j < ns(); ++j) N_VConst(0.0, yS[j]);
  }
  jacobian = check(SUNDenseMatrix(nx(), nx(), context), "SUNDenseMatrix");
  linear_solver = check(SUNLinSol_Dense(y, jacobian, context), "SUNLinSol_Dense");
  cvode = check(CVodeCreate(settings.method == LinearMultistep::kBdf ? CV_BDF : CV_ADAMS, context),
                "CVodeCreate");
  check(CVodeSetErrHandlerFn(cvode, error_callback, this), "CVodeSetErrHandlerFn");
  check(CVodeInit(cvode, rhs_callback, 0.0, y), "CVodeInit");
  // User data before the linear solver and the sensitivities: both take it when attached.
  check(CVodeSetUserData(cvode, this), "CVodeSetUserData");
  check(CVodeSStolerances(cvode, settings.rtol, settings.atol), "CVodeSStolerances");
  check(CVodeSetMaxNumSteps(cvode, settings.max_steps), "CVodeSetMaxNumSteps");
  check(CVodeSetLinearSolver(cvode, linear_solver, jacobian), "CVodeSetLinearSolver");
  check(CVodeSetJacFn(cvode, jacobian_callback), "CVodeSetJacFn");
  if (!settings.sensitivities) return;
  check(CVodeSensInit(cvode, ns(), corrector(), sensitivity_callback, yS), "CVodeSensInit");
  std::vector<double> abstol(static_cast<size_t>(ns()), settings.atol);  // CVODES copies it
  check(CVodeSensSStolerances(cvode, settings.rtol, abstol.data()), "CVodeSensSStolerances");
  check(CVodeSetSensErrCon(cvode, settings.sensitivity_error_control ? SUNTRUE : SUNFALSE),
        "CVodeSetSensErrCon");
}

ShootingIntegrator::ShootingIntegrator(int nv, const ShootingSettings& settings)
    : impl_(std::make_unique<Impl>()) {
  if (nv < 1) throw Error("shooting integrator: nv is " + std::to_string(nv) + ", expected >= 1");
  impl_->nv = nv;
  impl_->settings = settings;
  impl_->setup();
}

ShootingIntegrator::ShootingIntegrator(std::shared_ptr<const dynamics::Model> model,
                                       dynamics::HybridSplit split,
                                       const ShootingSettings& settings)
    : impl_(std::make_unique<Impl>()) {
  if (model == nullptr) throw Error("shooting integrator: no model");
  if (split.nv() != model->nv()) {
    throw Error("shooting integrator: the split has " + std::to_string(split.nv()) +
                " joints, model '" + model->name() + "' " + std::to_string(model->nv()));
  }
  impl_->nv = model->nv();
  impl_->settings = settings;
  impl_->model = std::move(model);
  impl_->split.emplace(std::move(split));
  impl_->setup();
}

ShootingIntegrator::~ShootingIntegrator() = default;
ShootingIntegrator::ShootingIntegrator(ShootingIntegrator&&) noexcept = default;
ShootingIntegrator& ShootingIntegrator::operator=(ShootingIntegrator&&) noexcept = default;

int ShootingIntegrator::nv() const {
  return impl_->nv;
}

ShootingStatus ShootingIntegrator::integrate(const Eigen::Ref<const Eigen::VectorXd>& x0,
                                             const Eigen::Ref<const Eigen::VectorXd>& u, double h,
                                             std::span<const dynamics::FrameWrench> wrenches) {
  Impl& s = *impl_;
  s.message[0] = '\0';
  s.integrated = false;
  if (x0.size() != s.nx() || u.size() != s.nv) {
    std::snprintf(s.message.data(), s.message.size(),
                  "shooting integrator: x0 has size %ld and u %ld, expected %d and %d",
                  static_cast<long>(x0.size()), static_cast<long>(u.size()), s.nx(), s.nv);
    return ShootingStatus::kInvalidInput;
  }
  if (!x0.allFinite() || !u.allFinite() || !std::isfinite(h) || h < 0.0) {
    std::snprintf(s.message.data(), s.message.size(),
                  "shooting integrator: x0 and u must be finite and h finite and >= 0 (h = %g)", h);
    return ShootingStatus::kInvalidInput;
  }
  if (!wrenches.empty() && s.model == nullptr) {
    std::snprintf(s.message.data(), s.message.size(),
                  "shooting integrator: the integrator chain takes no wrenches");
    return ShootingStatus::kInvalidInput;
  }
  s.u = u;
  s.wrenches = wrenches;
  s.derivatives_valid = false;  // they were for another control or other wrenches
  if (h == 0.0) {
    s.x = x0;
    s.dx_dx0.setIdentity();
    s.dx_du.setZero();
    s.rhs(s.x.data(), s.dx_dh.data());
    return ShootingStatus::kSuccess;
  }
  Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(s.y), s.nx()) = x0;
  for (int j = 0; s.settings.sensitivities && j < s.ns(); ++j) {
    Eigen::Map<Eigen::VectorXd> sj(N_VGetArrayPointer(s.yS[j]), s.nx());
    sj.setZero();
    if (j < s.nx()) sj[j] = 1.0;
  }
  s.integrated = true;
  // The stop time makes CVODES step exactly to h instead of interpolating past it.
  int flag = CVodeReInit(s.cvode, 0.0, s.y);
  if (flag >= 0 && s.settings.sensitivities) flag = CVodeSensReInit(s.cvode, s.corrector(), s.yS);
  if (flag >= 0) flag = CVodeSetStopTime(s.cvode, h);
  sunrealtype t = 0.0;
  if (flag >= 0) flag = CVode(s.cvode, h, s.y, &t, CV_NORMAL);
  if (flag >= 0 && s.settings.sensitivities) flag = CVodeGetSens(s.cvode, &t, s.yS);
  if (flag < 0) return s.failed(flag);
  s.x = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(s.y), s.nx());
  for (int j = 0; s.settings.sensitivities && j < s.ns(); ++j) {
    const Eigen::Map<const Eigen::VectorXd> sj(N_VGetArrayPointer(s.yS[j]), s.nx());
    if (j < s.nx())
      s.dx_dx0.col(j) = sj;
    else
      s.dx_du.col(j - s.nx()) = sj;
  }
  s.rhs(s.x.data(), s.dx_dh.data());
  return ShootingStatus::kSuccess;
}

const Eigen::VectorXd& ShootingIntegrator::x() const {
  return impl_->x;
}
const Eigen::MatrixXd& ShootingIntegrator::dx_dx0() const {
  return impl_->dx_dx0;
}
const Eigen::MatrixXd& ShootingIntegrator::dx_du() const {
  return impl_->dx_du;
}
const Eigen::VectorXd& ShootingIntegrator::dx_dh() const {
  return impl_->dx_dh;
}
const char* ShootingIntegrator::message() const {
  return impl_->message.data();
}

ShootingIntegrator::Statistics ShootingIntegrator::statistics() const {
  Statistics out;
  if (!impl_->integrated) return out;
  CVodeGetNumSteps(impl_->cvode, &out.steps);
  CVodeGetNumRhsEvals(impl_->cvode, &out.rhs_evaluations);
  if (impl_->settings.sensitivities)
    CVodeGetSensNumRhsEvals(impl_->cvode, &out.sensitivity_rhs_evaluations);
  CVodeGetNumJacEvals(impl_->cvode, &out.jacobian_evaluations);
  return out;
}

}  // namespace tandem::planner
