#include "handrig/contact_world/contact_world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

namespace handrig::contact_world {
namespace {

constexpr double kDt{1e-3};  // [s]

kinematics::Se3 at(const Eigen::Vector3d& p) { return {kinematics::Mat3::Identity(), p}; }

TEST(ContactWorld, ObjectReleasedWithoutFingers_FallsAsHalfGTSquared) {
  ContactWorldConfig config{};
  ContactWorld world{config};
  for (std::size_t i{0}; i < config.fingertip_count; ++i) world.set_fingertip_enabled(i, false);
  RigidBodyState s{};
  s.position_m = Eigen::Vector3d{0.0, 0.0, 1.0};
  world.set_object_state(s);
  for (int k{1}; k <= 1000; ++k) {
    ASSERT_EQ(world.step(kDt), StepStatus::ok);
    if (k % 250 == 0) {
      const double t{k * kDt};
      const double expected_drop{0.5 * config.gravity_m_per_s2 * t * t};
      const double drop{1.0 - world.object_state().position_m.z()};
      // Semi-implicit Euler drops g h^2 n (n + 1) / 2: a relative excess of 1/n (0.4 % at 250).
      EXPECT_NEAR(drop / expected_drop, 1.0, 0.005) << "t = " << t;
    }
  }
}

TEST(ContactWorld, ObjectRestingOnOneFingertip_NormalForceIsWeightAndDepthIsWeightOverK) {
  ContactWorldConfig config{};
  ContactWorld world{config};
  world.set_fingertip_enabled(1, false);
  world.set_fingertip_enabled(2, false);
  world.set_fingertip_pose(0, at(Eigen::Vector3d::Zero()));
  RigidBodyState s{};
  s.position_m = Eigen::Vector3d{0.0, 0.0, config.object_radius_m + config.fingertip_radius_m};
  world.set_object_state(s);
  for (int k{0}; k < 1000; ++k) {
    world.set_fingertip_target(0, at(Eigen::Vector3d::Zero()));
    ASSERT_EQ(world.step(kDt), StepStatus::ok);
  }
  const double weight{config.object_mass_kg * config.gravity_m_per_s2};
  const ContactSample& c{world.contact(0)};
  ASSERT_TRUE(c.active);
  EXPECT_NEAR(c.force_on_object_w_n.z(), weight, 1e-6 * weight);
  EXPECT_NEAR(c.force_on_object_w_n.head<2>().norm(), 0.0, 1e-9);
  EXPECT_NEAR(c.normal_w.z(), 1.0, 1e-12);
  EXPECT_NEAR(c.depth_m, weight / config.surface.stiffness_n_per_m, 1e-3 * weight / config.surface.stiffness_n_per_m);
}

TEST(ContactWorld, ObjectReleasedTouchingAFingertip_SettlesAsTheStatedSpringDamper) {
  // Released at zero depth, the object sinks into the contact as the mass-spring-damper
  // m x'' + c x' + k x = m g: x(t) = (m g / k) (1 - e^(-zeta wn t) (cos wd t + zeta / sqrt(1 - zeta^2) sin wd t)).
  // ODE's ERP/CFM reproduce it to the accuracy of implicit Euler; 10 sub-steps (h = 0.1 ms,
  // wn h = 0.022) bring that within 2 % of the static depth.
  ContactWorldConfig config{};
  config.substeps = 10;
  ContactWorld world{config};
  world.set_fingertip_enabled(1, false);
  world.set_fingertip_enabled(2, false);
  world.set_fingertip_pose(0, at(Eigen::Vector3d::Zero()));
  RigidBodyState s{};
  const double touching{config.object_radius_m + config.fingertip_radius_m};
  s.position_m = Eigen::Vector3d{0.0, 0.0, touching};
  world.set_object_state(s);
  const double m{config.object_mass_kg};
  const double k{config.surface.stiffness_n_per_m};
  const double c{config.surface.damping_n_s_per_m};
  const double wn{std::sqrt(k / m)};
  const double zeta{c / (2.0 * std::sqrt(k * m))};
  const double wd{wn * std::sqrt(1.0 - zeta * zeta)};
  const double x_static{m * config.gravity_m_per_s2 / k};
  double worst{0.0};
  for (int j{1}; j <= 60; ++j) {
    world.set_fingertip_target(0, at(Eigen::Vector3d::Zero()));
    ASSERT_EQ(world.step(kDt), StepStatus::ok);
    const double t{j * kDt};
    const double expected{x_static * (1.0 - std::exp(-zeta * wn * t) *
                                                (std::cos(wd * t) + zeta / std::sqrt(1.0 - zeta * zeta) * std::sin(wd * t)))};
    worst = std::max(worst, std::abs((touching - world.object_state().position_m.z()) - expected));
  }
  EXPECT_LT(worst, 0.02 * x_static);
}

// Two fingertips squeeze the object horizontally with normal force N = k depth each; gravity is
// held by friction if 2 mu N > m g, else the object slides down.
double drop_after_half_second(double friction_margin) {
  ContactWorldConfig config{};
  ContactWorld world{config};
  world.set_fingertip_enabled(2, false);
  const double weight{config.object_mass_kg * config.gravity_m_per_s2};
  const double normal_force{friction_margin * weight / (2.0 * config.surface.friction_coefficient)};
  const double depth{normal_force / config.surface.stiffness_n_per_m};
  const double offset{config.object_radius_m + config.fingertip_radius_m - depth};
  const kinematics::Se3 left{at(Eigen::Vector3d{-offset, 0.0, 0.0})};
  const kinematics::Se3 right{at(Eigen::Vector3d{offset, 0.0, 0.0})};
  world.set_fingertip_pose(0, left);
  world.set_fingertip_pose(1, right);
  world.set_object_state(RigidBodyState{});
  for (int k{0}; k < 500; ++k) {
    world.set_fingertip_target(0, left);
    world.set_fingertip_target(1, right);
    world.step(kDt);
  }
  return -world.object_state().position_m.z();
}

TEST(ContactWorld, SqueezeWithFrictionMargin_HoldsJustAboveTheConeAndSlidesJustBelow) {
  // The aligned pyramid's bound is mu f_n along the slip: 5 % either side decides.
  EXPECT_LT(drop_after_half_second(1.05), 1e-6);  // [m]: held
  EXPECT_GT(drop_after_half_second(0.95), 0.05);  // [m]: slides (to the fingertips' edge and off)
}

// Torsional friction against its bound worked by hand. Two fingertips squeeze the object along x
// (no gravity) with normal force N each and spin about x at omega; the contact points lie on the
// axis, so nothing slides and only the spinning rows act. While the object turns slower than the
// tips, each contact's moment is at its bound mu_t N, so the object's spin accelerates at
// alpha = 2 mu_t N / I with I = 2/5 m R^2 (a solid sphere); once it has caught up it turns with
// them. Without torsional friction (a point contact) it does not turn at all.
double spin_after(double torsion_friction_m, double t_end_s, double omega_tips) {
  ContactWorldConfig config{};
  config.gravity_m_per_s2 = 0.0;
  config.surface.torsion_friction_m = torsion_friction_m;
  ContactWorld world{config};
  world.set_fingertip_enabled(2, false);
  constexpr double kNormalForce{10.0};  // [N]
  const double depth{kNormalForce / config.surface.stiffness_n_per_m};
  const double offset{config.object_radius_m + config.fingertip_radius_m - depth};
  world.set_fingertip_pose(0, at(Eigen::Vector3d{-offset, 0.0, 0.0}));
  world.set_fingertip_pose(1, at(Eigen::Vector3d{offset, 0.0, 0.0}));
  world.set_object_state(RigidBodyState{});
  const int steps{static_cast<int>(std::lround(t_end_s / kDt))};
  for (int k{1}; k <= steps; ++k) {
    const kinematics::Mat3 turn{kinematics::exp_so3(Eigen::Vector3d{omega_tips * k * kDt, 0.0, 0.0})};
    world.set_fingertip_target(0, {turn, Eigen::Vector3d{-offset, 0.0, 0.0}});
    world.set_fingertip_target(1, {turn, Eigen::Vector3d{offset, 0.0, 0.0}});
    EXPECT_EQ(world.step(kDt), StepStatus::ok);
  }
  return world.object_state().angular_velocity_rad_per_s.x();
}

TEST(ContactWorld, TorsionalFriction_SpinsTheObjectAtItsBoundUntilItTurnsWithTheTips) {
  const ContactWorldConfig config{};
  const double inertia{0.4 * config.object_mass_kg * config.object_radius_m * config.object_radius_m};
  constexpr double kMuT{0.005};  // [m]
  const double alpha{2.0 * kMuT * 10.0 / inertia};  // [rad/s^2]: 11.2 for the 0.6 kg, 122 mm ball
  // Slipping for 0.2 s (omega 20 rad/s is not reached): the spin is alpha t, to 2 %.
  EXPECT_NEAR(spin_after(kMuT, 0.2, 20.0), alpha * 0.2, 0.02 * alpha * 0.2);
  // Twice the coefficient, twice the spin: the bound is linear in mu_t.
  EXPECT_NEAR(spin_after(2.0 * kMuT, 0.2, 20.0), 2.0 * alpha * 0.2, 0.04 * alpha * 0.2);
  // Caught up (1 rad/s is reached after 1 / alpha = 0.09 s): it turns with the tips.
  EXPECT_NEAR(spin_after(kMuT, 0.5, 1.0), 1.0, 0.02);
  // A point contact holds no moment about its normal.
  EXPECT_NEAR(spin_after(0.0, 0.2, 20.0), 0.0, 1e-6);
}

TEST(ContactWorld, SameInputs_SameTrajectoryBitForBit) {
  auto run = [](RigidBodyState& out) {
    ContactWorldConfig config{};
    ContactWorld world{config};
    world.set_fingertip_enabled(2, false);
    RigidBodyState s{};
    s.position_m = Eigen::Vector3d{0.001, -0.002, 0.0};
    s.angular_velocity_rad_per_s = Eigen::Vector3d{0.3, -0.2, 0.5};
    world.set_object_state(s);
    for (int k{0}; k < 400; ++k) {
      const double t{k * kDt};
      const double squeeze{0.141 - 0.002 * std::sin(20.0 * t)};
      world.set_fingertip_target(0, {kinematics::exp_so3(Eigen::Vector3d{0, 0, 0.3 * t}), Eigen::Vector3d{-squeeze, 0, 0.01 * t}});
      world.set_fingertip_target(1, at(Eigen::Vector3d{squeeze, 0.0, 0.0}));
      world.step(kDt);
    }
    out = world.object_state();
  };
  RigidBodyState a{};
  RigidBodyState b{};
  run(a);
  run(b);
  EXPECT_EQ(std::memcmp(a.position_m.data(), b.position_m.data(), sizeof(double) * 3), 0);
  EXPECT_EQ(std::memcmp(a.orientation.coeffs().data(), b.orientation.coeffs().data(), sizeof(double) * 4), 0);
  EXPECT_EQ(std::memcmp(a.linear_velocity_m_per_s.data(), b.linear_velocity_m_per_s.data(), sizeof(double) * 3), 0);
  // And the run did something: the object moved.
  EXPECT_GT(a.position_m.norm(), 1e-4);
}

TEST(ContactWorld, BadConfiguration_Throws) {
  ContactWorldConfig bad{};
  bad.substeps = 0;
  EXPECT_THROW(ContactWorld{bad}, std::invalid_argument);
  ContactWorldConfig negative_torsion{};
  negative_torsion.surface.torsion_friction_m = -0.001;
  EXPECT_THROW(ContactWorld{negative_torsion}, std::invalid_argument);
}

}  // namespace
}  // namespace handrig::contact_world
