#include "workspace_data.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace handrig::gfo {

std::string_view to_string(Algorithm algorithm) {
  switch (algorithm) {
    case Algorithm::dikin_euclidean: return "dikin-euclidean";
    case Algorithm::dikin_riemannian: return "dikin-riemannian";
    case Algorithm::newton_estimated: return "newton-estimated";
    case Algorithm::newton_recursive: return "newton-recursive";
    case Algorithm::interior_point: return "interior-point";
    case Algorithm::dual_newton: return "dual-newton";
  }
  return "unknown";
}

std::optional<Algorithm> algorithm_from_string(std::string_view name) {
  for (const Algorithm a : kAllAlgorithms) {
    if (to_string(a) == name) return a;
  }
  return std::nullopt;
}

std::string_view to_string(InitialPointMethod method) {
  switch (method) {
    case InitialPointMethod::automatic: return "auto";
    case InitialPointMethod::han: return "han";
    case InitialPointMethod::gradient: return "gradient";
    case InitialPointMethod::centre_ray: return "centre-ray";
    case InitialPointMethod::han_blocks: return "han-blocks";
    case InitialPointMethod::dual: return "dual";
  }
  return "unknown";
}

bool has_forces(const SolveResult& result) {
  return result.status == SolveStatus::optimal ||
         (result.status == SolveStatus::max_iterations && result.reason == SolveReason::iteration_limit);
}

std::optional<InitialPointMethod> initial_point_from_string(std::string_view name) {
  for (const InitialPointMethod method : kAllInitialPointMethods) {
    if (to_string(method) == name) return method;
  }
  return std::nullopt;
}

std::string_view to_string(SolveStatus status) {
  switch (status) {
    case SolveStatus::optimal: return "optimal";
    case SolveStatus::infeasible: return "infeasible";
    case SolveStatus::max_iterations: return "max_iterations";
    case SolveStatus::invalid_input: return "invalid_input";
    case SolveStatus::numerical_failure: return "numerical_failure";
  }
  return "unknown";
}

std::string_view describe(SolveReason reason) {
  switch (reason) {
    case SolveReason::none: return "";
    case SolveReason::wrench_outside_grasp_range:
      return "the wrench is outside the range of the grasp map: no contact forces can exert it";
    case SolveReason::no_admissible_force:
      return "no contact forces strictly inside the friction cones exert the wrench";
    case SolveReason::unsupported_constraint:
      return "extra force inequalities are supported by the interior-point algorithm only, and only "
             "as many as the workspace was sized for";
    case SolveReason::invalid_inequality:
      return "a force inequality names no contact of the grasp, is not finite, or limits a normal force "
             "to <= 0 (max_normal_force must be > 0)";
    case SolveReason::iteration_limit:
      return "the iteration limit was reached before the optimum was certified";
    case SolveReason::initial_point_not_found:
      return "the initial-point method ran out of iterations: it neither found an admissible force "
             "nor proved that there is none";
    case SolveReason::not_certified:
      return "the iterates stopped at a point that the duality gap does not certify as optimal";
    case SolveReason::line_search_failed:
      return "no step along the search direction stays inside the friction cones and improves the "
             "objective";
    case SolveReason::singular_system:
      return "the Newton system is singular to working precision";
    case SolveReason::dual_diverged:
      return "the dual iterates diverged without reaching an optimum or a certificate of "
             "infeasibility";
    case SolveReason::unsupported_initial_point:
      return "the dual initial point is defined for the HHM representation without force "
             "inequalities only";
  }
  return "unknown";
}

InputCheck check_inequalities(const Formulation& f, std::span<const ForceInequality> inequalities) {
  for (const ForceInequality& inequality : inequalities) {
    InputCheck check;
    check.contact_index = inequality.contact;
    if (inequality.contact < 0 || inequality.contact >= f.contact_count() ||
        !inequality.coefficients.allFinite() || !std::isfinite(inequality.bound)) {
      check.error = InputError::invalid_force_inequality;
      return check;
    }
    const Eigen::Vector4d& a = inequality.coefficients;
    const bool normal_force_only = a(2) > 0.0 && a(0) == 0.0 && a(1) == 0.0 && a(3) == 0.0;
    if (normal_force_only && !(inequality.bound > 0.0)) {
      check.error = InputError::non_positive_normal_force_limit;
      return check;
    }
  }
  return {};
}

ForceInequality normal_force_limit(int contact, double max_normal_force_n) {
  ForceInequality inequality;
  inequality.contact = contact;
  inequality.coefficients = Eigen::Vector4d(0.0, 0.0, 1.0, 0.0);
  inequality.bound = max_normal_force_n;
  return inequality;
}

Workspace::Data::Data(const Formulation& f, int capacity, int inequality_capacity)
    : contact_count(f.contact_count()),
      force_dim(f.force_dim()),
      flat_dim(f.flat_dim()),
      eigen_count(f.eigen_count()),
      max_inequalities(inequality_capacity),
      history_capacity(capacity) {
  const Eigen::Index kl = force_dim;
  const Eigen::Index k = contact_count;
  for (Eigen::VectorXd* v : {&x, &x_trial, &newton_dir, &euclid_dir, &gradient, &solution,
                             &x0, &x_scratch}) {
    *v = Eigen::VectorXd::Zero(kl);
  }
  for (Eigen::VectorXd* v : {&P, &P_inv, &chol_inverse, &trial_P,
                             &flat_scratch, &dual_S}) {
    *v = Eigen::VectorXd::Zero(flat_dim);
  }
  log_det = Eigen::VectorXd::Zero(k);
  hessian = Eigen::VectorXd::Zero(16 * k);
  hessian_inverse = Eigen::VectorXd::Zero(16 * k);
  hinv_rows = Eigen::Matrix<double, Eigen::Dynamic, 6>::Zero(kl, 6);
  gamma.setZero();
  multipliers.setZero();
  eig_values = Eigen::VectorXd::Zero(eigen_count);
  eig_weights = Eigen::VectorXd::Zero(eigen_count);
  for (const ContactBlock& block : f.blocks()) {
    eig_weights.segment(block.eig_offset, block.block_dim).setConstant(block.weight);
  }
  qr = Eigen::HouseholderQR<Eigen::MatrixXd>(kl, 6);
  rows_t = Eigen::MatrixXd::Zero(kl, 6);
  q_full = Eigen::MatrixXd::Zero(kl, kl);
  qr_work = Eigen::VectorXd::Zero(kl);
  for (Eigen::VectorXd* v : {&y, &y_trial, &y_grad, &y_step}) *v = Eigen::VectorXd::Zero(kl + 1);
  y_hessian = Eigen::MatrixXd::Zero(kl + 1, kl + 1);
  hv = Eigen::MatrixXd::Zero(kl, kl + 1);
  inequalities.reserve(static_cast<std::size_t>(std::max(inequality_capacity, 0)));
  inequality_multipliers = Eigen::VectorXd::Zero(std::max(inequality_capacity, 0));
  dual_sigma = Eigen::VectorXd::Zero(6 * k);
  dual_dsigma = Eigen::VectorXd::Zero(6 * k);
  dual_cross = Eigen::Matrix<double, Eigen::Dynamic, 6>::Zero(6 * k, 6);
  dual_slack = Eigen::VectorXd::Zero(kl);
  dual_r = Eigen::VectorXd::Zero(k);
  dual_scale = Eigen::VectorXd::Zero(4 * k);
  dual_forms = Eigen::Matrix<double, Eigen::Dynamic, 6>::Zero(6 * k, 6);
  history.reserve(static_cast<std::size_t>(std::max(capacity, 0)));
  if (capacity > 0) step_recursion.reserve(static_cast<std::size_t>(Workspace::kStepRecursionCapacity));
  solution_frames.assign(static_cast<std::size_t>(k), Eigen::Matrix3d::Identity());
  han_closed_form.assign(static_cast<std::size_t>(k), 0);
}

void store_solution(const Formulation& f, Workspace::Data& w) {
  w.solution = w.x;
  for (std::size_t i = 0; i < f.blocks().size(); ++i) w.solution_frames[i] = f.blocks()[i].frame;
  w.has_solution = true;
}

Workspace::Workspace(const Formulation& formulation, int history_capacity, int max_inequalities)
    : data_(std::make_unique<Data>(formulation, history_capacity, max_inequalities)) {}
Workspace::~Workspace() = default;
Workspace::Workspace(Workspace&&) noexcept = default;
Workspace& Workspace::operator=(Workspace&&) noexcept = default;
const Eigen::VectorXd& Workspace::forces() const { return data_->solution; }
std::span<const IterationRecord> Workspace::history() const { return data_->history; }
std::span<const StepRecursionRecord> Workspace::step_recursion() const { return data_->step_recursion; }

double inequality_slack(const Formulation& f, const ForceInequality& inequality,
                        const Eigen::VectorXd& x) {
  const ContactBlock& block = f.blocks()[static_cast<std::size_t>(inequality.contact)];
  return inequality.bound - inequality.coefficients.head(block.force_dim).dot(
                                x.segment(block.x_offset, block.force_dim));
}

bool strictly_inside_inequalities(const Formulation& f, const Workspace::Data& w,
                                  const Eigen::VectorXd& x) {
  for (const ForceInequality& inequality : w.inequalities) {
    if (!(inequality_slack(f, inequality, x) > 0.0)) return false;
  }
  return true;
}

double LineFunction::minimize(double upper) const {
  // Stay off the pole at max_step, where the function is +infinity.
  const double pole = max_step();
  double hi = std::min(upper, std::isfinite(pole) ? pole * (1.0 - 1e-12) : upper);
  if (!(hi > 0.0)) return 0.0;
  if (first(hi) <= 0.0) return hi;
  double lo = 0.0;
  if (first(lo) >= 0.0) return 0.0;
  double alpha = 0.0;
  for (int iteration = 0; iteration < 200; ++iteration) {
    const double d1 = first(alpha);
    if (d1 < 0.0) lo = alpha; else hi = alpha;
    const double d2 = second(alpha);
    double next = d2 > 0.0 ? alpha - d1 / d2 : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - alpha) <= 1e-15 * std::max(1.0, std::abs(alpha)) || hi - lo < 1e-16) {
      return next;
    }
    alpha = next;
  }
  return alpha;
}

double LineFunction::minimize_from(double start, double upper) const {
  const double pole = max_step();
  double hi = std::min(upper, std::isfinite(pole) ? pole * (1.0 - 1e-12) : upper);
  if (!(hi > 0.0) || !(slope0 < 0.0)) return 0.0;
  double lo = 0.0;
  double alpha = std::min(start, 0.5 * hi);
  for (int iteration = 0; iteration < 100; ++iteration) {
    double d1 = slope0;
    double d2 = 0.0;
    for (int e = 0; e < count; ++e) {
      const double n = (*nu)(e);
      const double r = n / (1.0 + alpha * n);
      const double weighted = (*weights)(e) * r;
      d1 += weighted * alpha * n;
      d2 += weighted * r;
    }
    if (d1 < 0.0) lo = alpha; else hi = alpha;
    double next = d2 > 0.0 ? alpha - d1 / d2 : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = std::isfinite(hi) ? 0.5 * (lo + hi) : 2.0 * lo;
    if (std::abs(next - alpha) <= 1e-3 * alpha) return next;
    alpha = next;
  }
  return alpha;
}

bool evaluate_all(const Formulation& f, Workspace::Data& w, const Eigen::VectorXd& x,
                  bool with_hessian) {
  double phi = 0.0;
  int index = 0;
  for (const ContactBlock& block : f.blocks()) {
    double log_det = 0.0;
    double* hessian = with_hessian ? w.hessian.data() + 16 * index : nullptr;
    double* hessian_inverse = with_hessian ? w.hessian_inverse.data() + 16 * index : nullptr;
    const bool ok = with_block_shape(block, [&](auto n_const, auto l_const) {
      constexpr int N = decltype(n_const)::value;
      constexpr int L = decltype(l_const)::value;
      if constexpr (N != 3) {
        if (block.hermitian_2x2) {
          return evaluate_hermitian_contact<N, L>(
              block, x.data() + block.x_offset, w.P.data() + block.flat_offset,
              w.P_inv.data() + block.flat_offset, log_det, w.gradient.data() + block.x_offset,
              hessian, hessian_inverse);
        }
      }
      return evaluate_contact<N, L>(block, x.data() + block.x_offset, w.P.data() + block.flat_offset,
                                    w.P_inv.data() + block.flat_offset,
                                    w.chol_inverse.data() + block.flat_offset, log_det,
                                    w.gradient.data() + block.x_offset, hessian, hessian_inverse);
    });
    if (!ok) return false;
    w.log_det(index) = log_det;
    phi += block.linear_cost.head(block.force_dim).dot(x.segment(block.x_offset, block.force_dim)) -
           block.weight * log_det;
    ++index;
  }
  w.phi = phi;
  return true;
}

bool factor_schur_complement(const Formulation& f, Eigen::Matrix<double, 6, 6>& gamma,
                             Eigen::LLT<Eigen::Matrix<double, 6, 6>>& llt) {
  for (int q = f.wrench_rank(); q < 6; ++q) gamma(q, q) = 1.0;
  llt.compute(gamma);
  // Where the forces are huge (1e10 N after Han's phase I in the gravity repro, whose admissible
  // forces are unbounded) Gamma's condition number reaches 1e17 and its rounding can leave it
  // indefinite. A shift at the rounding level of its largest entries makes the direction a
  // descent direction again (the callers project it onto the null space and search along it
  // exactly); the certificate, not this system, decides optimality.
  const double rounding_level = 1e-14 * gamma.diagonal().maxCoeff();
  for (double shift = rounding_level; llt.info() != Eigen::Success && shift <= 1e4 * rounding_level;
       shift *= 100.0) {
    Eigen::Matrix<double, 6, 6> shifted = gamma;
    shifted.diagonal().array() += shift;
    llt.compute(shifted);
  }
  return llt.info() == Eigen::Success;
}

// The Newton direction grad_T Phi (29) in x: d = H^-1 (g - G~^T beta) with
// Gamma beta = G~ H^-1 g, Gamma = G~ H^-1 G~^T. Rows of G~ beyond the rank are zero, so fixed
// 6-sized algebra works for every grasp with an identity padding Gamma's unused diagonal.
bool compute_newton_direction(const Formulation& f, Workspace::Data& w,
                              const Eigen::Matrix<double, 6, 1>* primal_residual) {
  w.gamma.setZero();
  Eigen::Matrix<double, 6, 1> rhs = Eigen::Matrix<double, 6, 1>::Zero();
  // From a point off G x = w the step -d must also remove the residual: G~ d = G~ x - w~.
  if (primal_residual != nullptr) rhs = -*primal_residual;
  int index = 0;
  for (const ContactBlock& block : f.blocks()) {
    with_block_shape(block, [&](auto, auto l_const) {
      constexpr int L = decltype(l_const)::value;
      const Eigen::Map<const Eigen::Matrix<double, L, L>> h_inverse(w.hessian_inverse.data() + 16 * index);
      const auto rows = f.wrench_rows().template middleCols<L>(block.x_offset);
      Eigen::Matrix<double, L, 6> hinv_gt;
      hinv_gt.noalias() = h_inverse * rows.transpose();
      w.hinv_rows.template middleRows<L>(block.x_offset) = hinv_gt;
      w.gamma.noalias() += rows * hinv_gt;
      rhs.noalias() += hinv_gt.transpose() * w.gradient.segment<L>(block.x_offset);
    });
    ++index;
  }
  Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt;
  if (!factor_schur_complement(f, w.gamma, llt)) return false;
  w.multipliers = llt.solve(rhs);
  index = 0;
  double decrement2 = 0.0;
  for (const ContactBlock& block : f.blocks()) {
    with_block_shape(block, [&](auto, auto l_const) {
      constexpr int L = decltype(l_const)::value;
      const Eigen::Map<const Eigen::Matrix<double, L, L>> h_inverse(w.hessian_inverse.data() + 16 * index);
      const Eigen::Map<const Eigen::Matrix<double, L, L>> h(w.hessian.data() + 16 * index);
      Eigen::Matrix<double, L, 1> d;
      d.noalias() = h_inverse * w.gradient.segment<L>(block.x_offset);
      d.noalias() -= w.hinv_rows.template middleRows<L>(block.x_offset) * w.multipliers;
      w.newton_dir.segment<L>(block.x_offset) = d;
      // d^T H d rather than g^T d: equal in exact arithmetic, but never negative in floating
      // point, where g^T d suffers cancellation near the optimum.
      decrement2 += d.dot(h * d);
    });
    ++index;
  }
  w.decrement = std::sqrt(std::max(decrement2, 0.0));
  return true;
}

Eigen::Matrix<double, 6, 1> primal_residual(const Formulation& f, const Eigen::VectorXd& x) {
  Eigen::Matrix<double, 6, 1> r;
  r.noalias() = f.wrench_rows() * x;
  r -= f.wrench_rhs();
  return r;
}

// The dual point: at the optimum P^-1 = C - sum beta_i B_i (+ sum lambda_r R_r for the extra
// inequalities, R_r the matrix of a_r^T x; - sum sigma_j S_j for BHM's structure constraints),
// eq. (46). Near it these multipliers make S = C - ... > 0, and for any such S weak duality gives
//   Phi(x) - Phi* <= Phi(x) - D(S) = sum_b w_b sum (mu - 1 - log mu) + beta.(G~ x - w~) + lambda.slack,
// mu the eigenvalues of P^1/2 S P^1/2: a bound that needs no trust in how x was found, and that
// is dimensionless and so blind to the scale of the forces (Boyd and Vandenberghe, Sec. 11.7).
// The term beta.(G~ x - w~) is left out: it is the rounding of G x = w, of the order of the
// machine epsilon times the forces, and would put a floor under the gap that grows with them.
// What is certified is that x is optimal for the wrench G x, which certify() requires to be
// within 1e-10 (relative) of w.
double duality_gap(const Formulation& f, Workspace::Data& w) {
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  if (!w.inequalities.empty()) {
    // The multipliers of the inequalities (the interior point's estimate at its centre) enter
    // the gradient before the wrench multipliers are estimated.
    const double decrement = w.decrement;
    int r = 0;
    for (const ForceInequality& inequality : w.inequalities) {
      const ContactBlock& block = f.blocks()[static_cast<std::size_t>(inequality.contact)];
      const double lambda = w.inequality_multipliers(r++);
      w.gradient.segment(block.x_offset, block.force_dim) += lambda * inequality.coefficients.head(block.force_dim);
    }
    const bool ok = compute_newton_direction(f, w);
    w.decrement = decrement;
    if (!ok) return kInfinity;
  }
  return gap_at_multipliers(f, w);
}

double gap_at_multipliers(const Formulation& f, Workspace::Data& w) {
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  double inequality_gap = 0.0;  // sum lambda_r slack_r
  for (int r = 0; r < w.ineq_count(); ++r) {
    const double lambda = w.inequality_multipliers(r);
    if (!(lambda >= 0.0)) return kInfinity;
    inequality_gap += lambda * inequality_slack(f, w.inequalities[static_cast<std::size_t>(r)], w.x);
  }
  double gap = 0.0;
  int index = 0;
  for (const ContactBlock& block : f.blocks()) {
    const bool feasible = with_block_shape(block, [&](auto n_const, auto l_const) {
      constexpr int N = decltype(n_const)::value;
      constexpr int L = decltype(l_const)::value;
      using MatN = Eigen::Matrix<double, N, N>;
      using VecNN = Eigen::Matrix<double, N * N, 1>;
      VecNN s_flat;
      s_flat.noalias() = -(block.wrench_basis.template topRows<N * N>() * w.multipliers);
      for (int k = 0; k < N; ++k) s_flat(k + N * k) += block.cost_weight;
      for (int r = 0; r < w.ineq_count(); ++r) {
        const ForceInequality& inequality = w.inequalities[static_cast<std::size_t>(r)];
        if (inequality.contact != index) continue;
        const double lambda = w.inequality_multipliers(r);
        const Eigen::Matrix<double, L, 1> coefficients =
            block.metric_inverse.template topLeftCorner<L, L>() * inequality.coefficients.template head<L>();
        s_flat.noalias() += lambda * (ConeMap<N, L>(block.A.data()) * coefficients);
      }
      const Eigen::Map<const MatN> p(w.P.data() + block.flat_offset);
      MatN s_matrix = Eigen::Map<const MatN>(s_flat.data());
      const int sc = block.structure_count;
      if (sc > 0) {
        // BHM: S lies in span(A), P^-1 does not. The structure multipliers that bring S closest
        // to P^-1 in the metric of P: Tr(S_i P S_j P) sigma = Tr(S_i P (S - P^-1) P).
        Eigen::Matrix<double, 6, 6> normal = Eigen::Matrix<double, 6, 6>::Identity();
        Eigen::Matrix<double, 6, 1> rhs = Eigen::Matrix<double, 6, 1>::Zero();
        Eigen::Matrix<double, N * N, 6> psp = Eigen::Matrix<double, N * N, 6>::Zero();
        for (int j = 0; j < sc; ++j) {
          Eigen::Map<MatN> out(psp.col(j).data());
          out.noalias() = p * Eigen::Map<const MatN>(block.structure.col(j).data()) * p;
        }
        const MatN psp_s = p * s_matrix * p - p;  // P (S - P^-1) P
        for (int i = 0; i < sc; ++i) {
          const Eigen::Map<const VecNN> s_i(block.structure.col(i).data());
          for (int j = 0; j < sc; ++j) normal(i, j) = s_i.dot(psp.col(j));
          rhs(i) = s_i.dot(Eigen::Map<const VecNN>(psp_s.data()));
        }
        const Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt(normal);
        if (llt.info() != Eigen::Success) return false;
        const Eigen::Matrix<double, 6, 1> sigma = llt.solve(rhs);
        for (int j = 0; j < sc; ++j) {
          s_matrix -= sigma(j) * Eigen::Map<const MatN>(block.structure.col(j).data());
        }
      }
      // sum (mu - 1 - log mu) over the eigenvalues mu of P^1/2 S P^1/2, as
      // Tr(S P) - n - log det S - log det P: its rounding (1e-16 of a few units) is far below any
      // tolerance, and it costs a Cholesky factor of S (HHM: det S in closed form), no
      // eigenvalues.
      double log_det_s = 0.0;
      if constexpr (N != 3) {
        if (block.hermitian_2x2) {
          bool positive_definite = false;
          const double det_s = hermitian_2x2_det<N>(s_matrix.data(), positive_definite);
          if (!positive_definite) return false;
          log_det_s = 0.5 * N * std::log(det_s);
        }
      }
      if (!block.hermitian_2x2 && !cholesky_log_det<N>(Eigen::LLT<MatN>(s_matrix), log_det_s)) return false;
      const double trace_sp = Eigen::Map<const VecNN>(s_matrix.data()).dot(Eigen::Map<const VecNN>(p.data()));
      const double block_gap = std::max(0.0, trace_sp - N - log_det_s - w.log_det(index));
      gap += block.weight * block_gap;
      return true;
    });
    if (!feasible) return kInfinity;
    ++index;
  }
  gap += inequality_gap;
  return std::isfinite(gap) ? gap : kInfinity;
}

bool certify(const Formulation& f, const SolverSettings& s, Workspace::Data& w, double& gap) {
  gap = duality_gap(f, w);
  return gap_certifies(f, s, w, gap);
}

bool gap_certifies(const Formulation& f, const SolverSettings& s, const Workspace::Data& w, double gap) {
  const double tolerance = s.stopping == StoppingRule::paper ? s.paper_gap_tolerance : s.gap_tolerance;
  const double scale = std::max(f.wrench().lpNorm<Eigen::Infinity>(), w.x.lpNorm<Eigen::Infinity>());
  return gap <= tolerance && residual_norm(f, w.x) <= 1e-10 * std::max(1.0, scale);
}

namespace {

// v += M^-1 G~^T s per contact: the change of x, in the metric of the B_i, that changes G~ x
// by s (G~ M^-1 G~^T = I). Shared by both projections and the Euclidean gradient. Fixed-size
// per block: these projections run twice per iteration of every primal algorithm.
void add_metric_correction(const Formulation& f, const Eigen::Matrix<double, 6, 1>& s,
                           Eigen::VectorXd& v) {
  for (const ContactBlock& block : f.blocks()) {
    with_block_shape(block, [&](auto, auto l_const) {
      constexpr int L = decltype(l_const)::value;
      const Eigen::Matrix<double, L, 1> rows_t_s =
          f.wrench_rows().template middleCols<L>(block.x_offset).transpose() * s;
      v.segment<L>(block.x_offset).noalias() += block.metric_inverse.template topLeftCorner<L, L>() * rows_t_s;
    });
  }
}

// G~ v, block by block at fixed sizes.
Eigen::Matrix<double, 6, 1> wrench_rows_times(const Formulation& f, const Eigen::VectorXd& v) {
  Eigen::Matrix<double, 6, 1> product = Eigen::Matrix<double, 6, 1>::Zero();
  for (const ContactBlock& block : f.blocks()) {
    with_block_shape(block, [&](auto, auto l_const) {
      constexpr int L = decltype(l_const)::value;
      product.noalias() += f.wrench_rows().template middleCols<L>(block.x_offset) * v.segment<L>(block.x_offset);
    });
  }
  return product;
}

}  // namespace

// Removes from v its component off the null space of G (in the metric of the B_i). Near the
// optimum a direction is the small difference of large terms; its rounding error off the
// constraint manifold would otherwise meet an O(1) gradient and mislead the line search.
void project_onto_null_space(const Formulation& f, Eigen::VectorXd& v) {
  const Eigen::Matrix<double, 6, 1> violation = -wrench_rows_times(f, v);
  add_metric_correction(f, violation, v);
}

// Moves x onto G x = w along the metric of the B_i (the smallest such change).
void project_onto_constraints(const Formulation& f, Eigen::VectorXd& x) {
  const Eigen::Matrix<double, 6, 1> violation = f.wrench_rhs() - wrench_rows_times(f, x);
  add_metric_correction(f, violation, x);
}

// pi(grad Phi) restricted to the span of the A_j, in x: u = M^-1 g, v = u - M^-1 G~^T (G~ u).
void compute_euclidean_direction(const Formulation& f, Workspace::Data& w) {
  for (const ContactBlock& block : f.blocks()) {
    const int l = block.force_dim;
    w.euclid_dir.segment(block.x_offset, l).noalias() =
        block.metric_inverse.topLeftCorner(l, l) * w.gradient.segment(block.x_offset, l);
  }
  project_onto_null_space(f, w.euclid_dir);
}

void compute_step_eigenvalues(const Formulation& f, Workspace::Data& w,
                              const Eigen::VectorXd& delta) {
  for (const ContactBlock& block : f.blocks()) {
    with_block_shape(block, [&](auto n, auto l) {
      step_eigenvalues<decltype(n)::value, decltype(l)::value>(
          block, w.P.data() + block.flat_offset, w.chol_inverse.data() + block.flat_offset,
          delta.data() + block.x_offset, w.eig_values.data() + block.eig_offset);
    });
  }
}

// Tr(D^2) of D = A delta in the weighted trace inner product: delta^T M delta per block.
double matrix_norm2(const Formulation& f, const Eigen::VectorXd& delta) {
  double sum = 0.0;
  for (const ContactBlock& block : f.blocks()) {
    const int l = block.force_dim;
    const int n2 = block.block_dim * block.block_dim;
    const Eigen::Vector4d dx = [&] {
      Eigen::Vector4d v = Eigen::Vector4d::Zero();
      v.head(l) = delta.segment(block.x_offset, l);
      return v;
    }();
    Eigen::Matrix<double, 16, 1> d = block.A * dx;
    sum += block.weight * d.head(n2).squaredNorm();
  }
  return sum;
}

double residual_norm(const Formulation& f, const Eigen::VectorXd& x) {
  Wrench exerted;
  exerted.noalias() = f.grasp_map() * x;  // into a fixed-size result: no heap temporary
  return (exerted - f.wrench()).norm();
}

namespace {

// Algorithms 1-4 from the strictly admissible w.x (already evaluated with its Hessian).
SolveResult run_primal(const Formulation& f, const SolverSettings& s, Workspace::Data& w) {
  SolveResult result;
  result.algorithm = s.algorithm;
  auto fail = [&](SolveReason reason, int iterations) {
    result.status = SolveStatus::numerical_failure;
    result.reason = reason;
    result.iterations = iterations;
    return result;
  };
  // `optimal` only with a proof: a small d2 is the stopping test, the duality gap the verdict.
  auto certified = [&]() {
    return certify(f, s, w, result.duality_gap);
  };
  // Where the iterates can go no further: optimal if the dual point proves it, else no answer.
  auto settle = [&](int iterations) {
    if (!certified()) return fail(SolveReason::not_certified, iterations);
    result.status = SolveStatus::optimal;
    result.iterations = iterations;
    return result;
  };
  if (!compute_newton_direction(f, w)) return fail(SolveReason::singular_system, 0);
  Eigen::VectorXd& delta = w.x_scratch;
  LineFunction line{&w.eig_values, &w.eig_weights, f.eigen_count(), 0.0};
  int uncertified = 0;
  int stalled = 0;
  for (int k = 0; k < s.max_iterations; ++k) {
    // Under either rule a solve that has converged tightly is done, once certified. A small d2
    // that the dual point does not confirm is rounding in d2 itself: one more step, then give up.
    if (w.decrement < s.tolerance) {
      if (certified()) {
        result.status = SolveStatus::optimal;
        result.iterations = k;
        return result;
      }
      if (++uncertified >= 2) return fail(SolveReason::not_certified, k);
    }
    double alpha = 0.0;
    if (s.algorithm == Algorithm::dikin_euclidean) {
      compute_euclidean_direction(f, w);
      delta = -w.euclid_dir;
    } else {
      delta = -w.newton_dir;
    }
    project_onto_null_space(f, delta);
    compute_step_eigenvalues(f, w, delta);
    line.slope0 = w.gradient.dot(delta);
    if (s.algorithm == Algorithm::dikin_euclidean || s.algorithm == Algorithm::dikin_riemannian) {
      // Normalize so that alpha in [0, 1] keeps P > 0 (Lemmas 1 and 2), then search exactly.
      double norm = 0.0;
      if (s.dikin_norm == DikinNorm::riemannian) {
        for (int e = 0; e < f.eigen_count(); ++e) norm += w.eig_weights(e) * w.eig_values(e) * w.eig_values(e);
        norm = std::sqrt(norm);
      } else {
        norm = w.eig_values.head(f.eigen_count()).cwiseAbs().maxCoeff();
      }
      if (!(norm > 0.0)) return settle(k);  // the direction vanished
      delta /= norm;
      w.eig_values /= norm;
      line.slope0 /= norm;
      alpha = line.minimize(1.0);
    } else if (s.algorithm == Algorithm::newton_estimated) {
      alpha = estimated_step(w.decrement);
    } else {
      // Algorithm 4: alpha(l+1) = alpha(l) - s(l) phi'/phi'', a monotone sequence to alpha*.
      alpha = 0.0;
      int inner = 0;
      bool converged = false;
      for (; inner < 100; ++inner) {
        const double d1 = line.first(alpha);
        const double d2 = line.second(alpha);
        const double lambda = d2 > 0.0 ? -d1 / std::sqrt(d2) : std::nan("");
        w.push_step_recursion({k, inner - 1, alpha, lambda});
        if (!(d1 < 0.0) || !(d2 > 0.0)) break;
        const double next = alpha - estimated_step(lambda) * d1 / d2;
        if (next - alpha <= 1e-15 * std::max(1.0, alpha)) {
          alpha = next;
          converged = true;
          break;
        }
        alpha = next;
      }
      if (w.record && converged) {
        // The converged alpha_k*, whose lambda is ~0 (phi' = 0 at the fixed point).
        const double d1 = line.first(alpha);
        const double d2 = line.second(alpha);
        w.push_step_recursion({k, inner, alpha, d2 > 0.0 ? -d1 / std::sqrt(d2) : std::nan("")});
      }
    }
    // No descent along the direction: the slope is at the rounding floor.
    if (!(alpha > 0.0)) return settle(k);
    const double phi_before = w.phi;
    const double d2_before = w.decrement;
    bool accepted = false;
    for (int halving = 0; halving < 60 && !accepted; ++halving) {
      w.x_trial = w.x + alpha * delta;
      project_onto_constraints(f, w.x_trial);
      accepted = evaluate_all(f, w, w.x_trial, true);
      if (!accepted) alpha *= 0.5;
    }
    if (!accepted) {
      // Leave w.x evaluated at the last accepted iterate (the failed trials overwrote it).
      (void)evaluate_all(f, w, w.x, true);
      return fail(SolveReason::line_search_failed, k);
    }
    if (!compute_newton_direction(f, w)) return fail(SolveReason::singular_system, k);
    std::swap(w.x, w.x_trial);
    // Tr((P(k+1) - P(k))^2): for the record and the paper's rule only.
    const double delta_p2 =
        (w.record || s.stopping == StoppingRule::paper) ? alpha * alpha * matrix_norm2(f, delta) : 0.0;
    w.push_history({phi_before, alpha, delta_p2, d2_before});
    // Neither Phi nor d2 falls any more (Theorem 3 says Phi must, in exact arithmetic): with
    // large forces d2 has a rounding floor above the tight tolerance, and there the certificate
    // decides. (Phi alone stalls in its last digit while a linearly converging method still
    // gains in d2.)
    stalled = (w.phi < phi_before || w.decrement < d2_before) ? 0 : stalled + 1;
    if (stalled >= 2) return settle(k + 1);
    if (s.stopping == StoppingRule::paper && delta_p2 < 1.0 && certified()) {
      result.status = SolveStatus::optimal;
      result.iterations = k + 1;
      return result;
    }
  }
  result.status = SolveStatus::max_iterations;
  result.reason = SolveReason::iteration_limit;
  result.iterations = s.max_iterations;
  return result;
}

SolveResult run_from_initial_point(const Formulation& f, const SolverSettings& s,
                                   Workspace::Data& w) {
  if (s.algorithm == Algorithm::interior_point) return run_interior_point(f, s, w);
  return run_primal(f, s, w);
}

SolveResult finish(const Formulation& f, Workspace::Data& w, SolveResult result) {
  if (result.status == SolveStatus::optimal || result.status == SolveStatus::max_iterations) {
    store_solution(f, w);
    result.objective = w.phi;
    result.d2 = w.decrement;
    result.residual = residual_norm(f, w.x);
    // The last iterate of a solve that ran out of iterations: how far it is, certified.
    if (result.status == SolveStatus::max_iterations && w.inequalities.empty()) {
      result.duality_gap = duality_gap(f, w);
    }
  }
  return result;
}

SolveResult begin(const Formulation& f, const SolverSettings& s, Workspace::Data& w,
                  std::span<const ForceInequality> inequalities, bool& stop) {
  SolveResult result;
  result.algorithm = s.algorithm;
  stop = true;
  w.history.clear();
  w.step_recursion.clear();
  w.record = s.record_history;
  if (!inequalities.empty() && s.algorithm != Algorithm::interior_point) {
    result.status = SolveStatus::invalid_input;
    result.reason = SolveReason::unsupported_constraint;
    return result;
  }
  if (static_cast<int>(inequalities.size()) > w.max_inequalities) {
    result.status = SolveStatus::invalid_input;
    result.reason = SolveReason::unsupported_constraint;
    return result;
  }
  if (s.initial_point == InitialPointMethod::dual && s.algorithm != Algorithm::dual_newton &&
      (f.representation() != Representation::hhm || !inequalities.empty())) {
    result.status = SolveStatus::invalid_input;
    result.reason = SolveReason::unsupported_initial_point;
    return result;
  }
  if (!check_inequalities(f, inequalities)) {
    result.status = SolveStatus::invalid_input;
    result.reason = SolveReason::invalid_inequality;
    return result;
  }
  w.inequalities.clear();
  for (const ForceInequality& inequality : inequalities) w.inequalities.push_back(inequality);
  if (!f.wrench_in_range()) {
    result.status = SolveStatus::infeasible;
    result.reason = SolveReason::wrench_outside_grasp_range;
    result.certificate = f.range_certificate();
    result.has_certificate = true;
    return result;
  }
  stop = false;
  return result;
}

}  // namespace

SolveResult solve(const Formulation& f, const SolverSettings& s, Workspace& workspace,
                  std::span<const ForceInequality> inequalities) {
  Workspace::Data& w = workspace.data();
  bool stop = false;
  SolveResult early = begin(f, s, w, inequalities, stop);
  if (stop) return early;
  if (s.algorithm == Algorithm::dual_newton) return run_dual_newton(f, s, w, DualStart::zero);
  const InitialPointOutcome initial = find_initial_point(f, s, w);
  if (!initial.found) {
    SolveResult result;
    result.algorithm = s.algorithm;
    result.initial_point_method = initial.method;
    result.initial_point_iterations = initial.iterations;
    result.status = initial.certified_infeasible ? SolveStatus::infeasible : SolveStatus::max_iterations;
    result.reason = initial.certified_infeasible ? SolveReason::no_admissible_force
                                                 : SolveReason::initial_point_not_found;
    return result;
  }
  if (!initial.evaluated && !evaluate_all(f, w, w.x, true)) {
    SolveResult result;
    result.algorithm = s.algorithm;
    result.status = SolveStatus::numerical_failure;
    result.reason = SolveReason::singular_system;
    return result;
  }
  SolveResult result = run_from_initial_point(f, s, w);
  result.initial_point_method = initial.method;
  result.initial_point_iterations = initial.iterations;
  return finish(f, w, result);
}

SolveResult solve_warm(const Formulation& f, const SolverSettings& s, Workspace& workspace,
                       const Eigen::Ref<const Eigen::VectorXd>& previous,
                       std::span<const ForceInequality> inequalities) {
  Workspace::Data& w = workspace.data();
  if (previous.size() != f.force_dim() || !previous.allFinite()) {
    return solve(f, s, workspace, inequalities);
  }
  bool stop = false;
  SolveResult early = begin(f, s, w, inequalities, stop);
  if (stop) return early;
  // Project the previous forces onto the new wrench constraints: the smallest change (in the
  // metric of the B_i) that makes G x = w hold again.
  w.x = previous;
  project_onto_constraints(f, w.x);
  const bool admissible = evaluate_all(f, w, w.x, true) && strictly_inside_inequalities(f, w, w.x);
  if (s.algorithm == Algorithm::dual_newton) {
    return run_dual_newton(f, s, w, admissible ? DualStart::from_forces : DualStart::zero);
  }
  if (!admissible) return solve(f, s, workspace, inequalities);
  SolveResult result = run_from_initial_point(f, s, w);
  result.warm_started = true;
  return finish(f, w, result);
}

SolveResult solve_warm(const Formulation& f, const SolverSettings& s, Workspace& workspace,
                       std::span<const ForceInequality> inequalities) {
  Workspace::Data& w = workspace.data();
  if (!w.has_solution) return solve(f, s, workspace, inequalities);
  // The dual restarts from its last multipliers when they are still dual feasible (not when a
  // contact frame jumped, which moves its structure constraints' multipliers off).
  if (s.algorithm == Algorithm::dual_newton && dual_multipliers_admissible(f, w)) {
    bool stop = false;
    SolveResult early = begin(f, s, w, inequalities, stop);
    if (stop) return early;
    return run_dual_newton(f, s, w, DualStart::from_multipliers);
  }
  // The last solution's forces as they act on the object, in this cycle's contact frames: the
  // frames may turn between cycles (and jump where the tangent rule switches axis).
  for (const ContactBlock& block : f.blocks()) {
    const auto i = static_cast<std::size_t>(&block - f.blocks().data());
    auto xi = w.solution.segment<3>(block.x_offset);
    const Eigen::Vector3d object_force = w.solution_frames[i] * xi;
    xi = block.frame.transpose() * object_force;
    w.solution_frames[i] = block.frame;
  }
  w.x_trial = w.solution;
  return solve_warm(f, s, workspace, w.x_trial, inequalities);
}

bool evaluate_objective(const Formulation& f, Workspace& workspace,
                        const Eigen::Ref<const Eigen::VectorXd>& x, double& phi, double& d2) {
  Workspace::Data& w = workspace.data();
  w.x_trial = x;
  if (!evaluate_all(f, w, w.x_trial, true) || !compute_newton_direction(f, w)) return false;
  phi = w.phi;
  d2 = w.decrement;
  return true;
}

bool newton_direction(const Formulation& f, Workspace& workspace,
                      const Eigen::Ref<const Eigen::VectorXd>& x,
                      Eigen::Ref<Eigen::VectorXd> direction) {
  Workspace::Data& w = workspace.data();
  w.x_trial = x;
  if (!evaluate_all(f, w, w.x_trial, true) || !compute_newton_direction(f, w)) return false;
  direction = w.newton_dir;
  return true;
}

}  // namespace handrig::gfo
