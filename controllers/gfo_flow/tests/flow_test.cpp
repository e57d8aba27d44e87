// The continuous flow (48) against the paper's closed form (49)-(50).
//
// The expected h(P(t)) = e^{-beta t} (h(P0) - pi(C)) + pi(C) is evaluated with a projection built
// here, independently of gfo_flow's h_of: T = {P(y) : G y = 0} (the matrices of forces that
// exert no wrench), and the trace-orthogonal projection onto it is a KKT solve in x-coordinates
// on the raw grasp map G (not the orthonormalized constraint matrices h_of uses), with block
// inverses by LU (h_of uses Cholesky). The problem is built from its geometric description.
#include "handrig/gfo_flow/continuous_flow.hpp"

#include "handrig/gfo/formulation.hpp"
#include "handrig/gfo/grasp.hpp"
#include "handrig/gfo/solver.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

namespace handrig::gfo_flow {
namespace {

using gfo::ContactModel;
using gfo::Representation;

// c(u, v) = R (cos u cos v, cos u sin v, sin u), inward normal -c/R.
gfo::Contact sphere_contact(double radius_m, double u, double v, ContactModel model) {
  gfo::Contact c;
  const Eigen::Vector3d outward{std::cos(u) * std::cos(v), std::cos(u) * std::sin(v), std::sin(u)};
  c.position_m = radius_m * outward;
  c.normal = -outward;
  c.model = model;
  c.mu = 0.5;
  // Soft contacts: a torsional coefficient of 20 mm, small enough that the torsion cone matters.
  c.mu_torsion_m = model == ContactModel::soft_finger ? 0.02 : 0.0;
  return c;
}

// The paper's Section VIII-A grasp: R = 0.110 m, (u, v) = (0, 2pi/3), (0, 0), (0, -2pi/3).
std::vector<gfo::Contact> paper_contacts(ContactModel model) {
  const double pi = std::numbers::pi;
  std::vector<gfo::Contact> contacts;
  for (const double v : {2.0 * pi / 3.0, 0.0, -2.0 * pi / 3.0}) {
    contacts.push_back(sphere_contact(0.110, 0.0, v, model));
  }
  return contacts;
}

gfo::Wrench paper_wrench() {
  gfo::Wrench w{gfo::Wrench::Zero()};
  w(2) = -5.88;  // N: a 600 g object's weight
  return w;
}

// Optimal forces of a formulation by the discrete algorithms (Algorithm 4, tight stopping rule).
Eigen::VectorXd discrete_optimum(const gfo::Formulation& formulation) {
  gfo::Workspace workspace{formulation};
  const gfo::SolveResult result = gfo::solve(formulation, gfo::SolverSettings{}, workspace);
  EXPECT_EQ(result.status, gfo::SolveStatus::optimal)
      << gfo::to_string(result.status) << " after " << result.iterations << " iterations, d2 "
      << result.d2 << ", initial point iterations " << result.initial_point_iterations;
  return workspace.forces();
}

// The test's own matrix-space calculus on the flat block layout.
class Reference {
 public:
  explicit Reference(const gfo::Formulation& f) : f_{&f} {
    const Eigen::Index flat = f.flat_dim();
    const Eigen::Index kl = f.force_dim();
    a_ = Eigen::MatrixXd::Zero(flat, kl);
    weights_ = Eigen::VectorXd::Zero(flat);
    for (const gfo::ContactBlock& block : f.blocks()) {
      const int n2 = block.block_dim * block.block_dim;
      a_.block(block.flat_offset, block.x_offset, n2, block.force_dim) =
          block.A.topLeftCorner(n2, block.force_dim);
      weights_.segment(block.flat_offset, n2).setConstant(block.weight);
    }
    const Eigen::MatrixXd metric = a_.transpose() * weights_.asDiagonal() * a_;
    metric_lu_ = metric.fullPivLu();
    const Eigen::MatrixXd& g = f.grasp_map();
    const Eigen::MatrixXd m_inv_gt = metric_lu_.solve(g.transpose());
    schur_lu_ = (g * m_inv_gt).fullPivLu();
    m_inv_gt_ = m_inv_gt;
  }

  double inner(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const {
    return a.dot(weights_.asDiagonal() * b);
  }
  double norm(const Eigen::VectorXd& a) const { return std::sqrt(inner(a, a)); }

  // argmin ||A y - X|| subject to G y = 0, returned as the matrix A y.
  Eigen::VectorXd project(const Eigen::VectorXd& x_flat) const {
    const Eigen::VectorXd z = metric_lu_.solve(a_.transpose() * (weights_.asDiagonal() * x_flat));
    const Eigen::VectorXd y = z - m_inv_gt_ * schur_lu_.solve(f_->grasp_map() * z);
    return a_ * y;
  }

  Eigen::VectorXd matrix(const Eigen::VectorXd& x) const { return a_ * x; }

  Eigen::VectorXd inverse(const Eigen::VectorXd& p_flat) const {
    Eigen::VectorXd out{Eigen::VectorXd::Zero(p_flat.size())};
    for (const gfo::ContactBlock& block : f_->blocks()) {
      const Eigen::Index n = block.block_dim;
      const Eigen::MatrixXd p = Eigen::Map<const Eigen::MatrixXd>(p_flat.data() + block.flat_offset, n, n);
      Eigen::Map<Eigen::MatrixXd>(out.data() + block.flat_offset, n, n) = p.fullPivLu().inverse();
    }
    return out;
  }

  Eigen::VectorXd h(const Eigen::VectorXd& x) const { return project(inverse(matrix(x))); }

  Eigen::VectorXd pi_c() const {
    Eigen::VectorXd c{Eigen::VectorXd::Zero(f_->flat_dim())};
    for (const gfo::ContactBlock& block : f_->blocks()) {
      for (int k = 0; k < block.block_dim; ++k) {
        c(block.flat_offset + k + block.block_dim * k) = block.cost_weight;
      }
    }
    return project(c);
  }

 private:
  const gfo::Formulation* f_;
  Eigen::MatrixXd a_;
  Eigen::VectorXd weights_;
  Eigen::FullPivLU<Eigen::MatrixXd> metric_lu_;
  Eigen::FullPivLU<Eigen::MatrixXd> schur_lu_;
  Eigen::MatrixXd m_inv_gt_;
};

struct FlowCase {
  Representation representation;
  ContactModel model;
  double beta;  // 1/flow time
};

std::string case_name(const ::testing::TestParamInfo<FlowCase>& info) {
  std::string name = std::string{gfo::to_string(info.param.representation)} + "_" +
                     (info.param.model == ContactModel::point_with_friction ? "pcwf" : "soft") +
                     "_beta" + std::to_string(static_cast<int>(info.param.beta * 10.0));
  return name;
}

class FlowTest : public ::testing::TestWithParam<FlowCase> {
 protected:
  void SetUp() override {
    const FlowCase& c = GetParam();
    const std::vector<ContactModel> models(3, c.model);
    formulation_ = std::make_unique<gfo::Formulation>(models, c.representation);
    contacts_ = paper_contacts(c.model);
    ASSERT_TRUE(formulation_->update(contacts_, paper_wrench()));
    optimum_ = discrete_optimum(*formulation_);

    // x0: the optimum for other contact weights. It exerts the same wrench strictly inside the
    // cones, and is not optimal for C = I.
    std::vector<gfo::Contact> weighted = contacts_;
    weighted[0].cost_weight = 1.0;
    weighted[1].cost_weight = 3.0;
    weighted[2].cost_weight = 0.5;
    gfo::Formulation other{models, c.representation};
    ASSERT_TRUE(other.update(weighted, paper_wrench()));
    x0_ = discrete_optimum(other);
    ASSERT_GT((x0_ - optimum_).norm(), 0.1);

    reference_ = std::make_unique<Reference>(*formulation_);
    beta_ = c.beta;
    const int count = 201;
    for (int k = 0; k < count; ++k) times_.push_back(10.0 / beta_ * k / (count - 1));
    trajectory_ = Eigen::MatrixXd::Zero(formulation_->force_dim(), count);
    flow_ = std::make_unique<ContinuousFlow>(*formulation_);
    const FlowStatus status = flow_->integrate(x0_, beta_, times_, trajectory_);
    ASSERT_TRUE(status) << status.cvode_flag_name << " " << status.message;
  }

  std::unique_ptr<gfo::Formulation> formulation_;
  std::vector<gfo::Contact> contacts_;
  Eigen::VectorXd optimum_;
  Eigen::VectorXd x0_;
  std::unique_ptr<Reference> reference_;
  double beta_{1.0};
  std::vector<double> times_;
  Eigen::MatrixXd trajectory_;
  std::unique_ptr<ContinuousFlow> flow_;
};

// h_of and pi(C) of the library agree with the test's own projection.
TEST_P(FlowTest, HOfMatchesIndependentProjection) {
  const Reference& ref = *reference_;
  Eigen::VectorXd h{Eigen::VectorXd::Zero(formulation_->flat_dim())};
  ASSERT_TRUE(h_of(*formulation_, ref.matrix(x0_), h));
  const Eigen::VectorXd expected = ref.h(x0_);
  EXPECT_LT(ref.norm(h - expected), 1e-12 * ref.norm(expected));
  Eigen::VectorXd pi_c{Eigen::VectorXd::Zero(formulation_->flat_dim())};
  projected_cost(*formulation_, pi_c);
  EXPECT_LT(ref.norm(pi_c - ref.pi_c()), 1e-12 * ref.norm(ref.pi_c()));
  // h(P*) = pi(C) (eq. 46): the optimum of the discrete algorithms is the fixed point.
  ASSERT_TRUE(h_of(*formulation_, ref.matrix(optimum_), h));
  EXPECT_LT(ref.norm(h - ref.pi_c()), 1e-8 * ref.norm(ref.pi_c()));
  // Not positive definite: refused.
  EXPECT_FALSE(h_of(*formulation_, ref.matrix(-x0_), h));
}

// h(P(t)) follows e^{-beta t} (h(P0) - pi(C)) + pi(C).
//
// Bound: CVODE controls the local error per step at rtol |x| + atol (1e-10 relative); the flow
// contracts (in h it is linear with rate -beta), so the global error stays a modest multiple of
// that. An error dx moves h by pi(P^-1 P(dx) P^-1), i.e. relative to h0 by about cond(P) times
// the relative error of x. We assert 1e-7 relative to ||h(P0) - pi(C)||: 1000 x rtol, room for
// both factors, and still 3 orders of magnitude below the e^-10 = 4.5e-5 the closed form decays
// to, so the check sees the whole exponential curve.
TEST_P(FlowTest, FollowsClosedForm) {
  const Reference& ref = *reference_;
  const Eigen::VectorXd h0 = ref.h(x0_);
  const Eigen::VectorXd pi_c = ref.pi_c();
  const double scale = ref.norm(h0 - pi_c);
  ASSERT_GT(scale, 0.0);
  double worst = 0.0;
  for (std::size_t k = 0; k < times_.size(); ++k) {
    const double t = times_[k];
    const Eigen::VectorXd expected = std::exp(-beta_ * t) * (h0 - pi_c) + pi_c;
    const Eigen::VectorXd actual = ref.h(trajectory_.col(static_cast<Eigen::Index>(k)));
    worst = std::max(worst, ref.norm(actual - expected) / scale);
  }
  const FlowStats& s = flow_->stats();
  std::printf("[flow] %s beta=%.2f: max |h - closed form| / |h0 - pi(C)| = %.3e over [0, %.1f]; "
              "|h0 - pi(C)| = %.4e 1/N; CVODE steps %ld, rhs %ld (+%ld for Jacobians), "
              "jacobians %ld, error-test fails %ld, outside-cone rhs %ld\n",
              case_name({GetParam(), 0}).c_str(), beta_, worst, times_.back(), scale, s.steps,
              s.rhs_evaluations, s.jacobian_rhs_evaluations, s.jacobian_evaluations,
              s.error_test_failures, s.rhs_outside_cone);
  EXPECT_LT(worst, 1e-7);
}

// Tr(B_i P(t)) = f_i (and the structure constraints, in BHM) along the way.
TEST_P(FlowTest, KeepsConstraints) {
  Eigen::MatrixXd constraints(formulation_->flat_dim(), formulation_->constraint_count());
  Eigen::VectorXd rhs(formulation_->constraint_count());
  formulation_->constraint_matrices(constraints, rhs);
  Eigen::VectorXd p{Eigen::VectorXd::Zero(formulation_->flat_dim())};
  double worst = 0.0;
  double worst_wrench = 0.0;
  for (Eigen::Index k = 0; k < trajectory_.cols(); ++k) {
    formulation_->matrix_of_forces(trajectory_.col(k), p);
    for (Eigen::Index i = 0; i < constraints.cols(); ++i) {
      worst = std::max(worst, std::abs(formulation_->trace_inner(constraints.col(i), p) - rhs(i)));
    }
    worst_wrench = std::max(
        worst_wrench, (formulation_->grasp_map() * trajectory_.col(k) - paper_wrench()).norm());
  }
  std::printf("[flow] %s: max |Tr(B_i P) - f_i| = %.3e, max |G x - w| = %.3e N\n",
              case_name({GetParam(), 0}).c_str(), worst, worst_wrench);
  // The flow's velocity is in T, so a linear invariant: only rounding and the tolerance of the
  // Newton iteration (a fraction of rtol |x|, |x| ~ 5 N) can move it.
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT(worst_wrench, 1e-9);
}

// log ||h - pi(C)|| falls with slope -beta.
TEST_P(FlowTest, ExponentialRate) {
  const Reference& ref = *reference_;
  const Eigen::VectorXd pi_c = ref.pi_c();
  const Eigen::Index count = trajectory_.cols();
  Eigen::MatrixXd design{Eigen::MatrixXd::Ones(count, 2)};
  Eigen::VectorXd log_distance{Eigen::VectorXd::Zero(count)};
  for (Eigen::Index k = 0; k < count; ++k) {
    design(k, 1) = times_[static_cast<std::size_t>(k)];
    log_distance(k) = std::log(ref.norm(ref.h(trajectory_.col(k)) - pi_c));
  }
  const Eigen::Vector2d fit = design.colPivHouseholderQr().solve(log_distance);
  const double slope = fit(1);
  std::printf("[flow] %s: fitted slope of log|h - pi(C)| = %.9f (beta = %.2f, relative error %.3e)\n",
              case_name({GetParam(), 0}).c_str(), slope, beta_, std::abs(slope + beta_) / beta_);
  EXPECT_NEAR(slope, -beta_, 1e-3 * beta_);
}

// Phi(P(t)) never rises: dPhi/dt = -beta ||grad_T Phi||_g^2 <= 0.
TEST_P(FlowTest, ObjectiveNonIncreasing) {
  Eigen::VectorXd p{Eigen::VectorXd::Zero(formulation_->flat_dim())};
  double previous = std::numeric_limits<double>::infinity();
  double smallest_drop = std::numeric_limits<double>::infinity();
  for (Eigen::Index k = 0; k < trajectory_.cols(); ++k) {
    formulation_->matrix_of_forces(trajectory_.col(k), p);
    const double phi = formulation_->objective_of_matrix(p);
    ASSERT_TRUE(std::isfinite(phi));
    if (k > 0) {
      // Rounding in evaluating Phi (|Phi| ~ 10, a few ulps) is the only allowance.
      EXPECT_LE(phi, previous + 1e-13 * (1.0 + std::abs(previous))) << "at t = " << times_[static_cast<std::size_t>(k)];
      smallest_drop = std::min(smallest_drop, previous - phi);
    }
    previous = phi;
  }
  std::printf("[flow] %s: Phi(0) = %.12f, Phi(10/beta) = %.12f, smallest drop between samples %.3e\n",
              case_name({GetParam(), 0}).c_str(),
              formulation_->objective_of_matrix(reference_->matrix(x0_)), previous, smallest_drop);
}

// P(30/beta) is the discrete algorithms' optimum: by (49) the residual in h is e^-30 ~ 1e-13 of
// its start, below the integration error, so the tolerance 1e-8 (relative) measures the
// integrator and the discrete solver, not the decay.
TEST_P(FlowTest, EndsAtDiscreteOptimum) {
  const std::vector<double> end{30.0 / beta_};
  Eigen::MatrixXd x_end{Eigen::MatrixXd::Zero(formulation_->force_dim(), 1)};
  const FlowStatus status = flow_->integrate(x0_, beta_, end, x_end);
  ASSERT_TRUE(status) << status.cvode_flag_name << " " << status.message;
  const double relative = (x_end.col(0) - optimum_).norm() / optimum_.norm();
  const FlowStats& s = flow_->stats();
  std::printf("[flow] %s: |x(30/beta) - x*| / |x*| = %.3e (|x*| = %.4f N); steps %ld, rhs %ld (+%ld)\n",
              case_name({GetParam(), 0}).c_str(), relative, optimum_.norm(), s.steps,
              s.rhs_evaluations, s.jacobian_rhs_evaluations);
  EXPECT_LT(relative, 1e-8);
}

INSTANTIATE_TEST_SUITE_P(
    PaperGrasp, FlowTest,
    ::testing::Values(FlowCase{Representation::hhm, ContactModel::point_with_friction, 1.0},
                      FlowCase{Representation::hhm, ContactModel::point_with_friction, 2.5},
                      FlowCase{Representation::bhm, ContactModel::point_with_friction, 1.0},
                      FlowCase{Representation::bhm, ContactModel::point_with_friction, 2.5},
                      FlowCase{Representation::hhm, ContactModel::soft_finger, 1.0},
                      FlowCase{Representation::hhm, ContactModel::soft_finger, 2.5},
                      FlowCase{Representation::bhm, ContactModel::soft_finger, 1.0},
                      FlowCase{Representation::bhm, ContactModel::soft_finger, 2.5}),
    case_name);

// --- The integrator's interface.

class FlowInterface : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::vector<ContactModel> models(3, ContactModel::point_with_friction);
    formulation_ = std::make_unique<gfo::Formulation>(models, Representation::hhm);
    ASSERT_TRUE(formulation_->update(paper_contacts(ContactModel::point_with_friction), paper_wrench()));
    optimum_ = discrete_optimum(*formulation_);
    // A null-space perturbation of the optimum (no change of wrench), small enough to stay
    // inside the cones.
    Eigen::FullPivLU<Eigen::MatrixXd> lu{formulation_->grasp_map()};
    const Eigen::MatrixXd kernel = lu.kernel();
    x0_ = optimum_ + 0.3 * kernel.col(0).normalized();
  }
  std::unique_ptr<gfo::Formulation> formulation_;
  Eigen::VectorXd optimum_;
  Eigen::VectorXd x0_;
};

TEST_F(FlowInterface, AdamsAlsoConverges) {
  FlowSettings settings;
  settings.method = Method::adams;
  ContinuousFlow flow{*formulation_, settings};
  const std::vector<double> times{0.0, 1.0, 30.0};
  Eigen::MatrixXd x{Eigen::MatrixXd::Zero(formulation_->force_dim(), 3)};
  const FlowStatus status = flow.integrate(x0_, 1.0, times, x);
  ASSERT_TRUE(status) << status.message;
  EXPECT_EQ((x.col(0) - x0_).norm(), 0.0);  // t = 0 reports x0 itself
  EXPECT_LT((x.col(2) - optimum_).norm() / optimum_.norm(), 1e-8);
  std::printf("[flow] adams, null-space start: steps %ld, rhs %ld (+%ld)\n", flow.stats().steps,
              flow.stats().rhs_evaluations, flow.stats().jacobian_rhs_evaluations);
}

TEST_F(FlowInterface, RejectsBadArguments) {
  ContinuousFlow flow{*formulation_};
  const std::vector<double> times{0.0, 1.0};
  EXPECT_EQ(flow.integrate(x0_, 0.0, times, Observer{}).error, FlowError::invalid_argument);
  EXPECT_EQ(flow.integrate(x0_, -1.0, times, Observer{}).error, FlowError::invalid_argument);
  const std::vector<double> backwards{1.0, 0.5};
  EXPECT_EQ(flow.integrate(x0_, 1.0, backwards, Observer{}).error, FlowError::invalid_argument);
  const Eigen::VectorXd wrong_size{Eigen::VectorXd::Zero(2)};
  EXPECT_EQ(flow.integrate(wrong_size, 1.0, times, Observer{}).error, FlowError::invalid_argument);
  Eigen::MatrixXd wrong_shape{Eigen::MatrixXd::Zero(formulation_->force_dim(), 5)};
  EXPECT_EQ(flow.integrate(x0_, 1.0, times, wrong_shape).error, FlowError::invalid_argument);
  // Outside the cones (the negated optimum): not admissible, reported before CVODE starts.
  EXPECT_EQ(flow.integrate(-optimum_, 1.0, times, Observer{}).error, FlowError::not_admissible);
}

TEST_F(FlowInterface, ReportsCvodeFailureWithFlag) {
  FlowSettings settings;
  settings.max_steps = 3;  // far too few for t = 50
  ContinuousFlow flow{*formulation_, settings};
  const std::vector<double> times{50.0};
  const FlowStatus status = flow.integrate(x0_, 1.0, times, Observer{});
  EXPECT_EQ(status.error, FlowError::integration_failed);
  EXPECT_EQ(status.cvode_flag_name, "CV_TOO_MUCH_WORK");
  EXPECT_LT(status.cvode_flag, 0);
  EXPECT_FALSE(status.message.empty());
  EXPECT_GT(status.t_reached, 0.0);
  EXPECT_LT(status.t_reached, 50.0);
}

TEST_F(FlowInterface, ObserverCanStop) {
  ContinuousFlow flow{*formulation_};
  const std::vector<double> times{0.0, 1.0, 2.0, 3.0};
  int calls = 0;
  const FlowStatus status =
      flow.integrate(x0_, 1.0, times, [&](double t, const Eigen::Ref<const Eigen::VectorXd>&) {
        ++calls;
        return t < 1.5;
      });
  EXPECT_EQ(status.error, FlowError::stopped);
  EXPECT_EQ(calls, 3);
  EXPECT_EQ(status.t_reached, 2.0);
}

TEST_F(FlowInterface, ReusableAfterUpdateAndMove) {
  ContinuousFlow first{*formulation_};
  ContinuousFlow flow{std::move(first)};
  const std::vector<double> times{30.0};
  Eigen::MatrixXd x{Eigen::MatrixXd::Zero(formulation_->force_dim(), 1)};
  ASSERT_TRUE(flow.integrate(x0_, 1.0, times, x));
  // A heavier object: same layout, new numbers; the flow follows the formulation.
  gfo::Wrench heavier = paper_wrench();
  heavier(2) = -9.81;
  ASSERT_TRUE(formulation_->update(paper_contacts(ContactModel::point_with_friction), heavier));
  const Eigen::VectorXd new_optimum = discrete_optimum(*formulation_);
  const Eigen::VectorXd start = new_optimum * 1.0;  // exactly admissible
  Eigen::FullPivLU<Eigen::MatrixXd> lu{formulation_->grasp_map()};
  const Eigen::VectorXd perturbed = start + 0.3 * lu.kernel().col(0).normalized();
  ASSERT_TRUE(flow.integrate(perturbed, 1.0, times, x));
  EXPECT_LT((x.col(0) - new_optimum).norm() / new_optimum.norm(), 1e-8);
}

}  // namespace
}  // namespace handrig::gfo_flow
