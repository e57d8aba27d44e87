// Section V: strictly admissible initial forces for Algorithms 1-5, in the reduced coordinates
// x = x0 + V y of Section IV-C (x0 the minimum-norm solution of G x = w, V an orthonormal basis
// of the null space of G).
#include "workspace_data.hpp"

#include <algorithm>
#include <cmath>

namespace handrig::gfo {

void compute_reduced_basis(const Formulation& f, Workspace::Data& w) {
  const int r = f.wrench_rank();
  w.rows_t.leftCols(r) = f.wrench_rows().topRows(r).transpose();
  w.qr.compute(w.rows_t.leftCols(r));
  w.qr.householderQ().evalTo(w.q_full, w.qr_work);
  // G~ = R^T Q1^T, so the minimum-norm solution of G~ x = w~ is Q1 R^-T w~.
  SmallVector z = f.wrench_rhs().head(r);
  w.qr.matrixQR().topLeftCorner(r, r).triangularView<Eigen::Upper>().transpose().solveInPlace(z);
  w.x0.noalias() = w.q_full.leftCols(r) * z;
}

double min_eigenvalue_at(const Formulation& f, Workspace::Data& w, const Eigen::VectorXd& x,
                         int* block_index, Eigen::Vector4d* eigenvector) {
  double lowest = std::numeric_limits<double>::infinity();
  int index = 0;
  Eigen::Vector4d vector = Eigen::Vector4d::Zero();
  for (const ContactBlock& block : f.blocks()) {
    const double value = with_block_shape(block, [&](auto n, auto l) {
      return lowest_eigen<decltype(n)::value, decltype(l)::value>(
          block, x.data() + block.x_offset, eigenvector != nullptr ? vector.data() : nullptr);
    });
    if (value < lowest) {
      lowest = value;
      if (block_index != nullptr) *block_index = index;
      if (eigenvector != nullptr) *eigenvector = vector;
    }
    ++index;
  }
  (void)w;
  return lowest;
}

namespace {

// The smallest eigenvalue of every block and the slack of every extra inequality: the margin by
// which x is admissible (> 0 iff strictly admissible).
double admissibility_margin(const Formulation& f, Workspace::Data& w, const Eigen::VectorXd& x) {
  double margin = min_eigenvalue_at(f, w, x, nullptr, nullptr);
  for (const ForceInequality& inequality : w.inequalities) {
    margin = std::min(margin, inequality_slack(f, inequality, x));
  }
  return margin;
}

// The minimal eigenvalue of every block at x and its unit eigenvector, into lambdas/vectors.
void block_min_eigen(const Formulation& f, const Eigen::VectorXd& x, Eigen::VectorXd& lambdas,
                     Eigen::VectorXd& vectors) {
  int index = 0;
  for (const ContactBlock& block : f.blocks()) {
    lambdas(index) = with_block_shape(block, [&](auto n, auto l) {
      return lowest_eigen<decltype(n)::value, decltype(l)::value>(
          block, x.data() + block.x_offset, vectors.data() + 4 * index);
    });
    ++index;
  }
}

// Algorithm 6: y(k+1) = y(k) + alpha_k grad_y lambda_n(P(y)). lambda_n = min over the blocks is
// concave but not smooth where several blocks share the minimum (in a symmetric grasp all do);
// there the gradient of one block alone zigzags, so the direction sums the gradients of the
// blocks within 10% of the minimum (a subgradient combination). The step doubles while the
// minimal eigenvalue grows, up to a margin as large as the initial violation, so that the
// algorithm starts well inside the cones rather than on their boundary.
bool gradient_method(const Formulation& f, Workspace::Data& w, int budget, int& iterations) {
  const int kl = f.force_dim();
  const int q = kl - f.wrench_rank();
  const int k = f.contact_count();
  w.x = w.x0;
  Eigen::VectorXd& lambdas = w.log_det;        // per-contact scratch, k entries
  Eigen::VectorXd& vectors = w.hessian;        // 4 slots per contact of the 16 available
  Eigen::VectorXd& direction = w.x_scratch;
  auto min_at = [&](const Eigen::VectorXd& x) { return min_eigenvalue_at(f, w, x, nullptr, nullptr); };
  block_min_eigen(f, w.x, lambdas, vectors);
  double lambda = lambdas.head(k).minCoeff();
  const double target = std::max(std::abs(lambda), 1e-9);
  for (iterations = 0; iterations < budget; ++iterations) {
    if (lambda > 0.0) return true;
    if (q == 0) return false;
    w.gradient.setZero();
    const double band = lambda + 0.1 * std::abs(lambda) + 1e-15;
    int index = 0;
    for (const ContactBlock& block : f.blocks()) {
      if (lambdas(index) <= band) {
        const int n = block.block_dim;
        const auto omega = vectors.segment(4 * index, n);
        for (int j = 0; j < block.force_dim; ++j) {
          // omega^T A_j omega, the derivative of the block's minimal eigenvalue (Theorem 1).
          double derivative = 0.0;
          for (int c = 0; c < n; ++c) {
            for (int r = 0; r < n; ++r) derivative += omega(r) * block.A(r + n * c, j) * omega(c);
          }
          w.gradient(block.x_offset + j) = derivative;
        }
      }
      ++index;
    }
    auto gy = w.y_grad.head(q);
    gy.noalias() = w.q_full.rightCols(q).transpose() * w.gradient;
    const double norm = gy.norm();
    if (!(norm > 1e-14)) return false;
    // (Eigen evaluates an expression operand of a product into a heap temporary: scale after.)
    direction.noalias() = w.q_full.rightCols(q) * gy;
    direction /= norm;
    auto value_at = [&](double alpha) {
      w.x_trial = w.x + alpha * direction;
      return min_at(w.x_trial);
    };
    double best_step = 0.0;
    double best = lambda;
    double step = std::abs(lambda);
    for (int expansion = 0; expansion < 40; ++expansion) {
      const double value = value_at(step);
      if (!(value > best)) break;  // concave: past its maximum along this line
      best = value;
      best_step = step;
      if (best >= target) break;
      step *= 2.0;
    }
    if (best_step == 0.0 || best <= 0.0) {
      // Not admissible along the doubling steps: locate the maximum along the line (golden
      // section on the bracket, coarse: this is only the direction's best point).
      constexpr double kGolden = 0.6180339887498949;
      double lo = 0.5 * best_step;
      double hi = best_step == 0.0 ? step : 2.0 * best_step;
      double a = hi - kGolden * (hi - lo);
      double b = lo + kGolden * (hi - lo);
      double fa = value_at(a);
      double fb = value_at(b);
      for (int g = 0; g < 30; ++g) {
        if (fa < fb) {
          lo = a; a = b; fa = fb; b = lo + kGolden * (hi - lo); fb = value_at(b);
        } else {
          hi = b; b = a; fb = fa; a = hi - kGolden * (hi - lo); fa = value_at(a);
        }
      }
      if (std::max(fa, fb) > best) {
        best = std::max(fa, fb);
        best_step = fa > fb ? a : b;
      }
    }
    if (!(best > lambda + 1e-13 * (1.0 + std::abs(lambda)))) return false;  // stalled
    w.x += best_step * direction;
    block_min_eigen(f, w.x, lambdas, vectors);
    lambda = lambdas.head(k).minCoeff();
  }
  return lambda > 0.0;
}

// Han's barrier t s - sum w log det(P_i(x) + s I) - sum log(b - a^T x + s) at (x, s). With
// `derivatives`, per contact: the gradient in x (w.gradient), the l x l Hessian in x with the
// contact's inequalities folded in (compact, at the start of the contact's 16 slots of
// w.hessian) and the mixed derivative in (x, s) (w.euclid_dir); the s-derivatives in `terms`.
// No inverse Hessian: both Newton steps of the phase I factor their own systems (with the
// inequalities folded in, which an inverse of the cone's Hessian alone would miss).
// Returns false outside the domain.
struct HanTerms {
  double value{0.0};
  double gradient_s{0.0};  // d/ds
  double hessian_ss{0.0};  // d2/ds2
};
// An HHM block's shifted barrier in closed form. The identity lies in the span of the block's
// cone map: P(x_I) = I for x_I = J^-1 t, t the gradient of the half trace (h00 + h11) / 2 (in
// the Lorentz coordinates of hermitian_pencil_eigenvalues, t^T J^-1 t = 1). So
// P(x) + s I = P(y), y = x + s x_I, and the block's term -w log det(P + s I) is -log q(y),
// q = y^T J y: the unshifted barrier of evaluate_hermitian_contact at y, whose derivatives in
// (x, s) follow by the chain rule (dy/ds = x_I):
//   g_x = -2 J y / q,   H_xx = (2 / q^2)(2 (J y)(J y)^T - q J),   h_xs = H_xx x_I,
//   d/ds = x_I . g_x,   d2/ds2 = x_I^T H_xx x_I,   and H_xx^-1 = y y^T - (q / 2) J^-1
// (into the block's slots of w.hessian_inverse). No Cholesky factor.
template <int N, int L>
bool han_evaluate_hermitian(const ContactBlock& block, const double* x, double s, double* P,
                            double& log_det, double* gradient, double* hessian,
                            double* hessian_inverse, double* mixed, double& gradient_s,
                            double& hessian_ss, bool& closed_form) {
  using VecL = Eigen::Matrix<double, L, 1>;
  using MatL = Eigen::Matrix<double, L, L>;
  const ConeMap<N, L> A(block.A.data());
  const auto J = block.determinant_form.template topLeftCorner<L, L>();
  const auto J_inverse = block.determinant_form_inverse.template topLeftCorner<L, L>();
  const VecL half_trace = 0.5 * (A.row(0) + A.row(1 + N)).transpose();
  const VecL x_identity = J_inverse * half_trace;
  const VecL y = Eigen::Map<const VecL>(x) + s * x_identity;
  Eigen::Map<Eigen::Matrix<double, N * N, 1>>(P).noalias() = A * y;
  bool positive_definite = false;
  const double q = hermitian_2x2_det<N>(P, positive_definite);
  if (!positive_definite) return false;
  // Near the cone's boundary relative to the forces' size (the repro whose admissible forces are
  // unbounded drives them to 1e10 N), y y^T and (q / 2) J^-1 cancel in H^-1: there the block
  // takes the Cholesky kernel (false with `closed_form`, and the caller evaluates it so).
  closed_form = q > 1e-6 * y.dot(J.cwiseAbs() * y);
  if (!closed_form) return true;
  log_det = 0.5 * N * std::log(q);
  if (hessian == nullptr) return true;
  const VecL jy = J * y;
  Eigen::Map<VecL> g(gradient);
  g = (-2.0 / q) * jy;
  Eigen::Map<MatL> h(hessian);
  h = (4.0 / (q * q)) * (jy * jy.transpose()) - (2.0 / q) * J;
  Eigen::Map<MatL> h_inverse(hessian_inverse);
  h_inverse = y * y.transpose() - (0.5 * q) * J_inverse;
  Eigen::Map<VecL> h_xs(mixed);
  h_xs.noalias() = h * x_identity;
  gradient_s = x_identity.dot(g);
  hessian_ss = x_identity.dot(h_xs);
  return true;
}

bool han_evaluate(const Formulation& f, Workspace::Data& w, const Eigen::VectorXd& x, double s,
                  double t, bool derivatives, HanTerms& terms) {
  terms = HanTerms{t * s, t, 0.0};
  Eigen::VectorXd& g_x = w.gradient;
  Eigen::VectorXd& h_xs = w.euclid_dir;
  int index = 0;
  for (const ContactBlock& block : f.blocks()) {
    double log_det = 0.0;
    const bool ok = with_block_shape(block, [&](auto n_const, auto l_const) {
      constexpr int N = decltype(n_const)::value;
      constexpr int L = decltype(l_const)::value;
      w.han_closed_form[static_cast<std::size_t>(index)] = 0;
      if constexpr (N != 3) {
        if (block.hermitian_2x2 && w.han_closed_form_allowed) {
          double gradient_s = 0.0;
          double hessian_ss = 0.0;
          bool closed_form = false;
          if (!han_evaluate_hermitian<N, L>(block, x.data() + block.x_offset, s, w.P.data() + block.flat_offset,
                                            log_det, g_x.data() + block.x_offset,
                                            derivatives ? w.hessian.data() + 16 * index : nullptr,
                                            w.hessian_inverse.data() + 16 * index,
                                            h_xs.data() + block.x_offset, gradient_s, hessian_ss,
                                            closed_form)) {
            return false;
          }
          if (closed_form) {
            w.han_closed_form[static_cast<std::size_t>(index)] = 1;
            terms.gradient_s += gradient_s;
            terms.hessian_ss += hessian_ss;
            return true;
          }
        }
      }
      if (!evaluate_contact<N, L>(block, x.data() + block.x_offset, w.P.data() + block.flat_offset,
                                  w.P_inv.data() + block.flat_offset,
                                  w.chol_inverse.data() + block.flat_offset, log_det,
                                  g_x.data() + block.x_offset,
                                  derivatives ? w.hessian.data() + 16 * index : nullptr,
                                  nullptr, s)) {
        return false;
      }
      if (!derivatives) return true;
      // The objective is s alone: remove the linear cost the kernel adds.
      g_x.segment<L>(block.x_offset) -= block.linear_cost.template head<L>();
      using MatN = Eigen::Matrix<double, N, N>;
      const Eigen::Map<const MatN> f_inv(w.P_inv.data() + block.flat_offset);
      const MatN f_inv2 = f_inv * f_inv;
      const ConeMap<N, L> A(block.A.data());
      h_xs.segment<L>(block.x_offset).noalias() =
          block.weight * (A.transpose() * Eigen::Map<const Eigen::Matrix<double, N * N, 1>>(f_inv2.data()));
      terms.hessian_ss += block.weight * f_inv2.trace();
      terms.gradient_s -= block.weight * f_inv.trace();
      return true;
    });
    if (!ok) return false;
    terms.value -= block.weight * log_det;
    ++index;
  }
  for (const ForceInequality& inequality : w.inequalities) {
    const double slack = inequality_slack(f, inequality, x) + s;
    if (!(slack > 0.0)) return false;
    terms.value -= std::log(slack);
    if (!derivatives) continue;
    const ContactBlock& block = f.blocks()[static_cast<std::size_t>(inequality.contact)];
    const int l = block.force_dim;
    const auto a = inequality.coefficients.head(l);
    Eigen::Map<Eigen::MatrixXd> h(w.hessian.data() + 16 * inequality.contact, l, l);
    h.noalias() += a * a.transpose() / (slack * slack);
    g_x.segment(block.x_offset, l) += a / slack;
    h_xs.segment(block.x_offset, l) -= a / (slack * slack);
    terms.hessian_ss += 1.0 / (slack * slack);
    terms.gradient_s -= 1.0 / slack;
  }
  return true;
}

// The barrier's Newton step (w.x_scratch in x, `step_s` in s) on G x = w, in the paper's dense
// reduced coordinates x = x0 + V y: the (q + 1)-square Hessian V^T H V assembled and factored,
// O(k^3). The artificial identity of (45) can lie in the span of the other base matrices (three
// fingers squeezing equally make P grow like I): then this Hessian is singular, the
// "singularity problem" the paper mentions. A small Levenberg shift keeps the Newton direction
// a descent direction there.
bool han_step_reduced(const Formulation& f, Workspace::Data& w, const HanTerms& terms,
                      double& step_s, double& decrement2) {
  const int q = f.force_dim() - f.wrench_rank();
  auto V = w.q_full.rightCols(q);
  w.hv.leftCols(q + 1).setZero();
  int index = 0;
  for (const ContactBlock& block : f.blocks()) {
    const int l = block.force_dim;
    const Eigen::Map<const Eigen::MatrixXd> h(w.hessian.data() + 16 * index, l, l);
    w.hv.block(block.x_offset, 0, l, q).noalias() = h * V.middleRows(block.x_offset, l);
    w.hv.block(block.x_offset, q, l, 1) = w.euclid_dir.segment(block.x_offset, l);
    ++index;
  }
  auto H = w.y_hessian.topLeftCorner(q + 1, q + 1);
  H.topLeftCorner(q, q).noalias() = V.transpose() * w.hv.leftCols(q);
  H.block(0, q, q, 1).noalias() = V.transpose() * w.hv.col(q);
  H.block(q, 0, 1, q) = H.block(0, q, q, 1).transpose();
  H(q, q) = terms.hessian_ss;
  auto gradient = w.y_grad.head(q + 1);
  gradient.head(q).noalias() = V.transpose() * w.gradient;
  gradient(q) = terms.gradient_s;
  auto step = w.y_step.head(q + 1);
  w.hv.topLeftCorner(q + 1, q + 1) = H;  // H is factored in place below
  const double scale = 1e-12 * (1.0 + H.diagonal().cwiseAbs().maxCoeff());
  bool factored_ok = false;
  for (double shift = 0.0; shift < 1e6 * scale && !factored_ok; shift = shift == 0.0 ? scale : 100.0 * shift) {
    H = w.hv.topLeftCorner(q + 1, q + 1);
    H.diagonal().array() += shift;
    Eigen::Ref<Eigen::MatrixXd> factored(H);  // factored in place: no allocation
    const Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(factored);
    if (llt.info() == Eigen::Success) {
      step = -gradient;
      llt.solveInPlace(step);
      factored_ok = true;
    }
  }
  if (!factored_ok) return false;
  decrement2 = -gradient.dot(step);
  w.x_scratch.noalias() = V * step.head(q);
  step_s = step(q);
  return true;
}

// The same Newton step in the block structure, O(k): with H the block-diagonal Hessian in x,
// h the mixed derivatives and G = G~ the wrench rows, the KKT system
//   H dx + h ds + G^T nu = -g_x,   h^T dx + h_ss ds = -g_s,   G dx = 0
// is eliminated per contact (u = H^-1 g_x, v = H^-1 h, M = H^-1 G^T) down to the 6x6
// Gamma = G H^-1 G^T of the solve's own Newton steps and a scalar for ds:
//   ds = (-g_s + h.u - a^T Gamma^-1 b) / (h_ss - h.v + a^T Gamma^-1 a),  a = G v, b = G u,
//   nu = -Gamma^-1 (b + a ds),   dx = -(u + v ds + M nu).
// The scalar is the curvature in s on the null space of G: zero in the singularity problem of
// the dense form, where the same Levenberg floor keeps ds a descent step.
bool han_step_blocks(const Formulation& f, Workspace::Data& w, const HanTerms& terms,
                     double& step_s, double& decrement2) {
  Eigen::VectorXd& u = w.newton_dir;
  Eigen::VectorXd& v = w.x_trial;
  w.gamma.setZero();
  Eigen::Matrix<double, 6, 1> a = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
  double h_u = 0.0;
  double h_v = 0.0;
  int index = 0;
  for (const ContactBlock& block : f.blocks()) {
    const bool ok = with_block_shape(block, [&](auto, auto l_const) {
      constexpr int L = decltype(l_const)::value;
      using MatL = Eigen::Matrix<double, L, L>;
      // H_i^-1: in closed form for an HHM block (han_evaluate_hermitian), unless an inequality of
      // this contact is folded into its Hessian or the block is too near its cone's boundary;
      // otherwise solves with the Cholesky factor of H_i.
      bool closed_form = w.han_closed_form[static_cast<std::size_t>(index)] != 0;
      for (const ForceInequality& inequality : w.inequalities) closed_form = closed_form && inequality.contact != index;
      const auto rows = f.wrench_rows().template middleCols<L>(block.x_offset);
      const auto mixed = w.euclid_dir.segment<L>(block.x_offset);
      auto u_i = u.segment<L>(block.x_offset);
      auto v_i = v.segment<L>(block.x_offset);
      Eigen::Matrix<double, L, 6> m;
      if (closed_form) {
        const Eigen::Map<const MatL> h_inverse(w.hessian_inverse.data() + 16 * index);
        // (-y and x_I in exact arithmetic, but the products keep u and v consistent with the
        // rounded H^-1 that Gamma is built from: the exact values lost the 163x repro's optimum.)
        u_i.noalias() = h_inverse * w.gradient.segment<L>(block.x_offset);
        v_i.noalias() = h_inverse * mixed;
        m.noalias() = h_inverse * rows.transpose();
      } else {
        const Eigen::Map<const MatL> h(w.hessian.data() + 16 * index);
        const Eigen::LLT<MatL> llt(h);
        if (llt.info() != Eigen::Success) return false;
        u_i = llt.solve(w.gradient.segment<L>(block.x_offset));
        v_i = llt.solve(mixed);
        m = llt.solve(rows.transpose());
      }
      w.hinv_rows.template middleRows<L>(block.x_offset) = m;
      w.gamma.noalias() += rows * m;
      a.noalias() += rows * v_i;
      b.noalias() += rows * u_i;
      h_u += mixed.dot(u_i);
      h_v += mixed.dot(v_i);
      return true;
    });
    if (!ok) return false;
    ++index;
  }
  Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt;
  if (!factor_schur_complement(f, w.gamma, llt)) return false;
  const Eigen::Matrix<double, 6, 1> gamma_a = llt.solve(a);
  const Eigen::Matrix<double, 6, 1> gamma_b = llt.solve(b);
  double curvature = terms.hessian_ss - h_v + a.dot(gamma_a);
  const double floor = 1e-12 * (1.0 + std::abs(terms.hessian_ss));
  if (!(curvature > floor)) curvature = floor;
  step_s = (-terms.gradient_s + h_u - a.dot(gamma_b)) / curvature;
  const Eigen::Matrix<double, 6, 1> nu = -(gamma_b + gamma_a * step_s);
  w.x_scratch = -(u + step_s * v);
  w.x_scratch.noalias() -= w.hinv_rows * nu;
  decrement2 = -(w.gradient.dot(w.x_scratch) + terms.gradient_s * step_s);
  return std::isfinite(decrement2);
}

// Han et al.'s phase I (43)-(45): minimize s subject to P(x) + s I >= 0 and G x = w (and the
// extra inequalities shifted by s), by a barrier method, with the Newton steps in the reduced
// coordinates (the paper's form) or in the block structure. Ends as soon as s < 0 (then
// P(x) > -s I > 0), or with a proof that the optimum s* >= 0 from the barrier's duality gap
// s - s* <= m / t.
bool han_method(const Formulation& f, Workspace::Data& w, int budget, bool blocks, int& iterations,
                bool& certified) {
  const double barrier_count = f.weighted_dim() + static_cast<double>(w.inequalities.size());
  certified = false;
  iterations = 0;
  if (blocks) {
    w.x.setZero();
    project_onto_constraints(f, w.x);  // the smallest solution of G x = w in the B_i metric
  } else {
    w.x = w.x0;  // the minimum-norm solution, from compute_reduced_basis
  }
  const double margin = admissibility_margin(f, w, w.x);
  if (margin > 0.0) return true;
  if (budget <= 0) return false;  // no step to take (the loop below checks after its steps)
  double s = -margin + std::max(1.0, std::abs(margin));
  double t = 1.0 / std::max(1.0, std::abs(margin));
  for (int outer = 0; outer < 60; ++outer) {
    // Only a converged centring bounds s*: a centring cut short (the barrier is unbounded below
    // where the admissible forces are, as for a pure squeeze, and the trust region stops it)
    // proves nothing.
    bool centred = false;
    for (int inner = 0; inner < 100; ++inner) {
      HanTerms terms;
      if (!han_evaluate(f, w, w.x, s, t, true, terms)) return false;
      double step_s = 0.0;
      double decrement2 = 0.0;
      const bool stepped = blocks ? han_step_blocks(f, w, terms, step_s, decrement2)
                                  : han_step_reduced(f, w, terms, step_s, decrement2);
      if (!stepped) return false;
      if (decrement2 < 1e-10) {
        centred = true;
        break;
      }
      // A trust region on the force scale: where the admissible set is unbounded the barrier
      // has no minimizer and a full Newton step would jump towards infinity.
      const double reach = std::max(1.0, std::max(w.x.norm(), std::abs(s)));
      double alpha = std::min(1.0, reach / std::max(w.x_scratch.norm(), std::abs(step_s)));
      bool accepted = false;
      for (int halving = 0; halving < 60; ++halving) {
        w.x_trial.noalias() = w.x + alpha * w.x_scratch;
        HanTerms trial;
        if (han_evaluate(f, w, w.x_trial, s + alpha * step_s, t, false, trial) &&
            trial.value <= terms.value - 0.25 * alpha * decrement2) {
          accepted = true;
          break;
        }
        alpha *= 0.5;
      }
      if (!accepted) break;
      s += alpha * step_s;
      std::swap(w.x, w.x_trial);
      ++iterations;
      // Admissible once on G x = w to working precision: the steps hold G x = w only up to
      // rounding, which can exceed the cone margin of the first point with s < 0.
      if (s < 0.0) {
        w.x_trial = w.x;
        project_onto_constraints(f, w.x_trial);
        if (admissibility_margin(f, w, w.x_trial) > 0.0) {
          std::swap(w.x, w.x_trial);
          return true;
        }
      }
      if (iterations >= budget) return false;
    }
    // Centred: s* >= s - m / t. A non-negative bound proves there is no strictly admissible x.
    if (centred && s - barrier_count / t > 0.0) {
      certified = true;
      return false;
    }
    if (centred && t > 1e14) {
      // Any admissible force would have a cone margin below 1e-12 of the forces' scale.
      certified = true;
      return false;
    }
    t *= 10.0;
  }
  return false;
}

// The best point on the ray x0 + tau z: x0 the smallest solution of G x = w in the metric of the
// B_i, z the cone centres (P_i(c_i) = C_i^-1, the minimizer of contact i's own term of Phi) with
// their part outside the null space of G removed, an internal squeeze. Where z is strictly inside
// every cone, P(x0) + tau P(z) > 0 for all tau beyond the largest -nu, nu the generalized
// eigenvalues of (P(x0), P(z)), and Phi along the ray is
//   Phi(tau) = const + tau Tr(C P(z)) - sum w log(nu + tau),
// convex, with its minimizer found from these eigenvalues alone. Every step is per contact, O(k).
bool centre_ray(const Formulation& f, Workspace::Data& w) {
  Eigen::VectorXd& z = w.x_trial;
  z.setZero();
  for (const ContactBlock& block : f.blocks()) {
    z(block.x_offset + 2) = block.weight * block.block_dim / block.linear_cost(2);
  }
  project_onto_null_space(f, z);
  if (!evaluate_all(f, w, z, false)) return false;  // the squeeze leaves some cone
  w.x.setZero();
  project_onto_constraints(f, w.x);  // x0
  double slope = 0.0;
  for (const ContactBlock& block : f.blocks()) {
    slope += block.linear_cost.head(block.force_dim).dot(z.segment(block.x_offset, block.force_dim));
  }
  if (!(slope > 0.0)) return false;
  compute_step_eigenvalues(f, w, w.x);  // of (P(x0), P(z)): P(z) is the one evaluated
  const int count = f.eigen_count();
  const auto nu = w.eig_values.head(count);
  const auto weights = w.eig_weights.head(count);
  auto derivative = [&](double tau) { return slope - (weights.array() / (nu.array() + tau)).sum(); };
  // Bracket the root of Phi'(tau) in (-min nu, hi): Phi' -> -infinity at the pole and > 0 far out.
  const double pole = -nu.minCoeff();
  double lo = pole;
  double step = std::max(1.0, std::abs(pole));
  double hi = pole + step;
  for (int expansion = 0; expansion < 200 && !(derivative(hi) > 0.0); ++expansion) {
    lo = hi;
    step *= 2.0;
    hi = pole + step;
  }
  if (!(derivative(hi) > 0.0)) return false;
  for (int bisection = 0; bisection < 200 && hi - lo > 1e-12 * std::max(1.0, std::abs(hi)); ++bisection) {
    const double mid = 0.5 * (lo + hi);
    (derivative(mid) > 0.0 ? hi : lo) = mid;
  }
  w.x += hi * z;
  return evaluate_all(f, w, w.x, true) && strictly_inside_inequalities(f, w, w.x);
}

// Below this t = n / Tr(C P) the initial point is too far from central (its forces more than
// about 30 times the central ones) for the algorithm to start from it: follow_cost_path goes first.
constexpr double kCentralEnough = 0.03;

// Follows the central path of the cost weight, x*(t) = argmin t Tr(C P) - log det P on
// G x = w, from the t at which the initial point is about central (in one dimension
// x*(t) = n / (t c), so t = n / Tr(C P)) up to t = 1 by tenfold steps, centring each to a Newton
// decrement below 1/2. An initial point whose forces are far above the optimum's (Han's phase I
// lets them grow inside its trust region; the centre ray can overshoot) otherwise costs Newton's
// damped phase about one unit of Phi per step, hundreds of steps where Phi is in the
// thousands; along the path every step is in Newton's fast region. Each step is a Newton step
// of the block-diagonal problem through the 6x6 Schur complement: O(k). The iterate stays
// strictly admissible and on G x = w. Returns the Newton steps taken.
// `touched` says whether it changed the evaluation held in w (it does not where it returns
// before its first centring).
int follow_cost_path(const Formulation& f, Workspace::Data& w, int budget, bool& touched) {
  touched = false;
  if (!w.inequalities.empty()) return 0;  // the interior point method keeps its own barrier
  double linear = 0.0;
  for (const ContactBlock& block : f.blocks()) {
    linear += block.linear_cost.head(block.force_dim).dot(w.x.segment(block.x_offset, block.force_dim));
  }
  if (!(linear > 0.0)) return 0;
  double t = f.weighted_dim() / linear;
  // Close enough to central for the algorithm itself: its damped Newton steps with an exact line
  // search cost less than the path's stages from a start whose forces are within about 30 times
  // the central ones. Measured on gfo bench's random grasps (k = 3, 5, 10): Newton steps of the
  // initial point and the solve together, 12.9 / 12.7 / 12.1 with the path from t < 0.5, and
  // 12.0 / 11.2 / 10.2 from t < 0.03; below 0.01 the far starts cost more than they save.
  if (!(t < kCentralEnough)) return 0;
  touched = true;
  // Already in Newton's quadratic region of the problem itself (the centre ray often is).
  if (!evaluate_all(f, w, w.x, true) || !compute_newton_direction(f, w) || w.decrement < 0.5) return 0;
  t = std::max(t, 1e-12);
  Eigen::VectorXd& delta = w.x_scratch;
  LineFunction line{&w.eig_values, &w.eig_weights, f.eigen_count(), 0.0};
  int steps = 0;
  while (t < 1.0 && steps < budget) {
    for (int inner = 0; inner < 20 && steps < budget; ++inner) {
      if (!evaluate_all(f, w, w.x, true)) return steps;
      for (const ContactBlock& block : f.blocks()) {  // the gradient of t Tr(C P) - log det P
        w.gradient.segment(block.x_offset, block.force_dim) +=
            (t - 1.0) * block.linear_cost.head(block.force_dim);
      }
      if (!compute_newton_direction(f, w)) return steps;
      if (w.decrement < 0.5) break;
      delta = -w.newton_dir;
      project_onto_null_space(f, delta);
      compute_step_eigenvalues(f, w, delta);
      line.slope0 = w.gradient.dot(delta);
      double alpha = line.minimize(std::numeric_limits<double>::infinity());
      // At small t the path's objective is nearly flat far along an unbounded (squeezing)
      // direction: its slope there, t c.delta, is lost in rounding and the search can run off to
      // alpha = infinity, from which no halving comes back (the path then stopped after one step,
      // its point far from central, and the solve failed: two of gfo bench's random grasps). The
      // damped Newton step 1 / (1 + d2) decreases a self-concordant function.
      if (!std::isfinite(alpha)) alpha = 1.0 / (1.0 + w.decrement);
      bool accepted = false;
      for (int halving = 0; halving < 30 && !accepted && alpha > 0.0; ++halving) {
        w.x_trial = w.x + alpha * delta;
        project_onto_constraints(f, w.x_trial);
        accepted = evaluate_all(f, w, w.x_trial, false);
        if (!accepted) alpha *= 0.5;
      }
      if (!accepted) return steps;
      std::swap(w.x, w.x_trial);
      ++steps;
    }
    t *= 10.0;
  }
  return steps;
}

}  // namespace

namespace {
// Han's phase I with the closed-form HHM kernel: the steps it may take before the Cholesky
// kernel takes over (the random grasps of gfo bench need 5 on average).
constexpr int kHanClosedFormBudget = 40;
// The dual start: its decrement at which the primal algorithm takes over (one Newton step of
// the algorithm then reaches the tight tolerance), the iterations it may take, and the
// iteration after which a decrement still above 1 means a far-off optimum. Chosen on gfo bench's
// random grasps (docs/gfo.md, "Initial points"): budgets of 8 to 30 and stall tests from 6 to 10
// were measured, and larger budgets cost the grasps that never converge more than they save.
constexpr double kDualStartTolerance = 1e-6;
constexpr int kDualStartBudget = 20;
constexpr int kDualStartStall = 10;
InitialPointOutcome find_admissible_point(const Formulation& f, const SolverSettings& s, Workspace::Data& w);
}  // namespace

InitialPointOutcome find_initial_point(const Formulation& f, const SolverSettings& s,
                                       Workspace::Data& w) {
  InitialPointOutcome outcome = find_admissible_point(f, s, w);
  if (outcome.found && s.initial_point == InitialPointMethod::automatic) {
    bool touched = false;
    // One budget for the whole initial point: what the methods before it left.
    outcome.iterations += follow_cost_path(f, w, std::max(0, s.max_initial_iterations - outcome.iterations), touched);
    // The centre ray leaves w evaluated at its point (with the Hessian); so does the path where
    // it returns before its first centring. Otherwise the path's last iterate is evaluated here:
    // admissible by construction, checked as every initial point is.
    if (touched || (outcome.method != InitialPointMethod::centre_ray && outcome.method != InitialPointMethod::dual)) {
      outcome.found = evaluate_all(f, w, w.x, true) && strictly_inside_inequalities(f, w, w.x);
    }
    outcome.evaluated = outcome.found;
  }
  return outcome;
}

namespace {

InitialPointOutcome find_admissible_point(const Formulation& f, const SolverSettings& s,
                                          Workspace::Data& w) {
  InitialPointOutcome outcome;
  int iterations = 0;
  if (s.initial_point == InitialPointMethod::dual || s.initial_point == InitialPointMethod::automatic) {
    outcome.method = InitialPointMethod::dual;
    int dual_iterations = 0;
    if (dual_initial_point(f, w, kDualStartTolerance, std::min(std::max(0, s.max_initial_iterations), kDualStartBudget),
                           kDualStartStall, dual_iterations)) {
      outcome.found = true;
      outcome.iterations = dual_iterations;
      return outcome;
    }
    iterations += dual_iterations;
    if (s.initial_point == InitialPointMethod::dual) {
      outcome.iterations = dual_iterations;
      return outcome;
    }
  }
  if (s.initial_point == InitialPointMethod::centre_ray || s.initial_point == InitialPointMethod::automatic) {
    outcome.method = InitialPointMethod::centre_ray;
    outcome.iterations = iterations;  // those of a dual start that did not get there, if any
    if (centre_ray(f, w)) {
      outcome.found = true;
      return outcome;
    }
    if (s.initial_point == InitialPointMethod::centre_ray) return outcome;
  }
  // Auto: the ray failed; Han's phase I in the block structure decides, in O(k).
  if (s.initial_point == InitialPointMethod::automatic || s.initial_point == InitialPointMethod::han_blocks) {
    bool certified = false;
    outcome.method = InitialPointMethod::han_blocks;
    // HHM blocks in closed form first, with a budget far above the few steps a grasp needs; where
    // that neither finds a point nor proves there is none, the Cholesky kernel of every block
    // decides with the rest of the budget: on the repro whose admissible forces are unbounded
    // (gravity-3contacts-primal-numerical-failure) the two kernels' rounding of Hessians at 1e10 N
    // differ, and only the Cholesky one reaches s < 0 within the budget.
    w.han_closed_form_allowed = true;
    const int budget = std::max(0, s.max_initial_iterations - iterations);  // after a dual start's
    outcome.found = han_method(f, w, std::min(budget, kHanClosedFormBudget), true, outcome.iterations, certified);
    if (!outcome.found && !certified && budget > outcome.iterations) {
      w.han_closed_form_allowed = false;
      int more = 0;
      outcome.found = han_method(f, w, budget - outcome.iterations, true, more, certified);
      outcome.iterations += more;
      w.han_closed_form_allowed = true;
    }
    outcome.iterations += iterations;
    outcome.certified_infeasible = certified;
    return outcome;
  }
  compute_reduced_basis(f, w);
  const bool gradient_allowed = w.inequalities.empty();
  if (gradient_allowed && s.initial_point == InitialPointMethod::gradient) {
    outcome.method = InitialPointMethod::gradient;
    int gradient_iterations = 0;
    if (gradient_method(f, w, s.max_initial_iterations, gradient_iterations)) {
      outcome.found = true;
      outcome.iterations = gradient_iterations;
      return outcome;
    }
    iterations += gradient_iterations;
  }
  // Han's phase I decides: it finds a point or proves there is none. (After a failed gradient
  // ascent it is also what certifies an infeasible grasp.)
  int han_iterations = 0;
  bool certified = false;
  outcome.method = InitialPointMethod::han;
  outcome.found = han_method(f, w, s.max_initial_iterations, false, han_iterations, certified);
  outcome.certified_infeasible = certified;
  outcome.iterations = iterations + han_iterations;
  return outcome;
}

}  // namespace

}  // namespace handrig::gfo
