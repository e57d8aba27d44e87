// Algorithm 5: the path-following interior-point method on the reduced max-det problem
// (40)-(42), min_y e^T y + log det P~(y)^-1 subject to F(y) >= 0, with F a diagonal LMI of the
// extra force inequalities b - a^T x(y) (trivial when there are none).
#include "workspace_data.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace handrig::gfo {

namespace {

// Newton steps per centring at most.
constexpr int kMaxNewtonSteps = 100;
/// The largest t a centring may start at when the Hessian of Psi cannot be factored at the
/// configured one (a start next to a limit): the t at which the solve stops, 1e11 at the
/// default tolerance, and one step of growth beyond.
constexpr double kLargestStartT = 1e12;

// Whether x is inside the domain of Psi: P(x) > 0 and every slack b - a^T x > 0. Evaluates x
// (without the Hessian) into w.
bool inside_domain(const Formulation& f, Workspace::Data& w, const Eigen::VectorXd& x) {
  return evaluate_all(f, w, x, false) && strictly_inside_inequalities(f, w, x);
}

// Psi(t, x + alpha dx) - Psi(t, x) in closed form, dx = w.newton_dir the Newton step of slope
// -decrement2, from the step's generalized eigenvalues nu (in `line`) and sigma_r = a_r^T dx / s_r:
//   -alpha decrement2 + t sum w (alpha nu - log(1 + alpha nu)) + sum (-alpha sigma - log(1 - alpha sigma)).
// Psi itself is about t Phi, 1e12 at t = 1e11, whose rounding (1e-4) is far above the decrease
// of a Newton step near the centre (1e-8 and less): the difference of two values of Psi cannot
// tell a good step from a bad one there, this sum can (each term is accurate to its own size).
// +infinity outside the domain.
double barrier_change(const Formulation& f, const Workspace::Data& w, const LineFunction& line,
                      double t, double decrement2, double alpha) {
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  if (!(alpha < line.max_step())) return kInfinity;
  double change = -alpha * decrement2 + t * line.value(alpha);
  for (const ForceInequality& inequality : w.inequalities) {
    const ContactBlock& block = f.blocks()[static_cast<std::size_t>(inequality.contact)];
    const double sigma = inequality.coefficients.head(block.force_dim).dot(
                             w.newton_dir.segment(block.x_offset, block.force_dim)) /
                         inequality_slack(f, inequality, w.x);
    const double z = -alpha * sigma;
    if (!(z > -1.0)) return kInfinity;
    change += z - std::log1p(z);
  }
  return change;
}

// The inequalities' multipliers for the certificate from the Newton step dx at x (Boyd and
// Vandenberghe, Sec. 11.3.4): lambda_r = (1 + a_r^T dx / s_r) / (t s_r), the linearization of
// 1 / (t s_r) at x + dx. With them the Newton equations of Psi read
// grad Phi + H dx + sum lambda_r a_r in the range of G^T, so the dual point they give is off P^-1
// by H dx alone: the cone part of the duality gap is about dx^T H dx / 2 <= decrement2 / (2 t).
// The plain 1 / (t s_r) leaves in it the centring error along a_r weighted by the barrier's
// curvature 1 / s_r^2, which is 1e22 at t = 1e11, and that put gaps of 3e-8 on centres that
// Newton's method had left at decrement2 = 3e-8. Negative estimates (far from the centre) are
// cut to zero: any lambda >= 0 gives a valid bound.
void set_inequality_multipliers(const Formulation& f, Workspace::Data& w, double t) {
  int r = 0;
  for (const ForceInequality& inequality : w.inequalities) {
    const ContactBlock& block = f.blocks()[static_cast<std::size_t>(inequality.contact)];
    const double slack = inequality_slack(f, inequality, w.x);
    const double sigma = inequality.coefficients.head(block.force_dim).dot(
                             w.newton_dir.segment(block.x_offset, block.force_dim)) / slack;
    w.inequality_multipliers(r++) = std::max(0.0, (1.0 + sigma) / (t * slack));
  }
}

// Gradient and Hessian of Psi in y, into w.y_grad and w.y_hessian (x already evaluated).
void barrier_derivatives(const Formulation& f, Workspace::Data& w, double t) {
  const int q = f.force_dim() - f.wrench_rank();
  auto V = w.q_full.rightCols(q);
  Eigen::VectorXd& g_x = w.euclid_dir;
  int index = 0;
  for (const ContactBlock& block : f.blocks()) {
    const int l = block.force_dim;
    Eigen::Matrix4d h = Eigen::Matrix4d::Zero();
    h.topLeftCorner(l, l) = t * Eigen::Map<const Eigen::MatrixXd>(w.hessian.data() + 16 * index, l, l);
    g_x.segment(block.x_offset, l) = t * w.gradient.segment(block.x_offset, l);
    for (const ForceInequality& inequality : w.inequalities) {
      if (inequality.contact != index) continue;
      const double slack = inequality_slack(f, inequality, w.x);
      const Eigen::Vector4d a = inequality.coefficients;
      h.noalias() += a * a.transpose() / (slack * slack);
      g_x.segment(block.x_offset, l) += a.head(l) / slack;
    }
    w.hv.block(block.x_offset, 0, l, q).noalias() = h.topLeftCorner(l, l) * V.middleRows(block.x_offset, l);
    ++index;
  }
  w.y_hessian.topLeftCorner(q, q).noalias() = V.transpose() * w.hv.leftCols(q);
  w.y_grad.head(q).noalias() = V.transpose() * g_x;
}

// The certificate of a centre from its Newton step dx (in w.x_trial): the wrench multipliers of
// the Newton equations, grad Phi + H dx + sum lambda_r a_r = G~^T beta, read off by projecting
// the left side onto the rows of G~, which are orthonormal in the metric M of the B_i
// (G~ M^-1 G~^T = I): beta = G~ M^-1 (grad Phi + H dx + sum lambda_r a_r). duality_gap() instead
// fits beta in the metric of H^-1, through Gamma = G~ H^-1 G~^T, which is ill-conditioned where
// the forces span many orders (0.38 N to 3.6e6 N in newton-recursive-false-optimal-163x, whose
// centre it left at a gap of 4.6e-9 and this projection certifies at 3.9e-10): its beta is then
// off by more than the centre is. Both are valid dual points; the solve takes the smaller
// gap. Needs w.x evaluated with its Hessian and its gradient unmodified.
double newton_step_gap(const Formulation& f, Workspace::Data& w) {
  Eigen::Matrix<double, 6, 1> beta = Eigen::Matrix<double, 6, 1>::Zero();
  int index = 0;
  for (const ContactBlock& block : f.blocks()) {
    const int l = block.force_dim;
    Eigen::Vector4d r = Eigen::Vector4d::Zero();
    r.head(l) = w.gradient.segment(block.x_offset, l);
    r.head(l).noalias() += Eigen::Map<const Eigen::MatrixXd>(w.hessian.data() + 16 * index, l, l) *
                           w.x_trial.segment(block.x_offset, l);
    for (int k = 0; k < w.ineq_count(); ++k) {
      const ForceInequality& inequality = w.inequalities[static_cast<std::size_t>(k)];
      if (inequality.contact == index) r += w.inequality_multipliers(k) * inequality.coefficients;
    }
    Eigen::Vector4d m_r = Eigen::Vector4d::Zero();
    m_r.head(l).noalias() = block.metric_inverse.topLeftCorner(l, l) * r.head(l);
    beta.noalias() += f.wrench_rows().middleCols(block.x_offset, l) * m_r.head(l);
    ++index;
  }
  w.multipliers = beta;
  return gap_at_multipliers(f, w);
}

}  // namespace

SolveResult run_interior_point(const Formulation& f, const SolverSettings& s, Workspace::Data& w) {
  SolveResult result;
  result.algorithm = Algorithm::interior_point;
  const int q = f.force_dim() - f.wrench_rank();
  // The initial point may come from a warm start: the reduced basis is recomputed either way.
  compute_reduced_basis(f, w);
  auto y = w.y.head(q);
  // Products take plain operands only: an expression operand becomes a heap temporary.
  w.x_scratch = w.x - w.x0;
  y.noalias() = w.q_full.rightCols(q).transpose() * w.x_scratch;
  double t = s.barrier_t0;
  const double inequality_count = static_cast<double>(w.inequalities.size());
  auto fail = [&](SolveReason reason, int iterations) {
    result.status = SolveStatus::numerical_failure;
    result.reason = reason;
    result.iterations = iterations;
    return result;
  };
  if (!evaluate_all(f, w, w.x, true)) return fail(SolveReason::singular_system, 0);
  int uncertified = 0;
  double phi_previous = w.phi;
  for (int outer = 0; outer < s.max_iterations; ++outer) {
    w.y_trial.head(q) = y;  // y at the start of this centring
    double last_step = 0.0;
    LineFunction line{&w.eig_values, &w.eig_weights, f.eigen_count(), 0.0};
    // Newton's method on Psi(t, .) from y; w.newton_dir ends as the Newton step at the final y
    // (the certificate's multipliers come from it).
    double previous_full_step = std::numeric_limits<double>::infinity();  // decrement2 before a full step
    for (int inner = 0;; ++inner) {
      if (!evaluate_all(f, w, w.x, true) || !strictly_inside_inequalities(f, w, w.x)) {
        return fail(SolveReason::line_search_failed, outer);
      }
      barrier_derivatives(f, w, t);
      auto step = w.y_step.head(q);
      step = -w.y_grad.head(q);
      Eigen::Ref<Eigen::MatrixXd> factored(w.y_hessian.topLeftCorner(q, q));  // in place
      const Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(factored);
      if (llt.info() != Eigen::Success) {
        // A start next to a limit (a warm start from an optimum on it: slack 1e-11 N) makes the
        // barrier's curvature 1 / slack^2 (1e22) swamp t Phi's at a small t, and the Hessian
        // of Psi is singular to working precision. A larger t is the centre path's own remedy:
        // the start is as near the optimum as that t's centre, so the path is entered there.
        if (outer == 0 && inner == 0 && t < kLargestStartT) {
          t *= s.barrier_growth;
          --inner;
          continue;
        }
        return fail(SolveReason::singular_system, outer);
      }
      llt.solveInPlace(step);
      w.newton_dir.noalias() = w.q_full.rightCols(q) * step;  // the step in x
      // Newton decrement of Psi = t phi is sqrt(t) times that of phi: centre to d2 < tolerance.
      const double decrement2 = -w.y_grad.head(q).dot(step);
      if (decrement2 < t * s.tolerance * s.tolerance || inner == kMaxNewtonSteps) break;
      // The rounding floor of the centring: near a limit x can only move in steps of its own
      // rounding, which changes the slack s (1e-11 N at t = 1e11) by a relative 1e-4 and the
      // barrier's gradient a / s with it. Newton's decrement stalls there, at about
      // (eps lambda N t)^2 (1.4e-9 at t = 1e11 on the paper's grasp), above t tolerance^2; a full
      // step from decrement2 < 1e-6 that does not reduce it fourfold (in exact arithmetic it
      // squares it) has met that floor, and the centre is as close as double precision puts it.
      // The certificate's multipliers do not need more (set_inequality_multipliers).
      if (previous_full_step < 1e-6 && decrement2 > 0.25 * previous_full_step) break;
      // Backtracking on the closed-form change of Psi (P is still evaluated at x here).
      compute_step_eigenvalues(f, w, w.newton_dir);
      double alpha = 1.0;
      bool accepted = false;
      for (int halving = 0; halving < 60; ++halving) {
        if (barrier_change(f, w, line, t, decrement2, alpha) <= -0.25 * alpha * decrement2) {
          w.x_scratch = w.x + alpha * w.newton_dir;
          // The closed form decides the domain too; rounding at its edge is caught here.
          if (inside_domain(f, w, w.x_scratch)) {
            accepted = true;
            break;
          }
        }
        alpha *= 0.5;
      }
      if (!accepted) break;  // at the numerical floor of Psi: x and its Newton step unchanged
      // A step below the rounding of x leaves x, and so its Newton step, as they were.
      if (w.x_scratch == w.x) break;
      previous_full_step = alpha == 1.0 ? decrement2 : std::numeric_limits<double>::infinity();
      y += alpha * step;
      ++result.inner_iterations;
      w.x = w.x_scratch;
      last_step = alpha;
    }
    set_inequality_multipliers(f, w, t);
    w.x_trial = w.newton_dir;  // the centre's Newton step, for its certificate
    // w.P may hold a rejected trial point: x is evaluated again.
    if (!evaluate_all(f, w, w.x, true) || !compute_newton_direction(f, w)) {
      return fail(SolveReason::singular_system, outer);
    }
    const double moved = (y - w.y_trial.head(q)).norm();
    // Tr((P(k+1) - P(k))^2) between centres: P is linear in x and x - x' = V (y - y').
    w.y_step.head(q) = y - w.y_trial.head(q);
    w.x_scratch.noalias() = w.q_full.rightCols(q) * w.y_step.head(q);
    f.matrix_of_forces(w.x_scratch, w.flat_scratch);
    const double delta_p2 = f.trace_inner(w.flat_scratch, w.flat_scratch);
    w.push_history({w.phi, last_step, delta_p2, w.decrement});
    const double change = w.phi - phi_previous;
    bool done = false;
    if (s.stopping == StoppingRule::paper) {
      done = outer > 0 && std::abs(change) < 1.0 &&
             std::abs(change / (phi_previous != 0.0 ? phi_previous : 1.0)) < 2.0;
    } else {
      // Step 2 of Algorithm 5: the centre stopped moving, and the barrier's duality gap m / t
      // is below the tolerance.
      done = moved < 1e-9 * (1.0 + y.norm()) && inequality_count / t < s.tolerance;
    }
    phi_previous = w.phi;
    if (done) {
      // The centre is optimal only if the dual point built from it proves it (with the
      // inequalities' multipliers from the last Newton step); a centre that stopped moving
      // unproven twice is stuck at the numerical floor.
      const double step_gap = newton_step_gap(f, w);
      result.duality_gap = std::min(step_gap, duality_gap(f, w));
      if (gap_certifies(f, s, w, result.duality_gap)) {
        result.status = SolveStatus::optimal;
        result.iterations = outer + 1;
        return result;
      }
      if (++uncertified >= 2) return fail(SolveReason::not_certified, outer + 1);
    }
    t *= s.barrier_growth;
  }
  result.status = SolveStatus::max_iterations;
  result.reason = SolveReason::iteration_limit;
  result.iterations = s.max_iterations;
  result.duality_gap = duality_gap(f, w);
  return result;
}

}  // namespace handrig::gfo
