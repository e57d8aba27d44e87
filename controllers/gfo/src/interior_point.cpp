// Algorithm 5: the path-following interior-point method on the reduced max-det problem
// (40)-(42), min_y e^T y + log det P~(y)^-1 subject to F(y) >= 0, with F a diagonal LMI of the
// extra force inequalities b - a^T x(y) (trivial when there are none).
#include "workspace_data.hpp"

#include <algorithm>
#include <cmath>

namespace handrig::gfo {

namespace {

// Psi(t, y) = t phi(x(y)) - sum log(b - a^T x(y)); false outside the domain.
bool barrier_value(const Formulation& f, Workspace::Data& w, const Eigen::VectorXd& x, double t,
                   double& value) {
  if (!evaluate_all(f, w, x, false)) return false;
  double v = t * w.phi;
  for (const ForceInequality& inequality : w.inequalities) {
    const double slack = inequality_slack(f, inequality, x);
    if (!(slack > 0.0)) return false;
    v -= std::log(slack);
  }
  value = v;
  return true;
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

}  // namespace

SolveResult run_interior_point(const Formulation& f, const SolverSettings& s, Workspace::Data& w) {
  SolveResult result;
  result.algorithm = Algorithm::InteriorPoint;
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
    result.status = SolveStatus::NumericalFailure;
    result.reason = reason;
    result.iterations = iterations;
    return result;
  };
  if (!evaluate_all(f, w, w.x, true)) return fail(SolveReason::SingularSystem, 0);
  int uncertified = 0;
  double phi_previous = w.phi;
  for (int outer = 0; outer < s.max_iterations; ++outer) {
    w.y_trial.head(q) = y;  // y at the start of this centring
    double last_step = 0.0;
    for (int inner = 0; inner < 100; ++inner) {
      double value = 0.0;
      if (!barrier_value(f, w, w.x, t, value) || !evaluate_all(f, w, w.x, true)) {
        return fail(SolveReason::LineSearchFailed, outer);
      }
      barrier_derivatives(f, w, t);
      auto step = w.y_step.head(q);
      step = -w.y_grad.head(q);
      Eigen::Ref<Eigen::MatrixXd> factored(w.y_hessian.topLeftCorner(q, q));  // in place
      const Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(factored);
      if (llt.info() != Eigen::Success) return fail(SolveReason::SingularSystem, outer);
      llt.solveInPlace(step);
      // Newton decrement of Psi = t phi is sqrt(t) times that of phi: centre to d2 < tolerance.
      const double decrement2 = -w.y_grad.head(q).dot(step);
      if (decrement2 < t * s.tolerance * s.tolerance) break;
      double alpha = 1.0;
      double trial = 0.0;
      bool accepted = false;
      w.newton_dir.noalias() = w.q_full.rightCols(q) * step;  // the step in x
      for (int halving = 0; halving < 60; ++halving) {
        w.x_scratch = w.x + alpha * w.newton_dir;
        if (barrier_value(f, w, w.x_scratch, t, trial) && trial <= value - 0.25 * alpha * decrement2) {
          accepted = true;
          break;
        }
        alpha *= 0.5;
      }
      if (!accepted) break;  // at the numerical floor of Psi
      y += alpha * step;
      ++result.inner_iterations;
      w.x = w.x_scratch;
      last_step = alpha;
    }
    if (!evaluate_all(f, w, w.x, true) || !compute_newton_direction(f, w)) {
      return fail(SolveReason::SingularSystem, outer);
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
    if (s.stopping == StoppingRule::Paper) {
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
      // inequalities' multipliers 1 / (t slack)); a centre that stopped moving unproven twice is
      // stuck at the numerical floor.
      if (certify(f, s, w, t, result.duality_gap)) {
        result.status = SolveStatus::Optimal;
        result.iterations = outer + 1;
        return result;
      }
      if (++uncertified >= 2) return fail(SolveReason::NotCertified, outer + 1);
    }
    t *= s.barrier_growth;
  }
  result.status = SolveStatus::MaxIterations;
  result.reason = SolveReason::IterationLimit;
  result.iterations = s.max_iterations;
  result.duality_gap = duality_gap(f, w, t / s.barrier_growth);
  return result;
}

}  // namespace handrig::gfo
