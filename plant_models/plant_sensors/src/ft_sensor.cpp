#include "handrig/plant_sensors/ft_sensor.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace handrig::plant_sensors {

kinematics::Vec6 point_force_wrench_in_sensor_frame(const kinematics::Se3& sensor_pose_w,
                                             const kinematics::Vec3& point_w_m,
                                             const kinematics::Vec3& force_on_tip_w_n) {
  const kinematics::Mat3 rt{sensor_pose_w.rotation.transpose()};
  kinematics::Vec6 w;
  w.head<3>() = rt * force_on_tip_w_n;
  w.tail<3>() = rt * (point_w_m - sensor_pose_w.translation).cross(force_on_tip_w_n);
  return w;
}

FtSensor::FtSensor(const FtSensorConfig& config) : config_{config}, rng_{config.seed} {
  if (config.force_noise_stddev_n < 0.0 || config.torque_noise_stddev_n_m < 0.0 ||
      config.force_resolution_n < 0.0 || config.torque_resolution_n_m < 0.0)
    throw std::invalid_argument{"FtSensorConfig: noise and resolution must be >= 0"};
  if (!(config.force_range_n > 0.0) || !(config.torque_range_n_m > 0.0))
    throw std::invalid_argument{"FtSensorConfig: ranges must be > 0"};
}

FtSample FtSensor::sample(const kinematics::Vec6& true_wrench) noexcept {
  FtSample out{};
  for (int i{0}; i < 6; ++i) {
    const bool force{i < 3};
    const double sigma{force ? config_.force_noise_stddev_n : config_.torque_noise_stddev_n_m};
    const double range{force ? config_.force_range_n : config_.torque_range_n_m};
    const double lsb{force ? config_.force_resolution_n : config_.torque_resolution_n_m};
    // Draw even when sigma is 0 so that the noise sequence does not depend on the configuration.
    double v{true_wrench(i) + config_.bias(i) + sigma * unit_normal_(rng_)};
    if (std::abs(v) >= range) {
      v = std::copysign(range, v);
      out.saturated_mask = static_cast<std::uint8_t>(out.saturated_mask | (1U << i));
    }
    if (lsb > 0.0) v = lsb * std::round(v / lsb);
    out.wrench(i) = v;
  }
  return out;
}

}  // namespace handrig::plant_sensors
