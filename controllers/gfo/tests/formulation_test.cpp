// The formulation against hand computations: contact frames, the grasp map, the cone matrices
// of eqs. (4), (5), (7), (8), the orthonormalized constraints of (11), and input errors.
#include "handrig/gfo/formulation.hpp"
#include "test_problems.hpp"

#include <Eigen/LU>
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

namespace {

using namespace handrig::gfo;

Contact contact_at(Eigen::Vector3d p, Eigen::Vector3d n, ContactModel model = ContactModel::point_with_friction) {
  Contact c;
  c.position_m = p;
  c.normal = n;
  c.model = model;
  c.mu = 0.5;
  c.mu_torsion_m = 0.02;
  return c;
}

TEST(ContactFrame, NormalAlongMinusX_FirstTangentIsY) {
  // |n| = (1, 0, 0): y and z tie as least aligned; the first (y) wins. t2 = n x t1 = -z.
  const Eigen::Matrix3d R = contact_frame(contact_at({0.1, 0, 0}, {-1, 0, 0}));
  EXPECT_TRUE(R.col(0).isApprox(Eigen::Vector3d(0, 1, 0)));
  EXPECT_TRUE(R.col(1).isApprox(Eigen::Vector3d(0, 0, -1)));
  EXPECT_TRUE(R.col(2).isApprox(Eigen::Vector3d(-1, 0, 0)));
}

TEST(ContactFrame, GivenTangent_IsMadeOrthogonalToTheNormal) {
  Contact c = contact_at({0, 0, 0}, {0, 0, 2});
  c.has_tangent = true;
  c.tangent = {1, 0, 1};
  const Eigen::Matrix3d R = contact_frame(c);
  EXPECT_TRUE(R.col(0).isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_TRUE(R.col(1).isApprox(Eigen::Vector3d(0, 1, 0)));
  EXPECT_NEAR(R.determinant(), 1.0, 1e-15);
}

TEST(GraspMap, OnePointContact_MatchesHandComputation) {
  const std::vector<ContactModel> models{ContactModel::point_with_friction};
  Formulation f(models, Representation::hhm);
  const std::vector<Contact> contacts{contact_at({0.1, 0, 0}, {-1, 0, 0})};
  ASSERT_TRUE(f.update(contacts, Wrench::Zero()));
  Eigen::MatrixXd expected(6, 3);
  // columns t1 = y, t2 = -z, n = -x; torques p x column with p = (0.1, 0, 0).
  expected << 0, 0, -1,
              1, 0, 0,
              0, -1, 0,
              0, 0, 0,
              0, 0.1, 0,
              0.1, 0, 0;
  EXPECT_TRUE(f.grasp_map().isApprox(expected, 1e-15));
}

TEST(GraspMap, SoftContact_TorsionColumnIsTheNormalAsMoment) {
  const std::vector<ContactModel> models{ContactModel::soft_finger};
  Formulation f(models, Representation::hhm);
  const std::vector<Contact> contacts{contact_at({0.1, 0, 0}, {-1, 0, 0}, ContactModel::soft_finger)};
  ASSERT_TRUE(f.update(contacts, Wrench::Zero()));
  Eigen::Matrix<double, 6, 1> expected;
  expected << 0, 0, 0, -1, 0, 0;
  EXPECT_TRUE(f.grasp_map().col(3).isApprox(expected));
}

TEST(ConeMatrix, HhmPointContact_IsEquation7) {
  const std::vector<ContactModel> models{ContactModel::point_with_friction};
  Formulation f(models, Representation::hhm);
  const std::vector<Contact> contacts{contact_at({0.1, 0, 0}, {-1, 0, 0})};
  ASSERT_TRUE(f.update(contacts, Wrench::Zero()));
  Eigen::VectorXd x(3), flat(4);
  x << 0.3, -0.2, 2.0;  // mu x3 = 1
  f.matrix_of_forces(x, flat);
  EXPECT_NEAR(flat(0), 1.3, 1e-15);
  EXPECT_NEAR(flat(1), -0.2, 1e-15);
  EXPECT_NEAR(flat(2), -0.2, 1e-15);
  EXPECT_NEAR(flat(3), 0.7, 1e-15);
  // Phi = Tr P - log det P = 2 - log(1.3 * 0.7 - 0.04)
  EXPECT_NEAR(f.objective_of_matrix(flat), 2.0 - std::log(0.87), 1e-14);
}

TEST(ConeMatrix, BhmPointContact_IsEquation4WithThreeStructureConstraints) {
  const std::vector<ContactModel> models{ContactModel::point_with_friction};
  Formulation f(models, Representation::bhm);
  const std::vector<Contact> contacts{contact_at({0.1, 0, 0}, {-1, 0, 0})};
  ASSERT_TRUE(f.update(contacts, Wrench::Zero()));
  Eigen::VectorXd x(3), flat(9);
  x << 0.3, -0.2, 2.0;
  f.matrix_of_forces(x, flat);
  Eigen::Matrix3d expected;
  expected << 1, 0, 0.3, 0, 1, -0.2, 0.3, -0.2, 1;
  EXPECT_TRUE(Eigen::Map<Eigen::Matrix3d>(flat.data()).isApprox(expected));
  EXPECT_EQ(f.blocks()[0].structure_count, 3);  // Q12 = 0, Q11 = Q22 = Q33
  // det Q = a (a^2 - x1^2 - x2^2) with a = 1: Phi = 3 - log(1 - 0.09 - 0.04)
  EXPECT_NEAR(f.objective_of_matrix(flat), 3.0 - std::log(0.87), 1e-14);
}

TEST(ConeMatrix, HhmSoftContact_ObjectiveEqualsTheHermitianFormula) {
  const std::vector<ContactModel> models{ContactModel::soft_finger};
  Formulation f(models, Representation::hhm);
  const std::vector<Contact> contacts{contact_at({0.1, 0, 0}, {-1, 0, 0}, ContactModel::soft_finger)};
  ASSERT_TRUE(f.update(contacts, Wrench::Zero()));
  Eigen::VectorXd x(4), flat(16);
  x << 0.2, -0.1, 1.5, 0.01;
  f.matrix_of_forces(x, flat);
  // eq. (8) by hand, with complex arithmetic.
  const double mu = 0.5, mu_t = 0.02;
  using C = std::complex<double>;
  const C p11 = x(2) + x(0) / mu, p22 = x(2) - x(0) / mu;
  const C p12 = C(x(1) / mu, -x(3) / mu_t);
  const double trace = (p11 + p22).real();
  const double det = (p11 * p22 - p12 * std::conj(p12)).real();
  EXPECT_NEAR(f.objective_of_matrix(flat), trace - std::log(det), 1e-13);
}

TEST(ConeMatrix, BhmSoftContact_HasSixStructureConstraints) {
  const std::vector<ContactModel> models{ContactModel::soft_finger};
  Formulation f(models, Representation::bhm);
  EXPECT_EQ(f.blocks()[0].structure_count, 6);
}

class Constraints : public ::testing::TestWithParam<Representation> {};

TEST_P(Constraints, OrthonormalAndReproduceTheTransformedWrench) {
  std::vector<Contact> contacts = test_grasps::paper_contacts();
  contacts.push_back(contact_at({0, 0, 0.11}, {0, 0, -1}, ContactModel::soft_finger));
  std::vector<ContactModel> models;
  for (const Contact& c : contacts) models.push_back(c.model);
  Formulation f(models, GetParam());
  ASSERT_TRUE(f.update(contacts, test_grasps::paper_wrench()));
  EXPECT_EQ(f.wrench_rank(), 6);
  Eigen::MatrixXd K(f.flat_dim(), f.constraint_count());
  Eigen::VectorXd rhs(f.constraint_count());
  f.constraint_matrices(K, rhs);
  for (int i = 0; i < K.cols(); ++i) {
    for (int j = 0; j < K.cols(); ++j) {
      EXPECT_NEAR(f.trace_inner(K.col(i), K.col(j)), i == j ? 1.0 : 0.0, 1e-12);
    }
  }
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(f.force_dim(), 0.3, 2.0);
  Eigen::VectorXd flat(f.flat_dim());
  f.matrix_of_forces(x, flat);
  const Eigen::Matrix<double, 6, 1> transformed = f.wrench_transform() * (f.grasp_map() * x);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(f.trace_inner(K.col(i), flat), transformed(i), 1e-12);
  for (int i = 6; i < K.cols(); ++i) EXPECT_NEAR(f.trace_inner(K.col(i), flat), 0.0, 1e-12);
  // f_o transformed to match: T w.
  const Eigen::Matrix<double, 6, 1> tw = f.wrench_transform() * test_grasps::paper_wrench();
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(rhs(i), tw(i), 1e-12);
}

INSTANTIATE_TEST_SUITE_P(BothRepresentations, Constraints,
                         ::testing::Values(Representation::hhm, Representation::bhm));

TEST(Update, NonFiniteNormal_ReportsContactAndKeepsProblem) {
  std::vector<Contact> contacts = test_grasps::paper_contacts();
  const std::vector<ContactModel> models(3, ContactModel::point_with_friction);
  Formulation f(models, Representation::hhm);
  ASSERT_TRUE(f.update(contacts, test_grasps::paper_wrench()));
  const Eigen::MatrixXd before = f.grasp_map();
  contacts[1].normal(0) = std::nan("");
  const InputCheck check = f.update(contacts, test_grasps::paper_wrench());
  EXPECT_EQ(check.error, InputError::non_finite_normal);
  EXPECT_EQ(check.contact_index, 1);
  EXPECT_EQ(f.grasp_map(), before);
}

TEST(Update, EachBadValue_IsNamed) {
  const std::vector<ContactModel> models(3, ContactModel::point_with_friction);
  Formulation f(models, Representation::hhm);
  auto check = [&](auto mutate) {
    std::vector<Contact> contacts = test_grasps::paper_contacts();
    mutate(contacts);
    return f.update(contacts, test_grasps::paper_wrench()).error;
  };
  EXPECT_EQ(check([](auto& c) { c[0].normal.setZero(); }), InputError::zero_normal);
  EXPECT_EQ(check([](auto& c) { c[2].mu = 0.0; }), InputError::non_positive_mu);
  EXPECT_EQ(check([](auto& c) { c[2].mu = -1.0; }), InputError::non_positive_mu);
  EXPECT_EQ(check([](auto& c) { c[0].position_m(2) = INFINITY; }), InputError::non_finite_position);
  EXPECT_EQ(check([](auto& c) { c[0].model = ContactModel::soft_finger; }), InputError::model_changed);
  EXPECT_EQ(check([](auto& c) { c.pop_back(); }), InputError::wrong_contact_count);
  EXPECT_EQ(check([](auto& c) { c[1].cost_weight = 0.0; }), InputError::non_positive_cost_weight);
  EXPECT_EQ(check([](auto& c) { c[1].has_tangent = true; c[1].tangent = c[1].normal; }),
            InputError::tangent_parallel_to_normal);
  std::vector<Contact> contacts = test_grasps::paper_contacts();
  Wrench w = test_grasps::paper_wrench();
  w(4) = std::nan("");
  EXPECT_EQ(f.update(contacts, w).error, InputError::non_finite_wrench);
}

TEST(Update, SoftContactWithoutTorsionalMu_IsRejected) {
  const std::vector<ContactModel> models{ContactModel::soft_finger};
  Formulation f(models, Representation::hhm);
  Contact c = contact_at({0.1, 0, 0}, {-1, 0, 0}, ContactModel::soft_finger);
  c.mu_torsion_m = 0.0;
  const std::vector<Contact> contacts{c};
  EXPECT_EQ(f.update(contacts, Wrench::Zero()).error, InputError::non_positive_torsional_mu);
}

TEST(RankDeficientGrasp, TorqueAboutTheLineThroughTwoPointContacts_IsOutsideTheRange) {
  const std::vector<ContactModel> models(2, ContactModel::point_with_friction);
  Formulation f(models, Representation::hhm);
  const std::vector<Contact> contacts{contact_at({0.05, 0, 0}, {-1, 0, 0}),
                                      contact_at({-0.05, 0, 0}, {1, 0, 0})};
  Wrench w = Wrench::Zero();
  w(3) = 0.1;  // torque about x, the line through both contacts
  ASSERT_TRUE(f.update(contacts, w));
  EXPECT_EQ(f.wrench_rank(), 5);
  EXPECT_FALSE(f.wrench_in_range());
  EXPECT_GT(f.wrench_range_residual(), 0.05);
  const Wrench& y = f.range_certificate();
  EXPECT_NEAR((y.transpose() * f.grasp_map()).norm(), 0.0, 1e-12);
  EXPECT_GT(y.dot(w), 0.0);
}

// Limits and magnitudes (issue: overflow gave false verdicts, size had no limit).
TEST(Update, NormalOfLength1e300_GivesTheFrameOfTheUnitNormal) {
  Contact unit;
  unit.position_m = Eigen::Vector3d(0.11, 0.0, 0.0);
  unit.normal = Eigen::Vector3d(-1.0, 0.0, 0.0);
  Contact huge = unit;
  huge.normal = Eigen::Vector3d(-1e300, 0.0, 0.0);
  Contact tiny = unit;
  tiny.normal = Eigen::Vector3d(-1e-300, 0.0, 0.0);
  ASSERT_EQ(check_contact(huge), InputError::none);
  ASSERT_EQ(check_contact(tiny), InputError::none);
  EXPECT_TRUE(contact_frame(huge).isApprox(contact_frame(unit), 1e-15));
  EXPECT_TRUE(contact_frame(tiny).isApprox(contact_frame(unit), 1e-15));
  Contact zero = unit;
  zero.normal.setZero();
  EXPECT_EQ(check_contact(zero), InputError::zero_normal);
}

TEST(Update, ValuesBeyondTheLimits_AreRefusedWithTheLimitNamed) {
  Contact c;
  c.position_m = Eigen::Vector3d(1.5e3, 0.0, 0.0);
  c.normal = Eigen::Vector3d(-1.0, 0.0, 0.0);
  EXPECT_EQ(check_contact(c), InputError::position_out_of_range);
  EXPECT_NE(describe(InputError::position_out_of_range).find("1e3 m"), std::string_view::npos);
  c.position_m = Eigen::Vector3d(0.1, 0.0, 0.0);
  c.mu = 2e3;
  EXPECT_EQ(check_contact(c), InputError::friction_out_of_range);
  c.mu = 0.5;
  c.cost_weight = 1e-9;
  EXPECT_EQ(check_contact(c), InputError::cost_weight_out_of_range);
  c.cost_weight = 1.0;
  const std::vector<ContactModel> models(1, ContactModel::point_with_friction);
  Formulation f(models, Representation::hhm);
  Wrench w = Wrench::Zero();
  w(2) = 2e9;
  const InputCheck check = f.update(std::vector<Contact>{c}, w);
  EXPECT_EQ(check.error, InputError::wrench_out_of_range);
  EXPECT_NE(describe(check.error).find("1e9"), std::string_view::npos);
}

TEST(Formulation, MoreContactsThanTheLimit_ThrowsNamingIt) {
  const std::vector<ContactModel> models(static_cast<std::size_t>(kMaxContacts) + 1, ContactModel::point_with_friction);
  try {
    Formulation f(models, Representation::hhm);
    FAIL() << "501 contacts accepted";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("kMaxContacts"), std::string::npos) << error.what();
  }
}

}  // namespace

namespace {

// By hand: mu = 0.5, tangential (0.3, 0.4) N has |t| / mu = 1 N, so 2 N of normal force is 1 N
// inside; a torsion of 0.02 N m at mu_t = 0.01 m adds (0.02 / 0.01)^2 = 4 under the root:
// 2 - sqrt(5) N, outside.
TEST(ConeMargin, PointAndSoftContacts_ByHand) {
  handrig::gfo::Contact point;
  point.mu = 0.5;
  EXPECT_NEAR(handrig::gfo::cone_margin(point, Eigen::Vector3d(0.3, 0.4, 2.0)), 1.0, 1e-15);
  handrig::gfo::Contact soft = point;
  soft.model = handrig::gfo::ContactModel::soft_finger;
  soft.mu_torsion_m = 0.01;
  EXPECT_NEAR(handrig::gfo::cone_margin(soft, Eigen::Vector4d(0.3, 0.4, 2.0, 0.02)), 2.0 - std::sqrt(5.0), 1e-15);
}

}  // namespace
