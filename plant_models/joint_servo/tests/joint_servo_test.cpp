#include "handrig/joint_servo/joint_servo.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

namespace handrig::joint_servo {
namespace {

constexpr double kSync{1e-3};  // [s]

// Set-points held over each SYNC, as the closed forms below assume; the method is the parameter.
class JointServoZoh : public ::testing::TestWithParam<ServoMethod> {
 protected:
  [[nodiscard]] ServoIntegratorConfig config() const {
    ServoIntegratorConfig c{};
    c.method = GetParam();
    c.input_hold = InputHold::zero_order;
    // Tight tolerances: the comparisons below check the model, not the integrator's error budget
    // (JointServoFoh runs with the defaults).
    c.relative_tolerance = 1e-10;
    c.absolute_tolerance_rad = 1e-13;
    return c;
  }
};

// The closed-form step response of J q'' + (b + Kd) q' + Kp q = Kp A from rest at 0 (underdamped).
double linear_step_response(const JointServoParams& p, double amplitude, double t) {
  const double wn{std::sqrt(p.kp_n_m_per_rad / p.inertia_kg_m2)};
  const double zeta{(p.viscous_damping_n_m_s_per_rad + p.kd_n_m_s_per_rad) /
                    (2.0 * std::sqrt(p.kp_n_m_per_rad * p.inertia_kg_m2))};
  const double wd{wn * std::sqrt(1.0 - zeta * zeta)};
  return amplitude * (1.0 - std::exp(-zeta * wn * t) *
                                (std::cos(wd * t) + zeta / std::sqrt(1.0 - zeta * zeta) * std::sin(wd * t)));
}

TEST_P(JointServoZoh, SmallPositionStep_NoLimitActive_FollowsClosedFormSecondOrderResponse) {
  const JointServoParams p{};
  JointServoBank bank{std::span{&p, 1}, config()};
  const double amplitude{0.005};  // [rad]: 50 N m and 0.64 rad/s at most, below both limits
  const JointCommand cmd{JointCommandMode::position, amplitude, 0.0};
  const double tau_ext{0.0};
  double worst{0.0};
  double peak{0.0};
  for (int k{1}; k <= 100; ++k) {
    ASSERT_EQ(bank.advance(kSync, std::span{&cmd, 1}, std::span{&tau_ext, 1}), ServoStatus::ok);
    const double q{bank.positions_rad()[0]};
    worst = std::max(worst, std::abs(q - linear_step_response(p, amplitude, k * kSync)));
    peak = std::max(peak, q);
  }
  EXPECT_LT(worst, 1e-8);  // [rad], 2e-6 of the step
  // zeta = 0.8: overshoot exp(-zeta pi / sqrt(1 - zeta^2)) = 1.52 %.
  EXPECT_NEAR(peak / amplitude - 1.0, std::exp(-0.8 * M_PI / 0.6), 1e-4);
  EXPECT_NEAR(bank.positions_rad()[0], amplitude, 1e-6);
}

TEST_P(JointServoZoh, LargePositionStep_VelocityLimited_CruisesAtTheLimitAndArrives) {
  const JointServoParams p{};
  JointServoBank bank{std::span{&p, 1}, config()};
  const JointCommand cmd{JointCommandMode::position, 1.0, 0.0};
  const double tau_ext{0.0};
  double fastest{0.0};
  double velocity_at_half_second{0.0};
  for (int k{1}; k <= 1000; ++k) {
    ASSERT_EQ(bank.advance(kSync, std::span{&cmd, 1}, std::span{&tau_ext, 1}), ServoStatus::ok);
    fastest = std::max(fastest, bank.velocities_rad_per_s()[0]);
    if (k == 250) velocity_at_half_second = bank.velocities_rad_per_s()[0];
  }
  // The velocity loop settles at Kd vmax / (Kd + b), just under the limit.
  const double cruise{p.kd_n_m_s_per_rad * p.velocity_limit_rad_per_s /
                      (p.kd_n_m_s_per_rad + p.viscous_damping_n_m_s_per_rad)};
  EXPECT_NEAR(velocity_at_half_second, cruise, 1e-6);
  EXPECT_LE(fastest, p.velocity_limit_rad_per_s);
  EXPECT_NEAR(bank.positions_rad()[0], 1.0, 1e-4);
}

TEST_P(JointServoZoh, TorqueLimited_AcceleratesAsFirstOrderMotorAgainstViscousDamping) {
  JointServoParams p{};
  p.torque_limit_n_m = 5.0;
  JointServoBank bank{std::span{&p, 1}, config()};
  const JointCommand cmd{JointCommandMode::position, 1.0, 0.0};
  const double tau_ext{0.0};
  // Saturated while Kd (vmax - qd) > tau_max, i.e. qd < 1.94 rad/s: beyond the 15 ms checked.
  for (int k{1}; k <= 15; ++k) {
    ASSERT_EQ(bank.advance(kSync, std::span{&cmd, 1}, std::span{&tau_ext, 1}), ServoStatus::ok);
    // J qd' = tau_max - b qd  =>  qd = (tau_max / b) (1 - exp(-b t / J)), while saturated.
    const double t{k * kSync};
    const double expected{p.torque_limit_n_m / p.viscous_damping_n_m_s_per_rad *
                          (1.0 - std::exp(-p.viscous_damping_n_m_s_per_rad * t / p.inertia_kg_m2))};
    EXPECT_NEAR(bank.velocities_rad_per_s()[0], expected, 1e-7) << "t = " << t;
    EXPECT_DOUBLE_EQ(bank.motor_torques_n_m()[0], p.torque_limit_n_m);
  }
}

TEST_P(JointServoZoh, VelocityMode_ReachesScaledReferenceWithFirstOrderLag) {
  const JointServoParams p{};
  JointServoBank bank{std::span{&p, 1}, config()};
  const JointCommand cmd{JointCommandMode::velocity, 0.0, 0.5};
  const double tau_ext{0.0};
  const double c{p.kd_n_m_s_per_rad + p.viscous_damping_n_m_s_per_rad};
  for (int k{1}; k <= 50; ++k) {
    ASSERT_EQ(bank.advance(kSync, std::span{&cmd, 1}, std::span{&tau_ext, 1}), ServoStatus::ok);
    const double t{k * kSync};
    const double expected{p.kd_n_m_s_per_rad * 0.5 / c * (1.0 - std::exp(-c * t / p.inertia_kg_m2))};
    EXPECT_NEAR(bank.velocities_rad_per_s()[0], expected, 1e-7) << "t = " << t;
  }
}

TEST_P(JointServoZoh, ConstantExternalTorque_DeflectsByTorqueOverKp) {
  const JointServoParams p{};
  JointServoBank bank{std::span{&p, 1}, config()};
  const JointCommand cmd{JointCommandMode::position, 0.0, 0.0};
  const double tau_ext{4.0};
  for (int k{0}; k < 300; ++k)
    ASSERT_EQ(bank.advance(kSync, std::span{&cmd, 1}, std::span{&tau_ext, 1}), ServoStatus::ok);
  EXPECT_NEAR(bank.positions_rad()[0], tau_ext / p.kp_n_m_per_rad, 1e-8);
}

TEST_P(JointServoZoh, ReferenceBeyondLimit_StopsAtTheLimit) {
  JointServoParams p{};
  p.upper_limit_rad = 0.2;
  JointServoBank bank{std::span{&p, 1}, config()};
  const JointCommand cmd{JointCommandMode::position, 2.0, 0.0};
  const double tau_ext{0.0};
  for (int k{0}; k < 1000; ++k)
    ASSERT_EQ(bank.advance(kSync, std::span{&cmd, 1}, std::span{&tau_ext, 1}), ServoStatus::ok);
  EXPECT_NEAR(bank.positions_rad()[0], 0.2, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Methods, JointServoZoh,
                         ::testing::Values(ServoMethod::adams_fixed_point, ServoMethod::bdf_newton_dense),
                         [](const auto& param_info) {
                           return param_info.param == ServoMethod::adams_fixed_point ? "Adams" : "Bdf";
                         });

// The linear servo J q'' + (b + Kd) q' + Kp q = Kp r(t) under the first-order hold's ramp
// r(t) = A min(t / T, 1) (qd_ref = 0), integrated independently by classical RK4 with a 1 us step.
double rk4_linear_ramp_response(const JointServoParams& p, double amplitude, double ramp_s, double t_end) {
  const double c{p.viscous_damping_n_m_s_per_rad + p.kd_n_m_s_per_rad};
  auto f = [&](double t, double q, double qd, double& dq, double& dqd) {
    const double r{amplitude * std::min(t / ramp_s, 1.0)};
    dq = qd;
    dqd = (p.kp_n_m_per_rad * (r - q) - c * qd) / p.inertia_kg_m2;
  };
  constexpr double h{1e-6};
  double q{0.0};
  double qd{0.0};
  const int n{static_cast<int>(std::lround(t_end / h))};
  for (int k{0}; k < n; ++k) {
    const double t{k * h};
    double a1{};
    double b1{};
    double a2{};
    double b2{};
    double a3{};
    double b3{};
    double a4{};
    double b4{};
    f(t, q, qd, a1, b1);
    f(t + h / 2, q + h / 2 * a1, qd + h / 2 * b1, a2, b2);
    f(t + h / 2, q + h / 2 * a2, qd + h / 2 * b2, a3, b3);
    f(t + h, q + h * a3, qd + h * b3, a4, b4);
    q += h / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
    qd += h / 6 * (b1 + 2 * b2 + 2 * b3 + b4);
  }
  return q;
}

TEST(JointServoFoh, StepCommand_IsRampedOverOneSyncAndFollowsTheLinearModel) {
  // With the default first-order hold, a position step sent at t = 0 becomes a ramp reaching the
  // set-point at t = 1 ms.
  const JointServoParams p{};
  JointServoBank bank{std::span{&p, 1}, ServoIntegratorConfig{}};
  const JointCommand cmd{JointCommandMode::position, 0.005, 0.0};
  const double tau{0.0};
  for (int k{1}; k <= 20; ++k) {
    ASSERT_EQ(bank.advance(kSync, std::span{&cmd, 1}, std::span{&tau, 1}), ServoStatus::ok);
    if (k % 5 == 0) {
      // The law does not differentiate the reference: its slope enters only through qd_ref (0).
      const double expected{rk4_linear_ramp_response(p, 0.005, kSync, k * kSync)};
      EXPECT_NEAR(bank.positions_rad()[0], expected, 2e-8) << "t = " << k * kSync;
    }
  }
}

TEST(JointServo, BadArguments_AreRejected) {
  JointServoParams bad{};
  bad.kd_n_m_s_per_rad = 0.0;
  EXPECT_THROW((JointServoBank{std::span{&bad, 1}, ServoIntegratorConfig{}}), std::invalid_argument);
  const std::array<JointServoParams, 2> two{};
  JointServoBank bank{two, ServoIntegratorConfig{}};
  const JointCommand cmd{};
  const double tau{0.0};
  EXPECT_EQ(bank.advance(kSync, std::span{&cmd, 1}, std::span{&tau, 1}), ServoStatus::invalid_argument);
}

}  // namespace
}  // namespace handrig::joint_servo
