#pragma once
// The 16x16 tactile array on a hemispherical fingertip.
//
// Fingertip frame F (the hand description's fingertip frame T): origin at the hemisphere's
// centre, +z through its pole. The taxel layout (a 16x16 grid projected onto the dome, its
// indexing and each taxel's skin area) is the hand's description, handrig/hand_description/tactile_layout.hpp,
// shared with the controller's tactile estimator; this model adds the sensor's physics.
//
// Footprint: Hertz's pressure between the fingertip (radius r_f) and the object (radius R):
//   R* = (1/r_f + 1/R)^-1,  a_c = (3 F R* / (4 E*))^(1/3),  p(d) = p0 sqrt(1 - d^2/a_c^2),
//   p0 = 3 F / (2 pi a_c^2),
// with d the arc length on the dome between the taxel and the contact point, E* the effective
// modulus of the skin (the object is taken as rigid). Each taxel reads p at its centre, saturated
// at the full scale and quantized to `bits` (8 or 12). Dead taxels read 0; stuck ones a fixed code.
// The footprint is a sensor model: the simulated contact itself is ODE's linear point spring.

#include "handrig/hand_description/tactile_layout.hpp"
#include "handrig/kinematics/se3.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace handrig::plant_sensors {

// The layout's names, as the plant has always spelt them (see tactile_layout.hpp).
using hand_description::kTactileCols;
using hand_description::kTactileRows;
using hand_description::kTaxels;
/// Row-major codes: index = row * kTactileCols + col; row runs along F's y, col along F's x.
using hand_description::TactileImage;

struct TactileConfig {
  double fingertip_radius_m{0.02};
  double object_radius_m{0.122};       ///< for R*; <= 0 means a flat object
  double effective_modulus_pa{1.0e6};  ///< E* of the elastomer skin
  double full_scale_pressure_pa{4.0e5};
  int bits{12};  ///< 8 or 12
  std::vector<std::size_t> dead_taxels{};                              ///< read 0
  std::vector<std::pair<std::size_t, std::uint16_t>> stuck_taxels{};  ///< read this code
};

class TactileArray {
 public:
  /// Throws std::invalid_argument on a bad configuration (bits not 8/12, taxel index >= 256 ...).
  explicit TactileArray(const TactileConfig& config);

  /// Fills `image` for a normal force [N] (<= 0: no contact) at `contact_point_f_m`, the contact
  /// point in F [m] (projected onto the dome). Does not allocate.
  void sample(const kinematics::Vec3& contact_point_f_m, double normal_force_n, TactileImage& image) const noexcept;

  /// Taxel centre on the dome, in F [m].
  [[nodiscard]] const kinematics::Vec3& taxel_position_m(std::size_t index) const { return positions_.at(index); }
  /// Skin area represented by a taxel [m^2].
  [[nodiscard]] double taxel_area_m2(std::size_t index) const { return areas_.at(index); }
  /// Pressure of one code step [Pa].
  [[nodiscard]] double pascal_per_count() const noexcept { return pascal_per_count_; }
  [[nodiscard]] std::uint16_t max_code() const noexcept { return max_code_; }
  /// Hertz contact radius [m] for a normal force [N].
  [[nodiscard]] double contact_radius_m(double normal_force_n) const noexcept;

 private:
  TactileConfig config_{};
  double effective_radius_m_{0.0};
  double pascal_per_count_{0.0};
  std::uint16_t max_code_{0};
  std::array<kinematics::Vec3, kTaxels> positions_{};
  std::array<double, kTaxels> areas_{};
  std::array<bool, kTaxels> dead_{};
  std::array<bool, kTaxels> stuck_{};
  std::array<std::uint16_t, kTaxels> stuck_code_{};
};

}  // namespace handrig::plant_sensors
