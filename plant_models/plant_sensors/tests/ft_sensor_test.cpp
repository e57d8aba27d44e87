#include "handrig/plant_sensors/ft_sensor.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace handrig::plant_sensors {
namespace {

TEST(FtSensorWrench, ForceAtOffsetPoint_GivesHandComputedTorqueInRotatedFrame) {
  // Sensor frame rotated a quarter turn about z and 0.1 m below the contact point along W's z.
  // Force 2 N along W's x at (0, 0, 0.1) + an offset of 0.05 m along W's y:
  //   torque in W about the sensor origin: (0, 0.05, 0.1) x (2, 0, 0) = (0, 0.2, -0.1).
  // In the sensor frame (R = Rz(90 deg), R^T maps W's x to -y_s, W's y to x_s):
  //   f_s = (0, -2, 0),  tau_s = (0.2, 0, -0.1).
  const kinematics::Se3 sensor{kinematics::exp_so3(kinematics::Vec3{0, 0, M_PI / 2}), kinematics::Vec3{0, 0, 0}};
  const kinematics::Vec6 w{point_force_wrench_in_sensor_frame(sensor, kinematics::Vec3{0, 0.05, 0.1}, kinematics::Vec3{2, 0, 0})};
  kinematics::Vec6 expected;
  expected << 0, -2, 0, 0.2, 0, -0.1;
  EXPECT_LT((w - expected).norm(), 1e-14);
}

TEST(FtSensor, ConstantWrench_MeanIsTruthPlusBiasAndSpreadIsTheNoise) {
  FtSensorConfig config{};
  config.bias << 0.1, -0.05, 0.2, 0.001, 0.0, -0.002;
  FtSensor sensor{config};
  kinematics::Vec6 truth;
  truth << 1.0, -2.0, 5.0, 0.05, -0.02, 0.01;
  constexpr int kSamples{4000};
  kinematics::Vec6 sum{kinematics::Vec6::Zero()};
  kinematics::Vec6 sum_sq{kinematics::Vec6::Zero()};
  for (int k{0}; k < kSamples; ++k) {
    const FtSample s{sensor.sample(truth)};
    EXPECT_EQ(s.saturated_mask, 0);
    sum += s.wrench;
    sum_sq += s.wrench.cwiseProduct(s.wrench);
  }
  const kinematics::Vec6 mean{sum / kSamples};
  for (int i{0}; i < 6; ++i) {
    const double sigma{i < 3 ? config.force_noise_stddev_n : config.torque_noise_stddev_n_m};
    const double lsb{i < 3 ? config.force_resolution_n : config.torque_resolution_n_m};
    const double stddev{std::sqrt(sum_sq(i) / kSamples - mean(i) * mean(i))};
    // The mean within 4 standard errors (+ half an LSB of rounding bias); the spread within 10 %
    // of sqrt(sigma^2 + lsb^2 / 12) (noise plus quantization).
    EXPECT_NEAR(mean(i), truth(i) + config.bias(i), 4.0 * sigma / std::sqrt(kSamples) + 0.5 * lsb) << i;
    EXPECT_NEAR(stddev, std::sqrt(sigma * sigma + lsb * lsb / 12.0), 0.1 * sigma) << i;
  }
}

TEST(FtSensor, Reading_IsAMultipleOfTheResolution) {
  FtSensor sensor{FtSensorConfig{}};
  const FtSample s{sensor.sample(kinematics::Vec6::Constant(0.123456))};
  EXPECT_NEAR(std::remainder(s.wrench(0), 0.01), 0.0, 1e-12);
  EXPECT_NEAR(std::remainder(s.wrench(4), 0.0002), 0.0, 1e-12);
}

TEST(FtSensor, BeyondRange_SaturatesAndFlagsTheChannel) {
  FtSensor sensor{FtSensorConfig{}};
  kinematics::Vec6 truth{kinematics::Vec6::Zero()};
  truth(2) = -500.0;
  truth(3) = 10.0;
  const FtSample s{sensor.sample(truth)};
  EXPECT_DOUBLE_EQ(s.wrench(2), -80.0);
  EXPECT_DOUBLE_EQ(s.wrench(3), 2.0);
  EXPECT_EQ(s.saturated_mask, (1U << 2) | (1U << 3));
}

TEST(FtSensor, SameSeed_SameReadings) {
  FtSensor a{FtSensorConfig{}};
  FtSensor b{FtSensorConfig{}};
  for (int k{0}; k < 100; ++k) {
    const kinematics::Vec6 w{kinematics::Vec6::Constant(0.01 * k)};
    EXPECT_EQ(a.sample(w).wrench, b.sample(w).wrench);
  }
}

}  // namespace
}  // namespace handrig::plant_sensors
