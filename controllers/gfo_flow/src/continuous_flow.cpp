#include "handrig/gfo_flow/continuous_flow.hpp"

#include "handrig/gfo/solver.hpp"

#include "handrig/sundials/handles.hpp"

#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cmath>
#include <cstdlib>
#include <exception>

namespace handrig::gfo_flow {

std::string_view to_string(Method method) { return method == Method::bdf ? "bdf" : "adams"; }

std::string_view to_string(FlowError error) {
  switch (error) {
    case FlowError::none: return "none";
    case FlowError::invalid_argument: return "invalid_argument";
    case FlowError::not_admissible: return "not_admissible";
    case FlowError::setup_failed: return "setup_failed";
    case FlowError::integration_failed: return "integration_failed";
    case FlowError::stopped: return "stopped";
  }
  return "unknown";
}

namespace {

using sundials::ContextPtr;
using sundials::CvodePtr;
using sundials::LinearSolverPtr;
using sundials::MatrixPtr;
using sundials::VectorPtr;

// CVodeGetReturnFlagName returns a malloc'd string in SUNDIALS 6; copy it and free it.
std::string flag_name(int flag) {
  char* name = CVodeGetReturnFlagName(flag);
  if (name == nullptr) return {};
  std::string copy{name};
  std::free(name);
  return copy;
}

}  // namespace

struct ContinuousFlow::Impl {
  const gfo::Formulation* formulation;
  FlowSettings settings;
  gfo::Workspace workspace;
  Eigen::VectorXd direction;
  double beta{1.0};
  FlowStats stats{};
  FlowStatus setup{};
  std::string last_message;
  // Declaration order is destruction order reversed: the context is created first and must
  // outlive every object made with it, so it is declared first.
  ContextPtr context;
  VectorPtr state;
  MatrixPtr jacobian;
  LinearSolverPtr linear_solver;
  CvodePtr cvode;

  Impl(const gfo::Formulation& f, const FlowSettings& s)
      : formulation{&f},
        settings{s},
        workspace{f},
        direction{Eigen::VectorXd::Zero(f.force_dim())} {}

  FlowStatus failure(FlowError error, int flag, std::string_view what) const {
    FlowStatus status;
    status.error = error;
    status.cvode_flag = flag;
    if (flag != 0) status.cvode_flag_name = flag_name(flag);
    status.message = std::string{what};
    if (!last_message.empty()) status.message += ": " + last_message;
    return status;
  }

  // dx/dt = -beta d(x). A state outside the cones (a trial step or a difference-quotient
  // perturbation that left the domain) is a recoverable failure (> 0): CVODE retries with a
  // smaller step instead of giving up, and the true solution never leaves the domain.
  static int right_hand_side(sunrealtype, N_Vector y, N_Vector ydot, void* user_data) {
    auto* self = static_cast<Impl*>(user_data);
    try {
      const Eigen::Index n = self->formulation->force_dim();
      const Eigen::Map<const Eigen::VectorXd> x{N_VGetArrayPointer(y), n};
      Eigen::Map<Eigen::VectorXd> dx{N_VGetArrayPointer(ydot), n};
      if (!x.allFinite() ||
          !gfo::newton_direction(*self->formulation, self->workspace, x, self->direction) ||
          !self->direction.allFinite()) {
        ++self->stats.rhs_outside_cone;
        return 1;
      }
      dx = -self->beta * self->direction;
      return 0;
    } catch (...) {
      // Exceptions must not unwind through CVODE's C frames; this one is unrecoverable.
      return -1;
    }
  }

  // CVODE's messages go to the status, not to stderr.
  static void error_handler(int, const char* module, const char* function, char* message,
                            void* user_data) {
    auto* self = static_cast<Impl*>(user_data);
    try {
      self->last_message = std::string{module ? module : ""} + "::" +
                           std::string{function ? function : ""} + ": " +
                           std::string{message ? message : ""};
    } catch (...) {
      // Out of memory while recording a message: keep the previous one.
    }
  }

  void create() {
    const sunindextype n = formulation->force_dim();
    SUNContext raw_context{nullptr};
    if (SUNContext_Create(nullptr, &raw_context) != 0 || raw_context == nullptr) {
      setup = failure(FlowError::setup_failed, 0, "SUNContext_Create failed");
      return;
    }
    context.reset(raw_context);
    state.reset(N_VNew_Serial(n, context.get()));
    jacobian.reset(SUNDenseMatrix(n, n, context.get()));
    if (!state || !jacobian) {
      setup = failure(FlowError::setup_failed, 0, "cannot allocate the state vector or matrix");
      return;
    }
    linear_solver.reset(SUNLinSol_Dense(state.get(), jacobian.get(), context.get()));
    cvode.reset(CVodeCreate(settings.method == Method::bdf ? CV_BDF : CV_ADAMS, context.get()));
    if (!linear_solver || !cvode) {
      setup = failure(FlowError::setup_failed, 0, "cannot create CVODE or its linear solver");
      return;
    }
    void* memory = cvode.get();
    int flag = CVodeSetErrHandlerFn(memory, &Impl::error_handler, this);
    if (flag == CV_SUCCESS) {
      // CVodeInit needs a state to size itself; integrate() re-initializes from x0.
      N_VConst(0.0, state.get());
      flag = CVodeInit(memory, &Impl::right_hand_side, 0.0, state.get());
    }
    if (flag == CV_SUCCESS) flag = CVodeSetUserData(memory, this);
    if (flag != CV_SUCCESS) {
      setup = failure(FlowError::setup_failed, flag, "CVodeInit failed");
      return;
    }
    flag = CVodeSStolerances(memory, settings.relative_tolerance, settings.absolute_tolerance);
    if (flag == CV_SUCCESS) flag = CVodeSetMaxNumSteps(memory, settings.max_steps);
    if (flag != CV_SUCCESS) {
      setup = failure(FlowError::invalid_argument, flag, "CVODE rejected the settings");
      return;
    }
    flag = CVodeSetLinearSolver(memory, linear_solver.get(), jacobian.get());
    if (flag != CVLS_SUCCESS) {
      setup = failure(FlowError::setup_failed, flag, "CVodeSetLinearSolver failed");
      return;
    }
  }

  void collect_stats() {
    void* memory = cvode.get();
    long value{0};
    if (CVodeGetNumSteps(memory, &value) == CV_SUCCESS) stats.steps = value;
    if (CVodeGetNumRhsEvals(memory, &value) == CV_SUCCESS) stats.rhs_evaluations = value;
    if (CVodeGetNumLinRhsEvals(memory, &value) == CVLS_SUCCESS) stats.jacobian_rhs_evaluations = value;
    if (CVodeGetNumJacEvals(memory, &value) == CVLS_SUCCESS) stats.jacobian_evaluations = value;
    if (CVodeGetNumErrTestFails(memory, &value) == CV_SUCCESS) stats.error_test_failures = value;
    if (CVodeGetNumNonlinSolvConvFails(memory, &value) == CV_SUCCESS) {
      stats.nonlinear_convergence_failures = value;
    }
    sunrealtype step{0.0};
    if (CVodeGetLastStep(memory, &step) == CV_SUCCESS) stats.last_step = step;
    int order{0};
    if (CVodeGetLastOrder(memory, &order) == CV_SUCCESS) stats.last_order = order;
  }

  FlowStatus run(const Eigen::Ref<const Eigen::VectorXd>& x0, double beta_per_time,
                 std::span<const double> times, const Observer& observer) {
    if (setup.error != FlowError::none) return setup;
    stats = FlowStats{};
    last_message.clear();
    const Eigen::Index n = formulation->force_dim();
    if (x0.size() != n || !(beta_per_time > 0.0) || !std::isfinite(beta_per_time)) {
      return failure(FlowError::invalid_argument, 0, "x0 of the wrong size or beta not positive");
    }
    double previous{0.0};
    for (const double t : times) {
      if (!std::isfinite(t) || t < previous) {
        return failure(FlowError::invalid_argument, 0, "output times must be finite, >= 0 and non-decreasing");
      }
      previous = t;
    }
    beta = beta_per_time;
    // Check the start here: CVODE would report it only as a failed first right-hand side.
    if (!gfo::newton_direction(*formulation, workspace, x0, direction) || !direction.allFinite()) {
      return failure(FlowError::not_admissible, 0, "P(x0) is not positive definite");
    }
    Eigen::Map<Eigen::VectorXd> y{N_VGetArrayPointer(state.get()), n};
    y = x0;
    void* memory = cvode.get();
    const int init_flag = CVodeReInit(memory, 0.0, state.get());
    if (init_flag != CV_SUCCESS) return failure(FlowError::setup_failed, init_flag, "CVodeReInit failed");

    FlowStatus status;
    for (const double t_out : times) {
      if (t_out > 0.0) {
        sunrealtype t_returned{0.0};
        const int flag = CVode(memory, t_out, state.get(), &t_returned, CV_NORMAL);
        if (flag < 0) {
          collect_stats();
          status = failure(FlowError::integration_failed, flag, "CVode failed");
          status.t_reached = t_returned;
          return status;
        }
      }
      // t = 0 needs no step (CVODE refuses tout = t0): report x0 as it is.
      status.t_reached = t_out;
      const bool go_on = !observer || (t_out > 0.0 ? observer(t_out, y) : observer(t_out, x0));
      if (!go_on) {
        collect_stats();
        status.error = FlowError::stopped;
        return status;
      }
    }
    collect_stats();
    return status;
  }
};

ContinuousFlow::ContinuousFlow(const gfo::Formulation& formulation, const FlowSettings& settings)
    : impl_{std::make_unique<Impl>(formulation, settings)} {
  impl_->create();
}
ContinuousFlow::~ContinuousFlow() = default;
ContinuousFlow::ContinuousFlow(ContinuousFlow&&) noexcept = default;
ContinuousFlow& ContinuousFlow::operator=(ContinuousFlow&&) noexcept = default;

FlowStatus ContinuousFlow::integrate(const Eigen::Ref<const Eigen::VectorXd>& x0, double beta,
                                     std::span<const double> times, const Observer& observer) {
  return impl_->run(x0, beta, times, observer);
}

FlowStatus ContinuousFlow::integrate(const Eigen::Ref<const Eigen::VectorXd>& x0, double beta,
                                     std::span<const double> times,
                                     Eigen::Ref<Eigen::MatrixXd> trajectory) {
  if (trajectory.rows() != impl_->formulation->force_dim() ||
      trajectory.cols() != static_cast<Eigen::Index>(times.size())) {
    return impl_->failure(FlowError::invalid_argument, 0, "trajectory must be force_dim x times.size()");
  }
  Eigen::Index column{0};
  return impl_->run(x0, beta, times, [&](double, const Eigen::Ref<const Eigen::VectorXd>& x) {
    trajectory.col(column++) = x;
    return true;
  });
}

const FlowStats& ContinuousFlow::stats() const { return impl_->stats; }
const FlowSettings& ContinuousFlow::settings() const { return impl_->settings; }
const FlowStatus& ContinuousFlow::setup_status() const { return impl_->setup; }

}  // namespace handrig::gfo_flow
