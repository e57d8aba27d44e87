#pragma once
// The continuous version of the paper's Algorithms 2-4 (Section VI, eq. 48):
//   dP/dt = -beta grad_T Phi(P),
// integrated in x-coordinates (stacked contact-frame force components) as
//   dx/dt = -beta d(x),   d(x) = gfo::newton_direction(x)  (grad_T Phi at P(x), eqs. 29, 37),
// with SUNDIALS CVODE. Along the solution h(P) = pi(P^-1) moves on a straight line in T:
//   h(P(t)) = e^{-beta t} (h(P0) - pi(C)) + pi(C)   (eq. 49),
// so P(t) reaches the optimum P* = h^-1(pi(C)) exponentially with rate beta (eq. 50).
//
// Time is "flow time": dimensionless, and beta is in 1/(flow time). x is in N (forces) and N m
// (the torsional moment of a soft contact), like gfo::Workspace::forces().
//
// SUNDIALS stays behind the Impl pointer: no SUNDIALS header may appear here (heavy dependencies
// stay in leaf targets).

#include "handrig/gfo/formulation.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>

namespace handrig::gfo_flow {

/// CVODE's linear multistep family. Both use a Newton iteration with a dense direct solver and a
/// difference-quotient Jacobian. The flow is not stiff (near P* its linearization is -beta on T),
/// so Adams takes larger steps at high accuracy; BDF is the robust default.
enum class Method : std::uint8_t {
  bdf,
  adams,
};
std::string_view to_string(Method method);

struct FlowSettings {
  Method method{Method::bdf};
  /// CVODE's relative tolerance (dimensionless).
  double relative_tolerance{1e-10};
  /// CVODE's absolute tolerance on every component of x [N or N m].
  double absolute_tolerance{1e-12};
  /// Maximum number of internal steps between two consecutive output times (CVODE's mxstep).
  long max_steps{20000};
};

enum class FlowError : std::uint8_t {
  none,
  /// Bad arguments: wrong size of x0, beta not positive and finite, negative or decreasing times,
  /// a trajectory matrix of the wrong shape, or settings CVODE rejected at construction.
  invalid_argument,
  /// x0 is not strictly admissible: P(x0) is not positive definite (G x0 = w is not checked; the
  /// flow keeps whatever wrench x0 exerts).
  not_admissible,
  /// CVODE could not be created or set up (memory, linear solver).
  setup_failed,
  /// CVODE failed during the integration; see FlowStatus::cvode_flag.
  integration_failed,
  /// The observer asked to stop.
  stopped,
};
std::string_view to_string(FlowError error);

/// The outcome of an integration. On CVODE failures, `cvode_flag` is CVODE's return value,
/// `cvode_flag_name` its CVodeGetReturnFlagName and `message` the last message CVODE reported.
struct FlowStatus {
  FlowError error{FlowError::none};
  int cvode_flag{0};
  std::string cvode_flag_name;
  std::string message;
  /// The last flow time the state was reported at (or reached, on failure).
  double t_reached{0.0};
  explicit operator bool() const { return error == FlowError::none; }
};

/// Counters of the last integrate() call (CVODE's own counters, reset by every integration).
struct FlowStats {
  long steps{0};
  /// Right-hand-side evaluations by the integrator proper.
  long rhs_evaluations{0};
  /// Right-hand-side evaluations spent on difference-quotient Jacobians.
  long jacobian_rhs_evaluations{0};
  long jacobian_evaluations{0};
  long error_test_failures{0};
  long nonlinear_convergence_failures{0};
  /// Right-hand-side calls at a state outside the cones (P not positive definite), which CVODE
  /// recovered from by retrying with a smaller step.
  long rhs_outside_cone{0};
  /// Last internal step size [flow time] and method order.
  double last_step{0.0};
  int last_order{0};
};

/// Called with each requested output time t and the state x(t); return false to stop.
using Observer = std::function<bool(double t, const Eigen::Ref<const Eigen::VectorXd>& x)>;

/// The flow (48) of one Formulation's sizes. Construction creates all CVODE objects (allocates);
/// the Formulation is referenced, must outlive the flow and may be update()d between
/// integrations (its layout is fixed, so the sizes stay valid).
class ContinuousFlow {
 public:
  explicit ContinuousFlow(const gfo::Formulation& formulation, const FlowSettings& settings = {});
  ~ContinuousFlow();
  // CVODE holds a pointer to the Impl as its user data; the Impl never moves, so moving the
  // handle is safe.
  ContinuousFlow(ContinuousFlow&&) noexcept;
  ContinuousFlow& operator=(ContinuousFlow&&) noexcept;
  ContinuousFlow(const ContinuousFlow&) = delete;
  ContinuousFlow& operator=(const ContinuousFlow&) = delete;

  /// Integrates dx/dt = -beta d(x) from x(0) = x0 [N, N m] and calls `observer` at every time in
  /// `times` [flow time; non-decreasing, >= 0; 0 reports x0]. beta [1/flow time] > 0.
  FlowStatus integrate(const Eigen::Ref<const Eigen::VectorXd>& x0, double beta,
                       std::span<const double> times, const Observer& observer);

  /// As above, writing x(times[k]) into column k of `trajectory` (force_dim x times.size(),
  /// sized by the caller).
  FlowStatus integrate(const Eigen::Ref<const Eigen::VectorXd>& x0, double beta,
                       std::span<const double> times, Eigen::Ref<Eigen::MatrixXd> trajectory);

  /// Counters of the last integration.
  const FlowStats& stats() const;
  const FlowSettings& settings() const;
  /// Non-empty (error != None) when construction failed; integrate() then returns it.
  const FlowStatus& setup_status() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// --- The map h of Section VI, for analysis and tests (these allocate; not for the cyclic path).
// T is the subspace of the problem's matrices orthogonal, in the (weighted) trace inner product
// of Formulation::trace_inner, to every constraint matrix (the B_i and, in BHM, the structure
// constraints): the allowable velocities of (19). "The problem's matrices" are the span of the
// A_j; for HHM soft contacts that is the real embedding of the Hermitian 2x2 blocks, not all
// symmetric 4x4 blocks, so the projection first projects onto that span.

/// pi(X): the Euclidean (trace inner product) projection of a flat block matrix X onto T.
void project_onto_tangent(const gfo::Formulation& formulation,
                          const Eigen::Ref<const Eigen::VectorXd>& x_flat,
                          Eigen::Ref<Eigen::VectorXd> projected_flat);

/// h(P) = pi(P^-1) for a flat block-diagonal P [N] (result in 1/N). P^-1 is formed block by block.
/// Returns false, leaving `h_flat` unspecified, when P is not positive definite.
bool h_of(const gfo::Formulation& formulation, const Eigen::Ref<const Eigen::VectorXd>& p_flat,
          Eigen::Ref<Eigen::VectorXd> h_flat);

/// pi(C) [1/N]: the fixed point of h along the flow, h(P*) (eq. 46).
void projected_cost(const gfo::Formulation& formulation, Eigen::Ref<Eigen::VectorXd> pi_c_flat);

/// The trace norm ||X|| = <X, X>^1/2 of a flat block matrix.
double trace_norm(const gfo::Formulation& formulation, const Eigen::Ref<const Eigen::VectorXd>& x_flat);

}  // namespace handrig::gfo_flow
