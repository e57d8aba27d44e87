#pragma once
// The six grasping-force optimization algorithms over a Formulation: the paper's five
// (Section IV) and a dual Newton method. Pinocchio-style: the Formulation is the description,
// the Workspace holds everything mutable and is sized once; solve() allocates nothing.

#include "handrig/gfo/formulation.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace handrig::gfo {

enum class Algorithm : std::uint8_t {
  dikin_euclidean,    ///< Algorithm 1, eq. (34): normalized Euclidean gradient, line search [0,1]
  dikin_riemannian,   ///< Algorithm 2, eq. (35): normalized Riemannian gradient, line search [0,1)
  newton_estimated,   ///< Algorithm 3: Newton with the estimated step size (39)
  newton_recursive,   ///< Algorithm 4: Newton with the recursive step-size estimation
  interior_point,     ///< Algorithm 5: path following on the reduced max-det problem (40)-(42)
  dual_newton,        ///< Newton on the multipliers of (46); needs no feasible initial point
};
inline constexpr Algorithm kAllAlgorithms[] = {
    Algorithm::dikin_euclidean, Algorithm::dikin_riemannian, Algorithm::newton_estimated,
    Algorithm::newton_recursive, Algorithm::interior_point, Algorithm::dual_newton};

std::string_view to_string(Algorithm algorithm);
std::optional<Algorithm> algorithm_from_string(std::string_view name);

/// Normalization of the Dikin directions (Remark 1).
enum class DikinNorm : std::uint8_t {
  riemannian,  ///< ||V||_g = Tr(P^-1 V P^-1 V)^1/2 (Lemma 1)
  spectral,    ///< ||V||_g~ = sigma_max(P^-1/2 V P^-1/2) (Lemma 2)
};

enum class StoppingRule : std::uint8_t {
  /// d2 (the g-length of grad_T Phi, Section VI) below `tolerance`; under it all algorithms agree.
  tight,
  /// The paper's Table II: Tr((P(k+1) - P(k))^2) < 1.0 for Algorithms 1-4 (and the dual), and
  /// |Phi(k+1) - Phi(k)| < 1.0 with |(Phi(k+1) - Phi(k)) / Phi(k)| < 2.0 for Algorithm 5.
  paper,
};

/// How Algorithms 1-5 find a strictly admissible initial force.
enum class InitialPointMethod : std::uint8_t {
  /// The centre ray, and han's phase I in the block structure where it fails (it also decides,
  /// with a proof, that a grasp has no admissible force). O(k) throughout. The default: the
  /// fastest cold start we know.
  automatic,
  /// han et al.'s phase I (43)-(45), solved by a barrier method in the dense reduced
  /// coordinates of Section IV-C (O(k^3) per iteration): the paper's method.
  han,
  /// The gradient flow of the minimal eigenvalue (Theorem 1, Algorithm 6), also in the reduced
  /// coordinates: the paper's other method.
  gradient,
  /// The minimizer of Phi on the ray x0 + tau z: x0 the smallest solution of G x = w, z the
  /// per-contact cone centres made an internal force (projected onto the null space of G).
  /// O(k): per-contact eigenvalues and a scalar root. Fails (InitialPointNotFound) where that
  /// squeeze leaves some cone.
  centre_ray,
  /// han's phase I, the same barrier problem and the same proof of infeasibility, with its
  /// Newton steps taken in the block structure (one small cone block per contact, the 6x6
  /// Schur complement of the wrench rows): O(k) per iteration.
  han_blocks,
  /// The dual's optimum, in closed form for HHM blocks: damped Newton on the six multipliers of
  /// the wrench constraints from zero (each contact's forces the minimizer of its own term of
  /// the Lagrangian), the forces then moved onto G x = w. O(k) per iteration; HHM and no force
  /// inequalities only. It fails (and `auto` goes on to the centre ray) where the dual does not
  /// converge within its budget or its point leaves a cone.
  dual,
};
inline constexpr InitialPointMethod kAllInitialPointMethods[] = {
    InitialPointMethod::automatic, InitialPointMethod::dual, InitialPointMethod::centre_ray,
    InitialPointMethod::han_blocks, InitialPointMethod::han, InitialPointMethod::gradient};
std::string_view to_string(InitialPointMethod method);
std::optional<InitialPointMethod> initial_point_from_string(std::string_view name);

/// An extra linear constraint a^T x <= bound on the forces (x in contact-frame components), used
/// by the interior-point algorithm as a diagonal block of the LMI F(y) >= 0 of (42).
struct ForceInequality {
  int contact{0};                                  ///< contact index
  Eigen::Vector4d coefficients{Eigen::Vector4d::Zero()};  ///< a over that contact's components
  double bound{0.0};                               ///< [N] or [N m] as the components
};
/// The inequality normal_force(contact) <= max_normal_force_n: a grasp that must not crush.
/// max_normal_force_n must be finite and > 0 (check_inequalities; solve refuses it otherwise).
ForceInequality normal_force_limit(int contact, double max_normal_force_n);

/// Checks force inequalities against a formulation before a solve (solve() does it too and
/// refuses a bad one as invalid_input, reason InvalidInequality): each must name a contact of
/// the grasp and be finite, and a limit on a normal force alone (a = c e_3, c > 0, the form of
/// normal_force_limit) must be > 0, since every force strictly inside a friction cone has a
/// normal force > 0. The first offending inequality's contact is the check's contact_index.
/// Other inequalities may have any finite bound (-x3 <= -1 asks for a normal force of at least
/// 1 N).
InputCheck check_inequalities(const Formulation& formulation, std::span<const ForceInequality> inequalities);

struct SolverSettings {
  Algorithm algorithm{Algorithm::newton_recursive};
  StoppingRule stopping{StoppingRule::tight};
  /// Tight rule: stop when d2 < tolerance.
  double tolerance{1e-10};
  /// No answer is `optimal` unless a dual point proves it: Phi(x) - Phi* <= duality gap <=
  /// gap_tolerance. The gap is dimensionless (Phi(x) - Phi* ~ |P*^-1/2 (P - P*) P*^-1/2|^2 / 2),
  /// so one absolute bound serves every force scale: 1e-9 puts P within 5e-5 of P* in its own
  /// metric. It is also the verdict where d2 stalls at its rounding floor above `tolerance`
  /// (large forces). Under the paper's loose rule the bound is paper_gap_tolerance.
  double gap_tolerance{1e-9};
  double paper_gap_tolerance{1e-2};
  int max_iterations{200};
  DikinNorm dikin_norm{DikinNorm::riemannian};
  InitialPointMethod initial_point{InitialPointMethod::automatic};
  /// Iterations of the initial-point method, Han's phase I included (the controller's cycle
  /// sets fewer: cycle_solver_settings()).
  int max_initial_iterations{200};
  /// Record the per-iteration history (needs history_capacity > 0 in the Workspace).
  bool record_history{false};
  /// Interior point: initial barrier weight t0 and its growth factor.
  double barrier_t0{1.0};
  double barrier_growth{10.0};
};

enum class SolveStatus : std::uint8_t {
  optimal,
  infeasible,
  max_iterations,
  invalid_input,
  numerical_failure,
};
std::string_view to_string(SolveStatus status);

/// Why a solve ended as it did, when it is not plainly optimal. Every status other than
/// `optimal` carries one (describe() gives the sentence `gfo solve` prints).
enum class SolveReason : std::uint8_t {
  none,
  wrench_outside_grasp_range,   ///< infeasible: w is not in the range of G (for example a torque
                             ///< about the line through two point contacts)
  no_admissible_force,         ///< infeasible: G x = w has solutions, none strictly inside the cones
  unsupported_constraint,     ///< invalid: extra inequalities with an algorithm other than
                             ///< interior-point, or more than the workspace was sized for
  invalid_inequality,         ///< invalid: a force inequality that check_inequalities refuses (no
                             ///< such contact, not finite, or a normal-force limit <= 0)
  iteration_limit,            ///< max_iterations: the solver's iteration limit was reached
  initial_point_not_found,      ///< max_iterations: the initial-point method ran out of iterations
                             ///< without finding a point or proving there is none
  not_certified,              ///< numerical_failure: the iterates stopped moving at a point whose
                             ///< duality gap is above the tolerance (no optimality proof)
  line_search_failed,          ///< numerical_failure: no step along the direction stays inside
                             ///< the cones or improves the objective
  singular_system,            ///< numerical_failure: the Newton system lost positive definiteness
  dual_diverged,              ///< numerical_failure: the dual iterates diverged, neither to an
                             ///< optimum nor to a certificate of infeasibility
  unsupported_initial_point,  ///< invalid_input: the dual initial point asked for a BHM problem or
                              ///< one with force inequalities
};
std::string_view describe(SolveReason reason);

struct IterationRecord {
  double phi{0.0};         ///< Phi(P(k)) (dual-newton: the dual function, which rises to Phi*)
  double step{0.0};        ///< the step size used from P(k) to P(k+1)
  double delta_p2{0.0};    ///< Tr((P(k+1) - P(k))^2)
  double d2{0.0};          ///< d2(P(k)) = ||grad_T Phi(P(k))||_g (dual: the Newton decrement)
};

/// One term of Algorithm 4's inner recursion alpha_k(l+1) = alpha_k(l) - s_k(l) phi'/phi''
/// (the paper's Fig. 12 draws alpha_1(l) and lambda_1(l) of the first step).
struct StepRecursionRecord {
  int iteration{0};   ///< k, the outer iteration (0: the step from P(0) to P(1))
  int inner{-1};      ///< l; -1 is the start alpha_k(-1) = 0, as in the paper
  double alpha{0.0};  ///< alpha_k(l)
  /// lambda_k(l) = -phi'(alpha_k(l)) / sqrt(phi''(alpha_k(l))); NaN where phi'' <= 0
  double lambda{0.0};
};

struct SolveResult {
  SolveStatus status{SolveStatus::numerical_failure};
  SolveReason reason{SolveReason::none};
  Algorithm algorithm{Algorithm::newton_recursive};
  /// The algorithm's iterations: steps for Algorithms 1-4 and the dual, centrings for the
  /// interior point (whose Newton steps are inner_iterations).
  int iterations{0};
  /// interior-point: the Newton steps of all its centrings together; 0 for the others.
  int inner_iterations{0};
  /// Which initial point was used: Han, Gradient, or none (warm start / dual-newton).
  bool warm_started{false};
  std::optional<InitialPointMethod> initial_point_method;
  int initial_point_iterations{0};
  double objective{0.0};   ///< Phi at the solution
  double d2{0.0};          ///< d2 at the solution
  double residual{0.0};    ///< ||G x - w|| [N, N m]
  /// Certified bound on Phi(x) - Phi* from a dual point (multipliers of (46) with
  /// C - sum a_i B_i > 0); +infinity when no dual point could be built. Dimensionless, like Phi.
  double duality_gap{std::numeric_limits<double>::infinity()};
  /// For infeasible: a wrench-space functional y (6) with y.(G x) <= 0 for every admissible x
  /// and y.w > 0, when one was found (dual-newton); zero otherwise.
  Wrench certificate{Wrench::Zero()};
  bool has_certificate{false};
};

/// Whether the workspace's forces() are this solve's: an optimum, or the last iterate of a solve
/// that ran out of iterations. Not when no initial point was found (nor for an infeasible or
/// invalid problem): forces() then still hold an earlier solve's forces, or zeros.
bool has_forces(const SolveResult& result);

/// Mutable state of the algorithms for one Formulation's sizes. Construct once (allocates).
class Workspace {
 public:
  /// `history_capacity`: how many iteration records a solve may keep (0 = none).
  /// `max_inequalities`: how many ForceInequality the interior-point algorithm may be given.
  explicit Workspace(const Formulation& formulation, int history_capacity = 0,
                     int max_inequalities = 0);
  ~Workspace();
  Workspace(Workspace&&) noexcept;
  Workspace& operator=(Workspace&&) noexcept;
  Workspace(const Workspace&) = delete;
  Workspace& operator=(const Workspace&) = delete;

  /// The forces of the last successful solve: stacked x_i (contact-frame components: t1, t2,
  /// normal [N], torsion [N m] for soft), dimension kl.
  const Eigen::VectorXd& forces() const;
  /// The iteration history of the last solve (empty unless requested).
  std::span<const IterationRecord> history() const;
  /// Algorithm 4's inner recursion in the last solve, every outer step's in turn, up to
  /// kStepRecursionCapacity terms (empty unless the history was requested).
  std::span<const StepRecursionRecord> step_recursion() const;
  static constexpr int kStepRecursionCapacity = 2048;

  struct Data;
  Data& data() { return *data_; }
  const Data& data() const { return *data_; }

 private:
  std::unique_ptr<Data> data_;
};

/// Solves the formulation from a cold start (an initial point from Section V, or a = 0 for the
/// dual). Allocates nothing.
SolveResult solve(const Formulation& formulation, const SolverSettings& settings,
                  Workspace& workspace, std::span<const ForceInequality> inequalities = {});

/// Solves warm-started from forces `previous` given in the CURRENT contact frames (same layout): they are
/// projected onto the new wrench constraints and used when still strictly admissible; otherwise
/// the solve falls back to a cold start. Allocates nothing.
SolveResult solve_warm(const Formulation& formulation, const SolverSettings& settings,
                       Workspace& workspace, const Eigen::Ref<const Eigen::VectorXd>& previous,
                       std::span<const ForceInequality> inequalities = {});

/// Solves warm-started from this workspace's last solution, whose forces are re-expressed in the
/// new contact frames first (the usual call in a cyclic controller). Cold when there is none.
/// With `inequalities` (interior-point only), the last solution is used where it is still
/// strictly inside them.
SolveResult solve_warm(const Formulation& formulation, const SolverSettings& settings,
                       Workspace& workspace, std::span<const ForceInequality> inequalities = {});

/// Phi and d2 at forces x (for analysis): returns false when P(x) is not positive definite.
bool evaluate_objective(const Formulation& formulation, Workspace& workspace,
                        const Eigen::Ref<const Eigen::VectorXd>& x, double& phi, double& d2);

/// The Newton direction grad_T Phi in x-coordinates at x (for the continuous flow (48)).
bool newton_direction(const Formulation& formulation, Workspace& workspace,
                      const Eigen::Ref<const Eigen::VectorXd>& x,
                      Eigen::Ref<Eigen::VectorXd> direction);

}  // namespace handrig::gfo
