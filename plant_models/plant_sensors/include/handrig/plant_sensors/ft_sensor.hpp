#pragma once
// A six-axis force/torque sensor between a finger's last link and its fingertip.
//
// Reading = quantize( saturate( true wrench + bias + noise ) ), per channel, in the sensor frame:
// the wrench the fingertip (i.e. the environment through it) exerts on the sensor, force first,
// torque about the sensor frame's origin. Noise is white Gaussian from a seeded generator, so that
// a run replays bit for bit. Typical of the small strain-gauge sensors of the period (ATI
// Mini40-like ranges); all figures are configuration.

#include "handrig/kinematics/se3.hpp"

#include <cstdint>
#include <random>

namespace handrig::plant_sensors {

struct FtSensorConfig {
  double force_noise_stddev_n{0.02};        ///< per force channel
  double torque_noise_stddev_n_m{0.0005};   ///< per torque channel
  kinematics::Vec6 bias{kinematics::Vec6::Zero()};        ///< (f [N], tau [N m]) added, in the sensor frame
  double force_resolution_n{0.01};          ///< LSB of a force channel (0: no quantization)
  double torque_resolution_n_m{0.0002};     ///< LSB of a torque channel (0: no quantization)
  double force_range_n{80.0};               ///< |f_i| saturates here
  double torque_range_n_m{2.0};             ///< |tau_i| saturates here
  std::uint64_t seed{1};
};

struct FtSample {
  kinematics::Vec6 wrench{kinematics::Vec6::Zero()};  ///< (f [N], tau [N m]) in the sensor frame
  std::uint8_t saturated_mask{0};       ///< bit i set: channel i hit its range
};

/// The wrench (f, tau) in the sensor frame [N, N m] of a force `force_on_tip_w_n` (in W) applied to
/// the fingertip at `point_w_m` (in W), for a sensor whose frame has pose `sensor_pose_w` in W:
/// f_s = R^T f, tau_s = R^T ((p - o) x f).
kinematics::Vec6 point_force_wrench_in_sensor_frame(const kinematics::Se3& sensor_pose_w,
                                             const kinematics::Vec3& point_w_m,
                                             const kinematics::Vec3& force_on_tip_w_n);

class FtSensor {
 public:
  /// Throws std::invalid_argument on negative noise, resolution or a non-positive range.
  explicit FtSensor(const FtSensorConfig& config);
  /// One reading of the true wrench (in the sensor frame). Does not allocate.
  FtSample sample(const kinematics::Vec6& true_wrench) noexcept;
  /// Restarts the noise sequence (a reset run then replays bit for bit).
  void reseed(std::uint64_t seed) noexcept {
    rng_.seed(seed);
    unit_normal_.reset();
  }
  [[nodiscard]] const FtSensorConfig& config() const noexcept { return config_; }

 private:
  FtSensorConfig config_{};
  std::mt19937_64 rng_{};
  std::normal_distribution<double> unit_normal_{0.0, 1.0};
};

}  // namespace handrig::plant_sensors
