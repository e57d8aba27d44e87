// Algorithm 5 with extra LMI constraints F(y) >= 0 bounding normal forces, against a case whose
// answer is derived by hand.
#include "handrig/gfo/solver.hpp"
#include "test_problems.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace {

using namespace handrig::gfo;

// Two opposing point contacts on the x axis squeezing nothing (w = 0), mu = 0.5. By symmetry
// and balance x_t = 0 and both normal forces are equal, N. HHM: Phi = 2 (2 mu N - 2 log(mu N)),
// minimized at mu N = 1: N = 2 N. Phi decreases on (0, 2), so a limit N <= 1.5 is active:
// the constrained optimum is N = 1.5.
struct OpposingPair {
  std::vector<ContactModel> models{ContactModel::point_with_friction, ContactModel::point_with_friction};
  Formulation formulation{models, Representation::hhm};
  OpposingPair() {
    std::vector<Contact> contacts(2);
    contacts[0].position_m = {0.05, 0, 0};
    contacts[0].normal = {-1, 0, 0};
    contacts[1].position_m = {-0.05, 0, 0};
    contacts[1].normal = {1, 0, 0};
    EXPECT_TRUE(formulation.update(contacts, Wrench::Zero()));
  }
};

SolverSettings interior_point() {
  SolverSettings s;
  s.algorithm = Algorithm::interior_point;
  return s;
}

TEST(InteriorPoint, WithoutLimits_NormalForcesAreTwoNewtons) {
  OpposingPair pair;
  Workspace ws(pair.formulation);
  ASSERT_EQ(solve(pair.formulation, interior_point(), ws).status, SolveStatus::optimal);
  EXPECT_NEAR(ws.forces()(2), 2.0, 1e-9);
  EXPECT_NEAR(ws.forces()(5), 2.0, 1e-9);
}

// The pair with contact 0's normal force held at N <= 1.5, active.
SolveResult solve_with_active_limit(const OpposingPair& pair, Workspace& ws) {
  const ForceInequality limit = normal_force_limit(0, 1.5);
  return solve(pair.formulation, interior_point(), ws, std::span(&limit, 1));
}

TEST(InteriorPoint, ActiveNormalForceLimit_HoldsTheForceAtTheLimit) {
  OpposingPair pair;
  Workspace ws(pair.formulation, 0, 1);
  ASSERT_EQ(solve_with_active_limit(pair, ws).status, SolveStatus::optimal);
  EXPECT_LT(ws.forces()(2), 1.5);
  EXPECT_NEAR(ws.forces()(2), 1.5, 1e-8);
  EXPECT_NEAR(ws.forces()(5), 1.5, 1e-8);
}

// Algorithm 5 counts its centrings as iterations and its Newton steps apart. With the limit
// active the centre x*(t) moves with every tenfold t (the limit's multiplier is 1 / (t slack)),
// so every centring after the first takes at least one Newton step; the other algorithms have
// no inner steps to report.
TEST(InteriorPoint, ReportsItsNewtonStepsBesideItsCentrings) {
  OpposingPair pair;
  Workspace ws(pair.formulation, 0, 1);
  const SolveResult result = solve_with_active_limit(pair, ws);
  ASSERT_EQ(result.status, SolveStatus::optimal);
  EXPECT_GE(result.iterations, 5);  // m / t below the tolerance 1e-10 needs t >= 1e10: 11 centrings
  EXPECT_GE(result.inner_iterations, result.iterations - 1);
  SolverSettings newton;
  newton.algorithm = Algorithm::newton_recursive;
  const SolveResult other = solve(pair.formulation, newton, ws);
  ASSERT_EQ(other.status, SolveStatus::optimal);
  EXPECT_EQ(other.inner_iterations, 0);
}

TEST(InteriorPoint, InactiveLimit_LeavesTheOptimumUnchanged) {
  OpposingPair pair;
  Workspace ws(pair.formulation, 0, 2);
  const ForceInequality limits[] = {normal_force_limit(0, 2.5), normal_force_limit(1, 3.0)};
  ASSERT_EQ(solve(pair.formulation, interior_point(), ws, limits).status, SolveStatus::optimal);
  EXPECT_NEAR(ws.forces()(2), 2.0, 1e-8);
}

TEST(InteriorPoint, LimitBelowWhatFrictionNeeds_IsInfeasible) {
  // The paper's grasp: each finger carries 1.96 N tangentially, so needs N > 1.96 / 0.5 = 3.92 N.
  const std::vector<ContactModel> models(3, ContactModel::point_with_friction);
  Formulation f(models, Representation::hhm);
  ASSERT_TRUE(f.update(test_grasps::paper_contacts(), test_grasps::paper_wrench()));
  Workspace ws(f, 0, 3);
  const ForceInequality limits[] = {normal_force_limit(0, 3.5), normal_force_limit(1, 10.0),
                                    normal_force_limit(2, 10.0)};
  const SolveResult result = solve(f, interior_point(), ws, limits);
  EXPECT_EQ(result.status, SolveStatus::infeasible);
  EXPECT_EQ(result.reason, SolveReason::no_admissible_force);
}

// The paper's grasp (unconstrained normal forces 5.0455 N) with strongly active limits: one
// contact held to 4.54 N (90 %), or two to 4.5 N. These ended `numerical_failure` (duality gap
// 3.3e-8 for the two) from every initial point until the centring's line search compared
// values of Psi ~ t Phi (1e12 at t = 1e11) whose rounding exceeded a Newton step's decrease, and
// the certificate took the limits' multipliers as 1 / (t slack) at a centre that was off along the
// limit (docs/gfo.md, "Force limits and the certificate").
//
// Expected values: the numpy/cvxopt reference, cvxopt.solvers.cp with the limits as linear
// inequalities, then Newton on the face of the active limits (KKT residual <= 1.1e-15, every
// multiplier positive):
//   /usr/bin/python3 -c 'import sys, json; sys.path.insert(0, "controllers/gfo/tests/reference");
//     import gfo_reference as ref; p = json.load(open("controllers/gfo_cli/tests/problems/paper.json"));
//     p["contacts"][0]["max_normal_force"] = 4.54; r = ref.solve(p, "hhm");
//     print(repr(r["objective"]), [c["x"] for c in r["contacts"]], r["active_limits"])'
// (and likewise with contacts 0 and 1 at 4.5, and in "bhm").
struct LimitedPaperCase {
  std::vector<ForceInequality> limits;
  Representation representation;
  double objective;
  std::vector<double> normal_forces;
};

void expect_reference_optimum(const LimitedPaperCase& expected, InitialPointMethod initial) {
  const std::vector<ContactModel> models(3, ContactModel::point_with_friction);
  Formulation f(models, expected.representation);
  ASSERT_TRUE(f.update(test_grasps::paper_contacts(), test_grasps::paper_wrench()));
  Workspace ws(f, 0, 3);
  SolverSettings s = interior_point();
  s.initial_point = initial;
  const SolveResult result = solve(f, s, ws, expected.limits);
  ASSERT_EQ(result.status, SolveStatus::optimal) << describe(result.reason) << " gap " << result.duality_gap;
  EXPECT_LE(result.duality_gap, s.gap_tolerance);
  // Phi(x) - Phi* <= duality_gap <= 1e-9: the reference's optimum is within the gap.
  EXPECT_GE(result.objective, expected.objective - 1e-12);
  EXPECT_LE(result.objective, expected.objective + result.duality_gap + 1e-12);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(ws.forces()(3 * i + 2), expected.normal_forces[static_cast<std::size_t>(i)], 1e-8) << i;
  for (const ForceInequality& limit : expected.limits) EXPECT_LT(ws.forces()(3 * limit.contact + 2), limit.bound);
  // No centring runs into the cap of 100 Newton steps at the rounding floor (12 centrings).
  EXPECT_LT(result.inner_iterations, 100);
}

const LimitedPaperCase kOneAt90Percent{
    {normal_force_limit(0, 4.54)}, Representation::hhm, 12.56664804079547,
    {4.54, 4.938888932295054, 4.9388889322950575}};
const LimitedPaperCase kTwoAt4_5{
    {normal_force_limit(0, 4.5), normal_force_limit(1, 4.5)}, Representation::hhm, 12.797655030512853,
    {4.5, 4.5, 4.766367085449776}};

TEST(InteriorPoint, PaperGraspOneContactAt90Percent_IsCertifiedAtTheReferenceOptimum) {
  for (const InitialPointMethod initial : {InitialPointMethod::automatic, InitialPointMethod::han_blocks,
                                           InitialPointMethod::han, InitialPointMethod::gradient}) {
    SCOPED_TRACE(to_string(initial));
    expect_reference_optimum(kOneAt90Percent, initial);
  }
  // The grasp is symmetric: the limit on contact 1 (whose frame differs) gives the same optimum.
  expect_reference_optimum({{normal_force_limit(1, 4.54)}, Representation::hhm, 12.566648040795473,
                            {4.938888932295054, 4.54, 4.9388889322950575}},
                           InitialPointMethod::automatic);
}

TEST(InteriorPoint, PaperGraspTwoContactsAt4_5N_IsCertifiedAtTheReferenceOptimum) {
  for (const InitialPointMethod initial : {InitialPointMethod::automatic, InitialPointMethod::han_blocks,
                                           InitialPointMethod::han, InitialPointMethod::gradient}) {
    SCOPED_TRACE(to_string(initial));
    expect_reference_optimum(kTwoAt4_5, initial);
  }
}

TEST(InteriorPoint, PaperGraspWithActiveLimitsInBhm_IsCertifiedAtTheReferenceOptimum) {
  expect_reference_optimum({{normal_force_limit(0, 4.54)}, Representation::bhm, 17.080342317851873,
                            {4.54, 4.728952991638584, 4.728952991638589}},
                           InitialPointMethod::automatic);
  expect_reference_optimum({{normal_force_limit(0, 4.5), normal_force_limit(1, 4.5)}, Representation::bhm,
                            17.175080985104334, {4.5, 4.5, 4.662179381236301}},
                           InitialPointMethod::automatic);
}

// A normal-force limit <= 0 (or not finite) admits no force strictly inside a friction cone: it
// is refused as invalid input naming its contact, never solved into `infeasible`.
TEST(InteriorPoint, NormalForceLimitNotPositive_IsRefusedNamingTheContact) {
  const std::vector<ContactModel> models(3, ContactModel::point_with_friction);
  Formulation f(models, Representation::hhm);
  ASSERT_TRUE(f.update(test_grasps::paper_contacts(), test_grasps::paper_wrench()));
  Workspace ws(f, 0, 3);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const double bound : {0.0, -0.0, -1.0, -inf, nan, inf}) {
    SCOPED_TRACE(bound);
    const ForceInequality limits[] = {normal_force_limit(0, 10.0), normal_force_limit(2, bound)};
    const InputCheck check = check_inequalities(f, limits);
    EXPECT_FALSE(check);
    EXPECT_EQ(check.contact_index, 2);
    EXPECT_EQ(check.error, std::isfinite(bound) ? InputError::non_positive_normal_force_limit
                                                : InputError::invalid_force_inequality);
    const SolveResult result = solve(f, interior_point(), ws, limits);
    EXPECT_EQ(result.status, SolveStatus::invalid_input);
    EXPECT_EQ(result.reason, SolveReason::invalid_inequality);
  }
  EXPECT_NE(describe(InputError::non_positive_normal_force_limit).find("max_normal_force must be finite and > 0"),
            std::string_view::npos);
  EXPECT_NE(describe(SolveReason::invalid_inequality).find("max_normal_force must be > 0"), std::string_view::npos);
  // A contact the grasp does not have.
  const ForceInequality elsewhere = normal_force_limit(3, 5.0);
  EXPECT_EQ(check_inequalities(f, std::span(&elsewhere, 1)).error, InputError::invalid_force_inequality);
  EXPECT_EQ(solve(f, interior_point(), ws, std::span(&elsewhere, 1)).reason, SolveReason::invalid_inequality);
  // Valid limits pass the check.
  const ForceInequality valid[] = {normal_force_limit(0, 4.54), normal_force_limit(1, 1e-3)};
  EXPECT_TRUE(check_inequalities(f, valid));
}

// Only the normal-force limit's form is held to a positive bound: -x3 <= -5.2 asks contact 0 for
// a normal force of at least 5.2 N (above its unconstrained 5.05 N), and is solved.
TEST(InteriorPoint, MinimumNormalForce_WithANegativeBound_IsSolved) {
  const std::vector<ContactModel> models(3, ContactModel::point_with_friction);
  Formulation f(models, Representation::hhm);
  ASSERT_TRUE(f.update(test_grasps::paper_contacts(), test_grasps::paper_wrench()));
  Workspace ws(f, 0, 1);
  ForceInequality at_least;
  at_least.contact = 0;
  at_least.coefficients = Eigen::Vector4d(0.0, 0.0, -1.0, 0.0);
  at_least.bound = -5.2;
  EXPECT_TRUE(check_inequalities(f, std::span(&at_least, 1)));
  const SolveResult result = solve(f, interior_point(), ws, std::span(&at_least, 1));
  ASSERT_EQ(result.status, SolveStatus::optimal) << describe(result.reason);
  EXPECT_GT(ws.forces()(2), 5.2);
  EXPECT_NEAR(ws.forces()(2), 5.2, 1e-8);
}

TEST(InteriorPoint, LimitsWithAnotherAlgorithm_AreRejected) {
  OpposingPair pair;
  Workspace ws(pair.formulation, 0, 1);
  const ForceInequality limit = normal_force_limit(0, 1.5);
  SolverSettings s;
  s.algorithm = Algorithm::newton_recursive;
  const SolveResult result = solve(pair.formulation, s, ws, std::span(&limit, 1));
  EXPECT_EQ(result.status, SolveStatus::invalid_input);
  EXPECT_EQ(result.reason, SolveReason::unsupported_constraint);
}

}  // namespace
