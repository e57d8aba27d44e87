#pragma once
// Internal: the buffers behind gfo::Workspace and the per-contact numerical kernels shared by the
// algorithms. Everything is sized in the Workspace constructor; nothing below allocates.

#include "handrig/gfo/solver.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/QR>

#include <cmath>
#include <limits>
#include <vector>

namespace handrig::gfo {

using SmallMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>;

struct Workspace::Data {
  Data(const Formulation& formulation, int history_capacity, int max_inequalities);

  int contact_count{0};
  int force_dim{0};
  int flat_dim{0};
  int eigen_count{0};
  int max_inequalities{0};

  // Primal iterate and its evaluation (x-coordinates, contact-frame components).
  Eigen::VectorXd x, x_trial, newton_dir, euclid_dir, gradient, solution;
  Eigen::VectorXd P, P_inv, chol_inverse;          // flat block-diagonal: P(x), P^-1, L^-1 (P = L L^T)
  Eigen::VectorXd trial_P;  // the dual's previous P, for Tr((P(k+1) - P(k))^2)
  Eigen::VectorXd log_det;                 // per contact: log det P_i (unweighted)
  Eigen::VectorXd hessian, hessian_inverse;   // per contact (16 slots each): H_i and H_i^-1
  Eigen::Matrix<double, Eigen::Dynamic, 6> hinv_rows;  // per contact H_i^-1 G~_i^T (l x r)
  Eigen::Matrix<double, 6, 6> gamma;       // G~ H^-1 G~^T (identity beyond the rank)
  Eigen::Matrix<double, 6, 1> multipliers;
  double phi{0.0};
  double decrement{0.0};                   // d2 = ||grad_T Phi||_g

  // Line search along a direction: generalized eigenvalues per block and their weights.
  Eigen::VectorXd eig_values, eig_weights;
  Eigen::VectorXd flat_scratch;

  // Reduced coordinates x = x0 + V y (interior point and the initial-point methods).
  Eigen::HouseholderQR<Eigen::MatrixXd> qr;
  Eigen::MatrixXd rows_t;                  // G~^T (kl x r) as QR input
  Eigen::MatrixXd q_full;                  // Q of the QR (kl x kl); V = its last kl - r columns
  Eigen::VectorXd qr_work;
  Eigen::VectorXd x0;
  Eigen::VectorXd y, y_trial, y_grad, y_step, x_scratch;
  Eigen::MatrixXd y_hessian;               // (kl + 1)^2, leading block used
  Eigen::MatrixXd hv;                      // H V (kl x (kl + 1))

  // Per contact: whether Han's phase I took the block's closed-form kernel at the last evaluation
  // with derivatives (HHM blocks not too near their cone's boundary).
  std::vector<unsigned char> han_closed_form;
  bool han_closed_form_allowed{true};

  // Extra inequalities a^T x <= b for the interior point (capacity max_inequalities).
  std::vector<ForceInequality> inequalities;
  int ineq_count() const { return static_cast<int>(inequalities.size()); }
  // Their multipliers lambda_r >= 0 in the certificate, set by the interior point (capacity
  // max_inequalities).
  Eigen::VectorXd inequality_multipliers;

  // Dual Newton: multipliers of the wrench (a) and structure (sigma) constraints.
  Eigen::Matrix<double, 6, 1> dual_a{Eigen::Matrix<double, 6, 1>::Zero()};  // zero beyond the rank
  Eigen::Matrix<double, 6, 1> dual_da{Eigen::Matrix<double, 6, 1>::Zero()};
  Eigen::VectorXd dual_sigma, dual_dsigma;  // per block, 6 slots each
  bool has_dual_multipliers{false};         // dual_a/dual_sigma hold the last dual optimum
  Eigen::VectorXd dual_S;                   // flat C - sum a B - sum sigma S
  Eigen::Matrix<double, Eigen::Dynamic, 6> dual_cross;  // per block: 6 x r coupling rows
  // The dual of an HHM formulation in closed form (dual_newton.cpp): per contact the slack
  // s_b = c_b - G~_b^T a in the coordinates dual to x_b (kl entries), r_b = s_b^T J_b^-1 s_b (k),
  // the Lorentz scales sqrt|(J_b^-1)_jj| (4 per contact) and G~_b J_b^-1 G~_b^T (6 x 6 per contact).
  Eigen::VectorXd dual_slack, dual_r, dual_scale;
  Eigen::Matrix<double, Eigen::Dynamic, 6> dual_forms;

  // The contact frames the last solution's components are expressed in, for warm starts.
  std::vector<Eigen::Matrix3d> solution_frames;
  bool has_solution{false};

  std::vector<IterationRecord> history;
  int history_capacity{0};
  bool record{false};
  void push_history(const IterationRecord& record_entry) {
    if (record && static_cast<int>(history.size()) < history_capacity) history.push_back(record_entry);
  }
  std::vector<StepRecursionRecord> step_recursion;  // reserved when history_capacity > 0
  void push_step_recursion(const StepRecursionRecord& entry) {
    if (record && step_recursion.size() < step_recursion.capacity()) step_recursion.push_back(entry);
  }
};

// Calls f(std::integral_constant<int, N>{}, std::integral_constant<int, L>{}) for a block's
// (block size, force components), so kernels run on fixed-size Eigen types.
template <class F>
decltype(auto) with_block_shape(const ContactBlock& block, F&& f) {
  if (block.block_dim == 2) return f(std::integral_constant<int, 2>{}, std::integral_constant<int, 3>{});
  if (block.block_dim == 3) return f(std::integral_constant<int, 3>{}, std::integral_constant<int, 3>{});
  return f(std::integral_constant<int, 4>{}, std::integral_constant<int, 4>{});
}

template <int N, int L>
using ConeMap = Eigen::Map<const Eigen::Matrix<double, N * N, L>, 0, Eigen::OuterStride<16>>;

/// log det of a matrix from its Cholesky factor, into `log_det`; false when the factorization
/// failed or a pivot is not positive (the matrix is not positive definite to working precision).
template <int N>
bool cholesky_log_det(const Eigen::LLT<Eigen::Matrix<double, N, N>>& llt, double& log_det) {
  if (llt.info() != Eigen::Success) return false;
  double sum = 0.0;
  for (int k = 0; k < N; ++k) {
    const double diagonal = llt.matrixLLT()(k, k);
    if (!(diagonal > 0.0)) return false;
    sum += 2.0 * std::log(diagonal);
  }
  log_det = sum;
  return true;
}

/// Solves L X = I column by column (Eigen's triangular solve with a matrix right-hand side takes
/// its general blocked path even at fixed size, several times slower than vector solves).
template <int N>
Eigen::Matrix<double, N, N> lower_inverse(const Eigen::LLT<Eigen::Matrix<double, N, N>>& llt) {
  Eigen::Matrix<double, N, N> inverse = Eigen::Matrix<double, N, N>::Identity();
  const auto lower = llt.matrixL();
  for (int c = 0; c < N; ++c) {
    auto column = inverse.col(c);
    lower.solveInPlace(column);
  }
  return inverse;
}

/// Evaluates one contact at x_i: P_i, the inverse L^-1 of its Cholesky factor, P_i^-1, log det,
/// the gradient g_i = c_i - w A^T vec(P^-1) and (optionally) the Hessian
/// H_i = w A^T vec(P^-1 A_j P^-1) and (if `hessian_inverse` is given too) its inverse. Returns
/// false when P_i, or H_i where it is computed, is not positive definite (the Cholesky factor of
/// H_i is formed either way; only the inverse is skipped).
template <int N, int L>
bool evaluate_contact(const ContactBlock& block, const double* x, double* P, double* P_inv,
                      double* chol_inverse, double& log_det, double* gradient, double* hessian,
                      double* hessian_inverse, double shift = 0.0) {
  using MatN = Eigen::Matrix<double, N, N>;
  using VecNN = Eigen::Matrix<double, N * N, 1>;
  using MatL = Eigen::Matrix<double, L, L>;
  const ConeMap<N, L> A(block.A.data());
  Eigen::Map<VecNN> p_flat(P);
  p_flat.noalias() = A * Eigen::Map<const Eigen::Matrix<double, L, 1>>(x);
  for (int k = 0; k < N; ++k) P[k + N * k] += shift;
  const Eigen::Map<const MatN> p(P);
  const Eigen::LLT<MatN> llt(p);
  if (!cholesky_log_det<N>(llt, log_det)) return false;
  Eigen::Map<MatN> linv(chol_inverse);
  linv = lower_inverse<N>(llt);
  Eigen::Map<MatN> p_inv(P_inv);
  p_inv.noalias() = linv.transpose() * linv;
  const Eigen::Map<const VecNN> p_inv_flat(P_inv);
  Eigen::Map<Eigen::Matrix<double, L, 1>> g(gradient);
  g.noalias() = block.linear_cost.template head<L>() - block.weight * (A.transpose() * p_inv_flat);
  if (hessian == nullptr) return true;
  Eigen::Matrix<double, N * N, L> z;
  for (int j = 0; j < L; ++j) {
    const Eigen::Map<const MatN> a_j(block.A.col(j).data());
    const MatN left = p_inv * a_j;
    Eigen::Map<MatN> out(z.col(j).data());
    out.noalias() = left * p_inv;
  }
  Eigen::Map<MatL> h(hessian);
  // A coefficient-based product: at 16 x 4 Eigen would otherwise take its general GEMM path.
  h.noalias() = block.weight * A.transpose().lazyProduct(z);
  const Eigen::LLT<MatL> h_llt(h);
  if (h_llt.info() != Eigen::Success) return false;
  if (hessian_inverse == nullptr) return true;
  const MatL h_linv = lower_inverse<L>(h_llt);
  Eigen::Map<MatL> h_inverse(hessian_inverse);
  h_inverse.noalias() = h_linv.transpose() * h_linv;
  return true;
}

/// det H of the 2x2 real or Hermitian matrix H of an HHM block, held flat as H itself (N = 2) or
/// as its real embedding [[Re, -Im], [Im, Re]] (N = 4): h00 h11 - |h01|^2; `positive_definite`
/// says whether H > 0 (h00 > 0 and det H > 0).
template <int N>
double hermitian_2x2_det(const double* flat, bool& positive_definite) {
  const double h00 = flat[0];
  const double h11 = flat[1 + N];
  const double re01 = flat[N];
  double det = h00 * h11 - re01 * re01;
  if constexpr (N == 4) det -= flat[2 + N] * flat[2 + N];
  positive_definite = h00 > 0.0 && det > 0.0;
  return det;
}

/// evaluate_contact for an HHM block in closed form. Its barrier is that of a Lorentz cone:
/// w log det P_i = log q, q = det H = x^T J x (ContactBlock::determinant_form), so
///   g = c - 2 J x / q,   H_i = (2 / q^2) (2 (J x)(J x)^T - q J),   H_i^-1 = x x^T - (q / 2) J^-1,
/// and by Cayley-Hamilton P_i^-1 = (Tr H I - P_i) / q (also in the embedding). J is diagonal for
/// the cone maps of (7) and (8), so every diagonal entry of H_i and H_i^-1 is a sum of terms of
/// one sign or loses at most a factor 2 (beyond the rounding of q itself, which a Cholesky factor
/// of P_i shares). No factorization or eigen-solver runs, and L^-1 of a Cholesky factor is not
/// formed: the pencil eigenvalues of HHM blocks come from det H too.
template <int N, int L>
bool evaluate_hermitian_contact(const ContactBlock& block, const double* x, double* P, double* P_inv,
                                double& log_det, double* gradient, double* hessian,
                                double* hessian_inverse) {
  using VecNN = Eigen::Matrix<double, N * N, 1>;
  using VecL = Eigen::Matrix<double, L, 1>;
  using MatL = Eigen::Matrix<double, L, L>;
  const ConeMap<N, L> A(block.A.data());
  const Eigen::Map<const VecL> xv(x);
  Eigen::Map<VecNN> p_flat(P);
  p_flat.noalias() = A * xv;
  bool positive_definite = false;
  const double q = hermitian_2x2_det<N>(P, positive_definite);
  if (!positive_definite) return false;
  log_det = 0.5 * N * std::log(q);  // an embedded Hermitian block has every eigenvalue twice
  Eigen::Map<VecNN> p_inv(P_inv);
  p_inv = -p_flat / q;
  const double trace_over_q = (P[0] + P[1 + N]) / q;
  for (int k = 0; k < N; ++k) p_inv(k + N * k) += trace_over_q;
  const auto J = block.determinant_form.template topLeftCorner<L, L>();
  const VecL jx = J * xv;
  Eigen::Map<VecL> g(gradient);
  g = block.linear_cost.template head<L>() - (2.0 / q) * jx;
  if (hessian == nullptr) return true;
  Eigen::Map<MatL> h(hessian);
  h = (4.0 / (q * q)) * (jx * jx.transpose()) - (2.0 / q) * J;
  if (hessian_inverse == nullptr) return true;
  Eigen::Map<MatL> h_inverse(hessian_inverse);
  h_inverse = xv * xv.transpose() - (0.5 * q) * block.determinant_form_inverse.template topLeftCorner<L, L>();
  return true;
}

/// Generalized eigenvalues of the pencil (D, P) of an HHM block, flat as in hermitian_2x2_det.
/// In the Lorentz coordinates of a 2x2 Hermitian matrix, u = (a, b, c, d) with
/// H = [[a + b, c + i d], [c - i d, a - b]] and <u, v> = a a' - b b' - c c' - d d' (so
/// det H = <u, u>),
///   det(P + alpha D) / det P = 1 + 2 alpha <u, v> / q + alpha^2 <v, v> / q = (1 + alpha nu_1)(1 + alpha nu_2),
/// q = det P, each nu repeated N / 2 times. The discriminant <u, v>^2 - <u, u><v, v> is formed
/// as |a v_s - a' u_s|^2 - |u_s x v_s|^2 (Lagrange's identity, u_s = (b, c, d)), which vanishes
/// exactly for D = c P rather than by cancellation, so the roots keep full precision where they
/// are close. The larger root in magnitude from the quadratic formula, the other from the
/// product.
/// The roots nu of det(P + alpha D) / det P = 1 + 2 alpha <u, v> / q + alpha^2 <v, v> / q
/// = (1 + alpha nu_1)(1 + alpha nu_2) for Lorentz coordinates u of P and v of D (time first,
/// <u, v> = u_0 v_0 - u_s . v_s) and q = <u, u> > 0, each written `copies` times (an embedded
/// Hermitian block has every eigenvalue twice). The discriminant <u, v>^2 - <u, u><v, v> is
/// formed as |u_0 v_s - v_0 u_s|^2 - |u_s x v_s|^2 (Lagrange's identity), which vanishes exactly
/// for v = c u rather than by cancellation, so the roots keep full precision where they are
/// close. The larger root in magnitude from the quadratic formula, the other from the product.
inline void lorentz_pencil_roots(const Eigen::Vector4d& u, const Eigen::Vector4d& v, double q, int copies,
                                 double* eigenvalues) {
  const Eigen::Vector3d u_s = u.tail<3>();
  const Eigen::Vector3d v_s = v.tail<3>();
  const double inner = u(0) * v(0) - u_s.dot(v_s);
  const double v_norm = v(0) * v(0) - v_s.squaredNorm();
  const double discriminant = (u(0) * v_s - v(0) * u_s).squaredNorm() - u_s.cross(v_s).squaredNorm();
  const double half_sum = inner / q;
  const double product = v_norm / q;
  const double root = std::sqrt(std::max(0.0, discriminant)) / q;
  const double larger = half_sum + std::copysign(root, half_sum);
  const double smaller = larger != 0.0 ? product / larger : 0.0;
  for (int k = 0; k < copies; ++k) {
    eigenvalues[k] = larger;
    eigenvalues[copies + k] = smaller;
  }
}

/// Generalized eigenvalues of the pencil (D, P) of an HHM block, flat as in hermitian_2x2_det.
/// In the Lorentz coordinates of a 2x2 Hermitian matrix, u = (a, b, c, d) with
/// H = [[a + b, c + i d], [c - i d, a - b]] and <u, v> = a a' - b b' - c c' - d d' (so
/// det H = <u, u>): lorentz_pencil_roots, each nu repeated N / 2 times.
template <int N>
void hermitian_pencil_eigenvalues(const double* p, const Eigen::Matrix<double, N, N>& d,
                                  double* eigenvalues) {
  auto lorentz = [](const double* flat) {
    const double h00 = flat[0];
    const double h11 = flat[1 + N];
    double im01 = 0.0;
    if constexpr (N == 4) im01 = flat[2 + N];
    return Eigen::Vector4d(0.5 * (h00 + h11), 0.5 * (h00 - h11), flat[N], im01);
  };
  bool p_definite = false;
  const double q = hermitian_2x2_det<N>(p, p_definite);
  lorentz_pencil_roots(lorentz(p), lorentz(d.data()), q, N / 2, eigenvalues);
}

/// Generalized eigenvalues nu of (D_i, P_i), D_i = A delta_i, i.e. the eigenvalues of
/// L^-1 D_i L^-T with P_i = L L^T: P_i + alpha D_i > 0 iff 1 + alpha nu > 0 for all nu.
/// Eigenvalues of L^-1 D L^-T, given L^-1 of the Cholesky factor of P = L L^T: the generalized
/// eigenvalues of (D, P), so that P + alpha D > 0 iff 1 + alpha nu > 0 for every nu.
template <int N>
void generalized_eigenvalues(const double* chol_inverse, const Eigen::Matrix<double, N, N>& d,
                             double* eigenvalues) {
  using MatN = Eigen::Matrix<double, N, N>;
  const Eigen::Map<const MatN> linv(chol_inverse);
  const MatN left = linv * d;
  MatN k;
  k.noalias() = left * linv.transpose();
  k = 0.5 * (k + k.transpose()).eval();
  Eigen::SelfAdjointEigenSolver<MatN> solver;
  if constexpr (N <= 3) {
    solver.computeDirect(k, Eigen::EigenvaluesOnly);
  } else {
    solver.compute(k, Eigen::EigenvaluesOnly);
  }
  Eigen::Map<Eigen::Matrix<double, N, 1>> out(eigenvalues);
  out = solver.eigenvalues();
}

/// Generalized eigenvalues of (D_i, P_i) for D_i = A delta_i and P_i as last evaluated into
/// `P` (HHM blocks: closed form) and `chol_inverse` (the others).
template <int N, int L>
void step_eigenvalues(const ContactBlock& block, const double* P, const double* chol_inverse,
                      const double* delta, double* eigenvalues) {
  Eigen::Matrix<double, N, N> d;
  Eigen::Map<Eigen::Matrix<double, N * N, 1>>(d.data()).noalias() =
      ConeMap<N, L>(block.A.data()) * Eigen::Map<const Eigen::Matrix<double, L, 1>>(delta);
  if constexpr (N != 3) {  // HHM blocks are 2x2 or embedded 4x4
    if (block.hermitian_2x2) {
      hermitian_pencil_eigenvalues<N>(P, d, eigenvalues);
      return;
    }
  }
  generalized_eigenvalues<N>(chol_inverse, d, eigenvalues);
}

/// The smallest eigenvalue of P_i(x_i) and, if `vector` is given, its unit eigenvector.
template <int N, int L>
double lowest_eigen(const ContactBlock& block, const double* x, double* vector) {
  using MatN = Eigen::Matrix<double, N, N>;
  MatN p;
  Eigen::Map<Eigen::Matrix<double, N * N, 1>>(p.data()).noalias() =
      ConeMap<N, L>(block.A.data()) * Eigen::Map<const Eigen::Matrix<double, L, 1>>(x);
  Eigen::SelfAdjointEigenSolver<MatN> solver;
  const int options = vector != nullptr ? Eigen::ComputeEigenvectors : Eigen::EigenvaluesOnly;
  if constexpr (N <= 3) {
    solver.computeDirect(p, options);
  } else {
    solver.compute(p, options);
  }
  if (vector != nullptr) {
    Eigen::Map<Eigen::Matrix<double, N, 1>> out(vector);
    out = solver.eigenvectors().col(0);
  }
  return solver.eigenvalues()(0);
}

/// The one-dimensional function phi(alpha) - phi(0) = alpha c - sum w log(1 + alpha nu) along
/// a direction with generalized eigenvalues nu: exact, cheap line searches (Section IV). It is
/// written around its slope at 0, phi'(0) = c - sum w nu, given accurately by the caller (the
/// gradient times the direction): with large forces c and sum w nu are both large and their
/// difference, formed from eigenvalues, would lose every digit of the slope.
///   phi(alpha) - phi(0) = alpha phi'(0) + sum w (alpha nu - log(1 + alpha nu)),
///   phi'(alpha) = phi'(0) + sum w alpha nu^2 / (1 + alpha nu).
struct LineFunction {
  const Eigen::VectorXd* nu{nullptr};
  const Eigen::VectorXd* weights{nullptr};
  int count{0};
  double slope0{0.0};  // phi'(0)

  double max_step() const {
    double most_negative = 0.0;
    for (int e = 0; e < count; ++e) most_negative = std::min(most_negative, (*nu)(e));
    return most_negative < 0.0 ? -1.0 / most_negative : std::numeric_limits<double>::infinity();
  }
  double value(double alpha) const {
    double v = alpha * slope0;
    for (int e = 0; e < count; ++e) {
      const double z = alpha * (*nu)(e);
      v += (*weights)(e) * (z - std::log1p(z));
    }
    return v;
  }
  double first(double alpha) const {
    double v = slope0;
    for (int e = 0; e < count; ++e) {
      const double n = (*nu)(e);
      v += (*weights)(e) * alpha * n * n / (1.0 + alpha * n);
    }
    return v;
  }
  double second(double alpha) const {
    double v = 0.0;
    for (int e = 0; e < count; ++e) {
      const double r = (*nu)(e) / (1.0 + alpha * (*nu)(e));
      v += (*weights)(e) * r * r;
    }
    return v;
  }
  /// argmin over [0, upper] of the convex function, by safeguarded Newton on its derivative.
  double minimize(double upper) const;
  /// The same argmin to 1e-3 relative, by safeguarded Newton from `start` (1 for a Newton
  /// direction, whose minimizer is near 1 once the iterates are close) with both derivatives from
  /// one division per eigenvalue: for a Newton method's step, where the exact minimizer buys
  /// nothing (on gfo bench's random grasps the dual start took the same iterations as with
  /// 1e-10, in 3.5 to 5.4 passes per search instead of 7.9 to 10.9).
  double minimize_from(double start, double upper) const;
};

/// Damped Newton step of Nesterov-Nemirovski, as in (39): 2 / (1 + 2 lambda + sqrt(1 + 4 lambda)),
/// the cancellation-free form of (1 + 2 lambda - sqrt(1 + 4 lambda)) / (2 lambda^2).
inline double estimated_step(double lambda) {
  return 2.0 / (1.0 + 2.0 * lambda + std::sqrt(1.0 + 4.0 * lambda));
}

// Shared pieces of the algorithms (solver.cpp).
void project_onto_null_space(const Formulation& f, Eigen::VectorXd& v);
void project_onto_constraints(const Formulation& f, Eigen::VectorXd& x);
/// Tr((A delta)^2) in the weighted trace inner product: how far P moves with the forces.
double matrix_norm2(const Formulation& f, const Eigen::VectorXd& delta);
/// ||G x - w|| [N, N m].
double residual_norm(const Formulation& f, const Eigen::VectorXd& x);
/// Records w.x as the solution, with the contact frames it is expressed in.
void store_solution(const Formulation& f, Workspace::Data& w);
bool evaluate_all(const Formulation& f, Workspace::Data& w, const Eigen::VectorXd& x,
                  bool with_hessian);
/// b - a^T x of inequality r at x [N or N m].
double inequality_slack(const Formulation& f, const ForceInequality& inequality,
                        const Eigen::VectorXd& x);
bool strictly_inside_inequalities(const Formulation& f, const Workspace::Data& w,
                                  const Eigen::VectorXd& x);
/// The Newton direction d at w.x (evaluated with its Hessian) into w.newton_dir, its g-length
/// into w.decrement and the multipliers of the wrench constraints into w.multipliers; the step
/// is -d. With `primal_residual` (G~ x - w~), -d also moves x onto G x = w (infeasible start).
bool compute_newton_direction(const Formulation& f, Workspace::Data& w,
                              const Eigen::Matrix<double, 6, 1>* primal_residual = nullptr);
/// G~ x - w~ in the orthonormalized rows (zero beyond the rank).
Eigen::Matrix<double, 6, 1> primal_residual(const Formulation& f, const Eigen::VectorXd& x);
/// Factors Gamma = G~ H^-1 G~^T (its unused diagonal beyond the rank set to 1), with a shift at
/// its rounding level where rounding leaves it indefinite. False when even that fails.
bool factor_schur_complement(const Formulation& f, Eigen::Matrix<double, 6, 6>& gamma,
                             Eigen::LLT<Eigen::Matrix<double, 6, 6>>& llt);
/// A certified bound on Phi(w.x) - Phi* (for the wrench G x) from the dual point built from
/// w.multipliers (and, with extra inequalities, their multipliers w.inequality_multipliers, which
/// the interior point sets): +infinity when that point is not dual feasible. Needs w.x evaluated
/// and compute_newton_direction done there.
double duality_gap(const Formulation& f, Workspace::Data& w);
/// Whether w.x is certified optimal under the settings' rule: its duality gap (into `gap`) within
/// the tolerance, and G x = w to 1e-10 relative.
bool certify(const Formulation& f, const SolverSettings& s, Workspace::Data& w, double& gap);
/// The gap of the dual point of w.multipliers and w.inequality_multipliers as they are (the
/// second half of duality_gap). Needs w.x evaluated.
double gap_at_multipliers(const Formulation& f, Workspace::Data& w);
/// Whether `gap` certifies w.x under the settings' rule (the test of certify()).
bool gap_certifies(const Formulation& f, const SolverSettings& s, const Workspace::Data& w, double gap);
/// Generalized eigenvalues of (A delta, P) per block, P as last evaluated by evaluate_all, into
/// w.eig_values.
void compute_step_eigenvalues(const Formulation& f, Workspace::Data& w,
                              const Eigen::VectorXd& delta);
void compute_reduced_basis(const Formulation& f, Workspace::Data& w);
double min_eigenvalue_at(const Formulation& f, Workspace::Data& w, const Eigen::VectorXd& x,
                         int* block_index, Eigen::Vector4d* eigenvector);

// Initial points (initial_point.cpp): a strictly admissible x in w.x, or infeasible.
struct InitialPointOutcome {
  bool found{false};
  bool certified_infeasible{false};
  InitialPointMethod method{InitialPointMethod::han};
  int iterations{0};
  bool evaluated{false};  // w holds the evaluation of w.x with its Hessian
};
InitialPointOutcome find_initial_point(const Formulation& f, const SolverSettings& s,
                                       Workspace::Data& w);

// Algorithm 5 and the dual (interior_point.cpp, dual_newton.cpp).
SolveResult run_interior_point(const Formulation& f, const SolverSettings& s, Workspace::Data& w);
/// Where the dual starts: a = 0, the multipliers of P(w.x) (previous forces, already evaluated),
/// or the multipliers the last dual solve ended with (kept in w).
enum class DualStart : std::uint8_t { zero, from_forces, from_multipliers };
/// An initial point from the dual of an HHM formulation (no force inequalities), in closed form:
/// Newton on the multipliers a from a = 0, first for a tenth of the wrench, then for the wrench,
/// until its decrement is below `tolerance`, or `budget` iterations ran (both stages), or it is
/// still above 1 `stall_iteration` steps into the second stage (the far-off optimum of a grasp
/// whose forces must be huge, which the dual approaches by a constant factor per step); then
/// x(a) moved onto G x = w. True with w.x strictly admissible
/// and evaluated with its Hessian; false (w.x undefined) where that point leaves a cone or the
/// dual cannot step.
bool dual_initial_point(const Formulation& f, Workspace::Data& w, double tolerance, int budget,
                        int stall_iteration, int& iterations);
/// Whether the multipliers kept from the last dual solve are dual feasible for this formulation.
bool dual_multipliers_admissible(const Formulation& f, Workspace::Data& w);
SolveResult run_dual_newton(const Formulation& f, const SolverSettings& s, Workspace::Data& w,
                            DualStart start);

}  // namespace handrig::gfo
