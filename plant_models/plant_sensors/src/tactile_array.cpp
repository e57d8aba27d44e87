#include "handrig/plant_sensors/tactile_array.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace handrig::plant_sensors {

TactileArray::TactileArray(const TactileConfig& config) : config_{config} {
  if (!(config.fingertip_radius_m > 0.0) || !(config.effective_modulus_pa > 0.0) ||
      !(config.full_scale_pressure_pa > 0.0))
    throw std::invalid_argument{"TactileConfig: radius, modulus and full scale must be > 0"};
  if (config.bits != 8 && config.bits != 12) throw std::invalid_argument{"TactileConfig: bits must be 8 or 12"};
  const double r{config.fingertip_radius_m};
  effective_radius_m_ = config.object_radius_m > 0.0 ? 1.0 / (1.0 / r + 1.0 / config.object_radius_m) : r;
  max_code_ = static_cast<std::uint16_t>((1U << static_cast<unsigned>(config.bits)) - 1U);
  pascal_per_count_ = config.full_scale_pressure_pa / max_code_;
  const hand_description::TactileLayout layout{hand_description::make_tactile_layout(r)};
  positions_ = layout.positions_t_m;
  areas_ = layout.areas_m2;
  for (std::size_t k : config.dead_taxels) {
    if (k >= kTaxels) throw std::invalid_argument{"TactileConfig: dead taxel index >= 256"};
    dead_[k] = true;
  }
  for (const auto& [k, code] : config.stuck_taxels) {
    if (k >= kTaxels || code > max_code_) throw std::invalid_argument{"TactileConfig: bad stuck taxel"};
    stuck_[k] = true;
    stuck_code_[k] = code;
  }
}

double TactileArray::contact_radius_m(double normal_force_n) const noexcept {
  if (!(normal_force_n > 0.0)) return 0.0;
  return std::cbrt(3.0 * normal_force_n * effective_radius_m_ / (4.0 * config_.effective_modulus_pa));
}

void TactileArray::sample(const kinematics::Vec3& contact_point_f_m, double normal_force_n,
                          TactileImage& image) const noexcept {
  const double r{config_.fingertip_radius_m};
  const double a{contact_radius_m(normal_force_n)};
  const double p0{a > 0.0 ? 3.0 * normal_force_n / (2.0 * M_PI * a * a) : 0.0};
  const double n_c{contact_point_f_m.norm()};
  const kinematics::Vec3 c_dir{n_c > 0.0 ? kinematics::Vec3{contact_point_f_m / n_c} : kinematics::Vec3::UnitZ()};
  // Taxels further than the footprint's arc (angle a / r) read 0: test the cheap dot product
  // before the arc length's acos.
  const double cos_footprint{a > 0.0 && a < M_PI * r ? std::cos(a / r) : -1.0};
  for (std::size_t k{0}; k < kTaxels; ++k) {
    double p{0.0};
    const double cos_angle{std::clamp(positions_[k].dot(c_dir) / r, -1.0, 1.0)};
    if (a > 0.0 && cos_angle > cos_footprint) {
      const double d{r * std::acos(cos_angle)};  // arc length on the dome [m]
      if (d < a) p = p0 * std::sqrt(1.0 - (d * d) / (a * a));
    }
    const double counts{std::min(std::round(p / pascal_per_count_), static_cast<double>(max_code_))};
    image[k] = static_cast<std::uint16_t>(counts);
    if (dead_[k]) image[k] = 0;
    if (stuck_[k]) image[k] = stuck_code_[k];
  }
}

}  // namespace handrig::plant_sensors
