#include "handrig/hand_description/tactile_layout.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace handrig::hand_description {

TactileLayout make_tactile_layout(double fingertip_radius_m) {
  if (!(fingertip_radius_m > 0.0))
    throw std::invalid_argument{"make_tactile_layout: fingertip_radius_m must be > 0"};
  TactileLayout layout{};
  const double r{fingertip_radius_m};
  layout.fingertip_radius_m = r;
  const double half_side{r / std::sqrt(2.0)};
  layout.pitch_m = 2.0 * half_side / static_cast<double>(kTactileCols);
  const double pitch{layout.pitch_m};
  for (std::size_t row{0}; row < kTactileRows; ++row) {
    for (std::size_t col{0}; col < kTactileCols; ++col) {
      const double x{(static_cast<double>(col) - 7.5) * pitch};
      const double y{(static_cast<double>(row) - 7.5) * pitch};
      const double z{std::sqrt(std::max(r * r - x * x - y * y, 0.0))};
      const std::size_t k{row * kTactileCols + col};
      layout.positions_t_m[k] = kinematics::Vec3{x, y, z};
      layout.areas_m2[k] = pitch * pitch * r / z;  // z > 0: the centres lie strictly inside the rim
    }
  }
  return layout;
}

}  // namespace handrig::hand_description
