// Dual Newton: at the optimum P*^-1 = C - sum a_i B_i (eq. 46; in BHM also minus the structure
// constraints' multipliers), so the problem is the concave maximization over the multipliers of
//   D(a) = n + log det(C - sum a_i B_i) + a^T f,
// whose gradient is f - <B, P(a)> and whose Hessian is -Gamma(P(a)), Gamma_ij = Tr(B_i P B_j P).
// a = 0 is dual feasible when C > 0, so no feasible initial point is needed; an unbounded ray of
// D certifies that no admissible force exists. See docs/dual-newton.md.
#include "workspace_data.hpp"

#include <algorithm>
#include <cmath>

namespace handrig::gfo {

namespace {

// Eigenvalues of L^-1 D L^-T for a flat block D and the Cholesky factor L of the block.
template <class F>
decltype(auto) with_block_size(int n, F&& f) {
  if (n == 2) return f(std::integral_constant<int, 2>{});
  if (n == 3) return f(std::integral_constant<int, 3>{});
  return f(std::integral_constant<int, 4>{});
}

// S = C - sum a B - sum sigma S_struct per block, its Cholesky factor, P = S^-1 and the dual
// value. False when S is not positive definite.
bool evaluate_dual(const Formulation& f, Workspace::Data& w, double& dual_value) {
  double value = f.weighted_dim() + w.dual_a.dot(f.wrench_rhs());
  int index = 0;
  for (const ContactBlock& block : f.blocks()) {
    const int n = block.block_dim;
    const int n2 = n * n;
    auto S = w.dual_S.segment(block.flat_offset, n2);
    S.setZero();
    for (int k = 0; k < n; ++k) S(k + n * k) = block.cost_weight;
    S.noalias() -= block.wrench_basis.topRows(n2) * w.dual_a;
    S.noalias() -= block.structure.topLeftCorner(n2, block.structure_count) *
                   w.dual_sigma.segment(6 * index, block.structure_count);
    const bool ok = with_block_size(n, [&](auto n_const) {
      constexpr int N = decltype(n_const)::value;
      using MatN = Eigen::Matrix<double, N, N>;
      const Eigen::LLT<MatN> llt(Eigen::Map<const MatN>(S.data()));
      double log_det = 0.0;
      if (!cholesky_log_det<N>(llt, log_det)) return false;
      value += block.weight * log_det;
      Eigen::Map<MatN> linv(w.chol_inverse.data() + block.flat_offset);
      linv = lower_inverse<N>(llt);
      Eigen::Map<MatN> p(w.P.data() + block.flat_offset);
      p.noalias() = linv.transpose() * linv;
      return true;
    });
    if (!ok) return false;
    ++index;
  }
  dual_value = value;
  return true;
}

// The Newton step of the dual (ascent direction) with the structure multipliers eliminated per
// block, so the cost is linear in the number of contacts. Returns the squared decrement.
// Fixed 6-sized algebra throughout: constraint slots beyond the rank (or a block's structure
// count) hold zero matrices, and an identity on their diagonal keeps every system regular
// while leaving their multipliers at zero.
bool dual_newton_step(const Formulation& f, Workspace::Data& w, double& decrement2) {
  const int r = f.wrench_rank();
  using Matrix6 = Eigen::Matrix<double, 6, 6>;
  using Vector6 = Eigen::Matrix<double, 6, 1>;
  Matrix6 schur = Matrix6::Zero();
  Vector6 rhs = f.wrench_rhs();
  decrement2 = 0.0;
  int index = 0;
  for (const ContactBlock& block : f.blocks()) {
    const int sc = block.structure_count;
    with_block_size(block.block_dim, [&](auto n_const) {
      constexpr int N = decltype(n_const)::value;
      using MatN = Eigen::Matrix<double, N, N>;
      const Eigen::Map<const MatN> p(w.P.data() + block.flat_offset);
      const Eigen::Map<const Eigen::Matrix<double, N * N, 1>> p_flat(w.P.data() + block.flat_offset);
      const auto wrench_cols = block.wrench_basis.template topRows<N * N>();
      const auto structure_cols = block.structure.template topRows<N * N>();
      // P X P for every constraint matrix X of this block: 6 wrench slots, 6 structure slots.
      Eigen::Matrix<double, N * N, 12> pxp;
      for (int c = 0; c < 12; ++c) {
        const double* x = c < 6 ? block.wrench_basis.col(c).data() : block.structure.col(c - 6).data();
        Eigen::Map<MatN> out(pxp.col(c).data());
        out.noalias() = p * Eigen::Map<const MatN>(x) * p;
      }
      rhs.noalias() -= block.weight * (wrench_cols.transpose() * p_flat);
      schur.noalias() += block.weight * (wrench_cols.transpose() * pxp.template leftCols<6>());
      if (sc == 0) return;
      Matrix6 gss = block.weight * (structure_cols.transpose() * pxp.template rightCols<6>());
      for (int j = sc; j < 6; ++j) gss(j, j) = 1.0;
      const Matrix6 gsa = block.weight * (structure_cols.transpose() * pxp.template leftCols<6>());
      const Vector6 g_sigma = -block.weight * (structure_cols.transpose() * p_flat);
      const Eigen::LLT<Matrix6> llt(gss);
      // X_b = Gss^-1 Gsa and y_b = Gss^-1 g_sigma, kept for the back substitution.
      const Matrix6 gss_linv = lower_inverse<6>(llt);
      const Matrix6 gss_inverse = gss_linv.transpose() * gss_linv;
      auto cross = w.dual_cross.template block<6, 6>(6 * index, 0);
      cross.noalias() = gss_inverse * gsa;
      auto y = w.dual_dsigma.template segment<6>(6 * index);
      y.noalias() = gss_inverse * g_sigma;
      schur.noalias() -= gsa.transpose() * cross;
      rhs.noalias() -= gsa.transpose() * y;
      decrement2 += g_sigma.dot(y);
    });
    ++index;
  }
  for (int q = r; q < 6; ++q) schur(q, q) = 1.0;
  const Eigen::LLT<Matrix6> llt(schur);
  if (llt.info() != Eigen::Success) return false;
  w.dual_da = llt.solve(rhs);
  decrement2 += rhs.dot(w.dual_da);
  index = 0;
  for (const ContactBlock& block : f.blocks()) {
    if (block.structure_count > 0) {
      w.dual_dsigma.segment<6>(6 * index).noalias() -=
          w.dual_cross.block<6, 6>(6 * index, 0) * w.dual_da;
    }
    ++index;
  }
  return true;
}

// Is (d_a, d_sigma) a recession direction of the dual, a Farkas certificate that no P > 0
// meets the constraints? That needs M = -(sum d_a B + sum d_sigma S) >= 0 and d_a . f > 0:
// then <M, P> >= 0 for every P > 0, while <M, P> = -d_a . f < 0 for every feasible P. Checked
// with a relative tolerance, so it proves that no admissible P has Tr(P) below
// (d_a . f) / (1e-9 max|eig M|).
bool is_certificate(const Formulation& f, Workspace::Data& w, const Eigen::Matrix<double, 6, 1>& da,
                    const Eigen::VectorXd& dsigma) {
  const double gain = da.dot(f.wrench_rhs());
  if (!(gain > 0.0)) return false;
  double lowest = std::numeric_limits<double>::infinity();
  double largest = 0.0;
  int index = 0;
  for (const ContactBlock& block : f.blocks()) {
    const int n = block.block_dim;
    const int n2 = n * n;
    Eigen::Matrix<double, 16, 1> m = Eigen::Matrix<double, 16, 1>::Zero();
    m.head(n2).noalias() = -(block.wrench_basis.topRows(n2) * da);
    m.head(n2).noalias() -= block.structure.topLeftCorner(n2, block.structure_count) *
                            dsigma.segment(6 * index, block.structure_count);
    with_block_size(n, [&](auto n_const) {
      constexpr int N = decltype(n_const)::value;
      using MatN = Eigen::Matrix<double, N, N>;
      Eigen::SelfAdjointEigenSolver<MatN> solver;
      const MatN mat = Eigen::Map<const MatN>(m.data());
      if constexpr (N <= 3) {
        solver.computeDirect(mat, Eigen::EigenvaluesOnly);
      } else {
        solver.compute(mat, Eigen::EigenvaluesOnly);
      }
      lowest = std::min(lowest, solver.eigenvalues()(0));
      largest = std::max(largest, solver.eigenvalues().cwiseAbs().maxCoeff());
    });
    ++index;
  }
  (void)w;
  return largest > 0.0 && lowest >= -1e-9 * largest;
}

void report_certificate(const Formulation& f, const Eigen::Matrix<double, 6, 1>& da, int iterations,
                        SolveResult& result) {
  // In wrench space y = T^T da: y.(G x) <= 0 for every admissible x while y.w > 0.
  result.status = SolveStatus::infeasible;
  result.reason = SolveReason::no_admissible_force;
  result.certificate = f.wrench_transform().transpose() * da;
  const double norm = result.certificate.norm();
  if (norm > 0.0) result.certificate /= norm;
  result.has_certificate = true;
  result.iterations = iterations;
}

}  // namespace

bool dual_multipliers_admissible(const Formulation& f, Workspace::Data& w) {
  double value = 0.0;
  return w.has_dual_multipliers && evaluate_dual(f, w, value);
}

namespace {

// Damped Newton on a self-concordant dual converges in a handful of steps whenever the optimum
// exists; this many without convergence calls for the phase-I arbiter.
constexpr int kArbiterIteration = 30;

}  // namespace

SolveResult run_dual_newton(const Formulation& f, const SolverSettings& s, Workspace::Data& w,
                            DualStart start) {
  SolveResult result;
  result.algorithm = Algorithm::dual_newton;
  double dual_value = 0.0;
  if (start == DualStart::from_multipliers && w.has_dual_multipliers) {
    // The last cycle's multipliers: the orthonormalized B_i move continuously with the contacts,
    // so they stay dual feasible (C - sum a B > 0) for a small move, and cost no evaluation.
    result.warm_started = evaluate_dual(f, w, dual_value);
  }
  w.has_dual_multipliers = false;
  if (!result.warm_started) {
    w.dual_a.setZero();
    w.dual_sigma.setZero();
  }
  if (start == DualStart::from_forces) {
    // Multipliers of the previous optimum: the projection of C - P(x)^-1 on the constraints.
    int index = 0;
    w.dual_a.setZero();
    for (const ContactBlock& block : f.blocks()) {
      const int n = block.block_dim;
      const int n2 = n * n;
      Eigen::Matrix<double, 16, 1> residual = Eigen::Matrix<double, 16, 1>::Zero();
      residual.head(n2) = -w.P_inv.segment(block.flat_offset, n2);
      for (int k = 0; k < n; ++k) residual(k + n * k) += block.cost_weight;
      w.dual_a.noalias() += block.weight * (block.wrench_basis.topRows(n2).transpose() * residual.head(n2));
      w.dual_sigma.segment(6 * index, block.structure_count).noalias() =
          block.weight * (block.structure.topLeftCorner(n2, block.structure_count).transpose() * residual.head(n2));
      ++index;
    }
    result.warm_started = evaluate_dual(f, w, dual_value);
    if (!result.warm_started) {
      w.dual_a.setZero();
      w.dual_sigma.setZero();
    }
  }
  if (!result.warm_started && !evaluate_dual(f, w, dual_value)) {
    result.status = SolveStatus::numerical_failure;  // C is not positive definite
    result.reason = SolveReason::singular_system;
    return result;
  }
  // Han's phase I as the sound judge of a dual that does not converge: true (with `result`
  // filled) when it proves the grasp infeasible; otherwise `result` says numerical failure.
  auto arbitrate = [&](int iterations) {
    result.iterations = iterations;
    const InitialPointOutcome phase_one = find_initial_point(f, SolverSettings{}, w);
    if (!phase_one.found && phase_one.certified_infeasible) {
      result.status = SolveStatus::infeasible;
      result.reason = SolveReason::no_admissible_force;
      return true;
    }
    result.status = SolveStatus::numerical_failure;
    result.reason = SolveReason::dual_diverged;
    return false;
  };
  LineFunction line{&w.eig_values, &w.eig_weights, f.eigen_count(), 0.0};
  bool converged = false;
  int k = 0;
  double decrement = 0.0;
  for (; k < s.max_iterations; ++k) {
    // A weakly infeasible grasp (admissible forces approached only at infinity) has no strict
    // certificate, and D then grows only logarithmically. Han's phase I decides soundly. It runs
    // in this workspace, over the dual's P = S^-1, its Cholesky factor and the step's
    // eigenvalues, so it comes before this iteration computes them (in the middle of the
    // iteration it left the line search the primal's eigenvalues, and a grasp of the bench's
    // sample failed or passed by luck), and the dual's evaluation is redone after it.
    if (k == kArbiterIteration) {
      if (arbitrate(k)) return result;
      // Han found forces: the grasp is feasible and the dual goes on towards its optimum.
      result.status = SolveStatus::numerical_failure;
      result.reason = SolveReason::none;
      if (!evaluate_dual(f, w, dual_value)) {  // it held at these multipliers before Han ran
        result.reason = SolveReason::dual_diverged;
        return result;
      }
    }
    double decrement2 = 0.0;
    if (!dual_newton_step(f, w, decrement2)) {
      // Gamma lost its positive definiteness: the iterates ran off towards infinity.
      arbitrate(k);
      return result;
    }
    decrement = std::sqrt(std::max(decrement2, 0.0));
    if (decrement < s.tolerance) {
      converged = true;
      break;
    }
    // Along the step S moves by dS = -(sum da B + sum dsigma S_struct).
    int index = 0;
    for (const ContactBlock& block : f.blocks()) {
      const int n = block.block_dim;
      const int n2 = n * n;
      auto d = w.flat_scratch.segment(block.flat_offset, n2);
      d.noalias() = -(block.wrench_basis.topRows(n2) * w.dual_da);
      d.noalias() -= block.structure.topLeftCorner(n2, block.structure_count) *
                     w.dual_dsigma.segment(6 * index, block.structure_count);
      with_block_size(n, [&](auto n_const) {
        constexpr int N = decltype(n_const)::value;
        generalized_eigenvalues<N>(w.chol_inverse.data() + block.flat_offset,
                                   Eigen::Map<const Eigen::Matrix<double, N, N>>(d.data()),
                                   w.eig_values.data() + block.eig_offset);
      });
      ++index;
    }
    const double slope_linear = -w.dual_da.dot(f.wrench_rhs());
    line.slope0 = slope_linear - w.eig_weights.head(f.eigen_count()).dot(w.eig_values.head(f.eigen_count()));
    if (!std::isfinite(line.max_step()) && slope_linear < 0.0) {
      // S + t dS > 0 for every t >= 0 and D grows without bound along the ray.
      report_certificate(f, w.dual_da, k, result);
      return result;
    }
    // Without admissible forces the iterates run off to infinity and their direction tends to
    // a recession direction of D: test it once the solve has not converged quickly.
    if (k >= 8 && is_certificate(f, w, w.dual_a, w.dual_sigma)) {
      report_certificate(f, w.dual_a, k, result);
      return result;
    }
    double alpha = line.minimize(1e30);
    w.trial_P = w.P;
    const double before = dual_value;
    bool accepted = false;
    for (int halving = 0; halving < 60 && !accepted; ++halving) {
      w.dual_a += alpha * w.dual_da;
      w.dual_sigma += alpha * w.dual_dsigma;
      accepted = evaluate_dual(f, w, dual_value);
      if (!accepted) {
        // Rounding put S just outside the cone next to the pole: step back half-way.
        w.dual_a -= alpha * w.dual_da;
        w.dual_sigma -= alpha * w.dual_dsigma;
        alpha *= 0.5;
      }
    }
    if (!accepted) {
      arbitrate(k);
      return result;
    }
    w.trial_P -= w.P;
    const double delta_p2 = f.trace_inner(w.trial_P, w.trial_P);
    w.push_history({before, alpha, delta_p2, decrement});
    if (s.stopping == StoppingRule::paper && delta_p2 < 1.0) {
      converged = true;
      ++k;
      break;
    }
  }
  result.iterations = k;
  // The forces of P(a): P lies in the span of the A_j at the optimum. They meet G x = w only as
  // closely as the dual has converged (loosely under the paper's rule): moved onto it, the
  // forces exert the wrench asked for, and their certificate is about this problem.
  f.forces_of_matrix(w.P, w.x);
  project_onto_constraints(f, w.x);
  if (!evaluate_all(f, w, w.x, true) || !compute_newton_direction(f, w)) {
    result.status = SolveStatus::numerical_failure;
    result.reason = SolveReason::singular_system;
    return result;
  }
  // The primal point of the dual's optimum, certified like every primal answer: a dual that
  // converged in its own decrement but left forces off G x = w or outside the cones is no answer.
  const bool certified = certify(f, s, w, result.duality_gap);
  if (converged && !certified) {
    result.status = SolveStatus::numerical_failure;
    result.reason = SolveReason::not_certified;
    result.iterations = k;
    return result;
  }
  result.status = converged ? SolveStatus::optimal : SolveStatus::max_iterations;
  if (!converged) result.reason = SolveReason::iteration_limit;
  w.has_dual_multipliers = converged;
  store_solution(f, w);
  result.objective = w.phi;
  result.d2 = w.decrement;
  result.residual = residual_norm(f, w.x);
  (void)decrement;
  return result;
}

}  // namespace handrig::gfo
