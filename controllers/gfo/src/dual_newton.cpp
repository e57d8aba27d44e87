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

// The dual of an HHM formulation in closed form. There Phi = sum_b c_b.x_b - log q_b(x_b) with
// q_b = x_b^T J_b x_b (the weighted log det of a 2x2 real or Hermitian block), so the
// Lagrangian's minimum over one contact's forces is that of a Lorentz cone's barrier: with the
// slack s_b = c_b - G~_b^T a (in the coordinates dual to x_b),
//   min_x s.x - log(x^T J x) = 2 - log 4 + log r,   r = s^T J^-1 s,   at x_b(a) = 2 J^-1 s / r,
// for s strictly inside the dual cone (r > 0, its normal component positive). Hence
//   D(a) = n + a.w~ + sum_b log(r_b / 4)          (n = 2 per contact, as in the matrix form),
//   grad D = w~ - G~ x(a),   -Hess D = Gamma = sum_b G~_b H_b^-1 G~_b^T
//          = sum_b (G~_b x_b)(G~_b x_b)^T - (2 / r_b) G~_b J_b^-1 G~_b^T,
// H_b^-1 = x x^T - (q / 2) J^-1 the primal's closed form (q = 4 / r), the last term fixed for the
// solve. Along a step, s_b moves by -G~_b^T da and r_b(t) / r_b is the quadratic of
// lorentz_pencil_roots in the Lorentz coordinates of s. J^-1 is diagonal for the cone maps (7)
// and (8), its normal component the time axis. No matrix is formed and nothing is factorized but
// the 6x6 Gamma: about a fifth of a primal Newton step's work per contact.
void prepare_hhm_dual(const Formulation& f, Workspace::Data& w) {
  int index = 0;
  for (const ContactBlock& block : f.blocks()) {
    with_block_shape(block, [&](auto, auto l_const) {
      constexpr int L = decltype(l_const)::value;
      const Eigen::Matrix<double, L, 1> j_inverse =
          block.determinant_form_inverse.diagonal().template head<L>();
      auto scale = w.dual_scale.segment<4>(4 * index);
      scale.setZero();
      scale.template head<L>() = j_inverse.cwiseAbs().cwiseSqrt();
      const auto rows = f.wrench_rows().template middleCols<L>(block.x_offset);
      const Eigen::Matrix<double, 6, L> scaled = rows * j_inverse.asDiagonal();
      w.dual_forms.block<6, 6>(6 * index, 0).noalias() = scaled * rows.transpose();
    });
    ++index;
  }
}

// Lorentz coordinates (time first) of a vector in the coordinates dual to a contact's forces.
template <int L>
Eigen::Vector4d dual_lorentz(const double* scale, const Eigen::Matrix<double, L, 1>& s) {
  Eigen::Vector4d u(scale[2] * s(2), scale[0] * s(0), scale[1] * s(1), 0.0);
  if constexpr (L == 4) u(3) = scale[3] * s(3);
  return u;
}

// D(a), and per contact s_b, r_b and the forces x_b(a) into w.x. False when some s_b is not
// strictly inside its dual cone.
bool evaluate_hhm_dual(const Formulation& f, Workspace::Data& w, double& dual_value) {
  double value = f.weighted_dim() + w.dual_a.dot(f.wrench_rhs());
  int index = 0;
  for (const ContactBlock& block : f.blocks()) {
    const bool inside = with_block_shape(block, [&](auto, auto l_const) {
      constexpr int L = decltype(l_const)::value;
      const auto rows = f.wrench_rows().template middleCols<L>(block.x_offset);
      Eigen::Matrix<double, L, 1> s = block.linear_cost.template head<L>();
      s.noalias() -= rows.transpose() * w.dual_a;
      const Eigen::Vector4d u = dual_lorentz<L>(w.dual_scale.data() + 4 * index, s);
      // Rounded like det H = h00 h11 - |h01|^2 of the matrix form.
      const double r = (u(0) + u(1)) * (u(0) - u(1)) - u(2) * u(2) - u(3) * u(3);
      if (!(r > 0.0) || !(u(0) > 0.0)) return false;
      w.dual_slack.segment<L>(block.x_offset) = s;
      w.dual_r(index) = r;
      w.x.segment<L>(block.x_offset) =
          (2.0 / r) * block.determinant_form_inverse.diagonal().template head<L>().cwiseProduct(s);
      value += std::log(0.25 * r);
      return true;
    });
    if (!inside) return false;
    ++index;
  }
  dual_value = value;
  return true;
}

// The dual Newton step da = Gamma^-1 grad D at the evaluated a, for the wrench scaled by
// `wrench_fraction` (the dual start's continuation; 1 for the problem itself); its squared
// decrement.
bool hhm_dual_newton_step(const Formulation& f, Workspace::Data& w, double& decrement2,
                          double wrench_fraction = 1.0) {
  using Matrix6 = Eigen::Matrix<double, 6, 6>;
  Matrix6 gamma = Matrix6::Zero();
  Eigen::Matrix<double, 6, 1> gradient = wrench_fraction * f.wrench_rhs();
  int index = 0;
  for (const ContactBlock& block : f.blocks()) {
    with_block_shape(block, [&](auto, auto l_const) {
      constexpr int L = decltype(l_const)::value;
      const auto rows = f.wrench_rows().template middleCols<L>(block.x_offset);
      Eigen::Matrix<double, 6, 1> exerted;
      exerted.noalias() = rows * w.x.segment<L>(block.x_offset);
      gradient -= exerted;
      gamma.noalias() += exerted * exerted.transpose();
      gamma.noalias() -= (2.0 / w.dual_r(index)) * w.dual_forms.block<6, 6>(6 * index, 0);
    });
    ++index;
  }
  for (int q = f.wrench_rank(); q < 6; ++q) gamma(q, q) = 1.0;
  const Eigen::LLT<Matrix6> llt(gamma);
  if (llt.info() != Eigen::Success) return false;
  w.dual_da = llt.solve(gradient);
  decrement2 = gradient.dot(w.dual_da);
  return true;
}

// The roots nu of r_b(a + t da) / r_b = (1 + t nu_1)(1 + t nu_2) per contact, into w.eig_values
// (each block_dim / 2 times, matching w.eig_weights): log det of the dual's S along the step.
void hhm_dual_step_eigenvalues(const Formulation& f, Workspace::Data& w) {
  int index = 0;
  for (const ContactBlock& block : f.blocks()) {
    with_block_shape(block, [&](auto n_const, auto l_const) {
      constexpr int N = decltype(n_const)::value;
      constexpr int L = decltype(l_const)::value;
      const auto rows = f.wrench_rows().template middleCols<L>(block.x_offset);
      Eigen::Matrix<double, L, 1> ds;
      ds.noalias() = -(rows.transpose() * w.dual_da);
      const double* scale = w.dual_scale.data() + 4 * index;
      const Eigen::Matrix<double, L, 1> s = w.dual_slack.segment<L>(block.x_offset);
      lorentz_pencil_roots(dual_lorentz<L>(scale, s), dual_lorentz<L>(scale, ds), w.dual_r(index), N / 2,
                           w.eig_values.data() + block.eig_offset);
    });
    ++index;
  }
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
  if (!w.has_dual_multipliers) return false;
  double value = 0.0;
  if (f.representation() == Representation::hhm) {
    prepare_hhm_dual(f, w);
    return evaluate_hhm_dual(f, w, value);
  }
  return evaluate_dual(f, w, value);
}

namespace {
// The dual start's first stage: this fraction of the wrench (measured: 0.01, 0.1, 0.2 and 0.3;
// docs/gfo.md).
constexpr double kDualStartFirstWrenchFraction = 0.1;
}  // namespace

bool dual_initial_point(const Formulation& f, Workspace::Data& w, double tolerance, int budget,
                        int stall_iteration, int& iterations) {
  iterations = 0;
  if (f.representation() != Representation::hhm || !w.inequalities.empty()) return false;
  // The multipliers are this start's, no longer those of the last dual solve.
  w.has_dual_multipliers = false;
  prepare_hhm_dual(f, w);
  w.dual_a.setZero();
  double value = 0.0;
  if (!evaluate_hhm_dual(f, w, value)) return false;
  LineFunction line{&w.eig_values, &w.eig_weights, f.eigen_count(), 0.0};
  // A continuation in the wrench: first the dual of the grasp asked for a tenth of it, to a
  // decrement below 1/2, then the wrench itself from there. (A fraction t of the wrench is the
  // cost path's weight t of Han's start: min t c.x - log q on G x = w is, with y = t x,
  // min c.y - log q on G y = t w.) Without it the dual walks to a far-off optimum by a constant
  // factor per step from a = 0; with it, on gfo bench's random grasps, auto's point came from
  // the dual on 190, 199 and 200 of 200 at k = 3, 5, 10 instead of 155, 190 and 200 (docs/gfo.md).
  double wrench_fraction = kDualStartFirstWrenchFraction;
  int stage_start = 0;
  for (;;) {
    double decrement2 = 0.0;
    if (!hhm_dual_newton_step(f, w, decrement2, wrench_fraction)) return false;
    if (wrench_fraction < 1.0) {
      if (decrement2 < 0.25 || iterations >= budget) {
        wrench_fraction = std::min(1.0, 10.0 * wrench_fraction);
        stage_start = iterations;
        continue;
      }
    } else if (decrement2 < tolerance * tolerance || iterations >= budget ||
               (iterations - stage_start >= stall_iteration && decrement2 >= 1.0)) {
      // Converged; or out of budget, or stalled: the point the dual has reached may still serve.
      break;
    }
    hhm_dual_step_eigenvalues(f, w);
    line.slope0 = -decrement2;
    double alpha = line.minimize_from(1.0, 1e30);
    // An unbounded dual ray (no admissible force) or no ascent: the primal methods decide.
    if (!(alpha > 0.0) || !(alpha < 1e30)) return false;
    bool accepted = false;
    for (int halving = 0; halving < 60 && !accepted; ++halving) {
      w.dual_a += alpha * w.dual_da;
      accepted = evaluate_hhm_dual(f, w, value);
      if (!accepted) {
        w.dual_a -= alpha * w.dual_da;
        alpha *= 0.5;
      }
    }
    if (!accepted) return false;
    ++iterations;
  }
  // x(a) exerts w~ only as closely as the dual has converged; moved onto G x = w it must still
  // be strictly inside every cone (it is where the dual converged: the move is then tiny).
  project_onto_constraints(f, w.x);
  return evaluate_all(f, w, w.x, true);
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
  // HHM: every piece in closed form (see prepare_hhm_dual); BHM: the matrix form, with the
  // structure constraints' multipliers.
  const bool closed_form = f.representation() == Representation::hhm;
  if (closed_form) prepare_hhm_dual(f, w);
  auto evaluate = [&](double& value) {
    return closed_form ? evaluate_hhm_dual(f, w, value) : evaluate_dual(f, w, value);
  };
  if (start == DualStart::from_multipliers && w.has_dual_multipliers) {
    // The last cycle's multipliers: the orthonormalized B_i move continuously with the contacts,
    // so they stay dual feasible (C - sum a B > 0) for a small move, and cost no evaluation.
    result.warm_started = evaluate(dual_value);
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
    result.warm_started = evaluate(dual_value);
    if (!result.warm_started) {
      w.dual_a.setZero();
      w.dual_sigma.setZero();
    }
  }
  if (!result.warm_started && !evaluate(dual_value)) {
    result.status = SolveStatus::numerical_failure;  // C is not positive definite
    result.reason = SolveReason::singular_system;
    return result;
  }
  // Han's phase I as the sound judge of a dual that does not converge: true (with `result`
  // filled) when it proves the grasp infeasible; otherwise `result` says numerical failure.
  auto arbitrate = [&](int iterations) {
    result.iterations = iterations;
    // Han's phase I in the block structure itself: `auto` would start with the dual again.
    SolverSettings judge;
    judge.initial_point = InitialPointMethod::han_blocks;
    const InitialPointOutcome phase_one = find_initial_point(f, judge, w);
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
      if (!evaluate(dual_value)) {  // it held at these multipliers before Han ran
        result.reason = SolveReason::dual_diverged;
        return result;
      }
    }
    double decrement2 = 0.0;
    if (!(closed_form ? hhm_dual_newton_step(f, w, decrement2) : dual_newton_step(f, w, decrement2))) {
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
    if (closed_form) {
      hhm_dual_step_eigenvalues(f, w);
    } else {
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
    }
    const double slope_linear = -w.dual_da.dot(f.wrench_rhs());
    // HHM: the slope -grad D . da = -decrement^2 as computed, not as the difference of the
    // linear term and the eigenvalues' sum, which is all rounding near the optimum.
    line.slope0 = closed_form ? -decrement2
                              : slope_linear - w.eig_weights.head(f.eigen_count()).dot(w.eig_values.head(f.eigen_count()));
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
    double alpha = closed_form ? line.minimize_from(1.0, 1e30) : line.minimize(1e30);
    // Tr((P(k+1) - P(k))^2), for the record and the paper's rule only. In closed form P(a) is
    // P(x(a)), so its change is that of the forces.
    const bool track_p = w.record || s.stopping == StoppingRule::paper;
    if (track_p) {
      if (closed_form) {
        w.x_trial = w.x;
      } else {
        w.trial_P = w.P;
      }
    }
    const double before = dual_value;
    bool accepted = false;
    for (int halving = 0; halving < 60 && !accepted; ++halving) {
      w.dual_a += alpha * w.dual_da;
      w.dual_sigma += alpha * w.dual_dsigma;
      accepted = evaluate(dual_value);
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
    double delta_p2 = 0.0;
    if (track_p && closed_form) {
      w.x_trial -= w.x;
      delta_p2 = matrix_norm2(f, w.x_trial);
    } else if (track_p) {
      w.trial_P -= w.P;
      delta_p2 = f.trace_inner(w.trial_P, w.trial_P);
    }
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
  if (!closed_form) f.forces_of_matrix(w.P, w.x);  // closed form: w.x holds x(a) already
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
