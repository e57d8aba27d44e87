#pragma once
// The layout of the 16x16 tactile array on a hemispherical fingertip: where each taxel sits and
// how an image is indexed. The sensor's physics (its footprint model, calibration, faults) is not
// here: it belongs to the plant's sensor model (plant_models/plant_sensors). The controller's tactile
// estimator and the plant's tactile model both read this one description, so that neither has to
// know the other.
//
// Fingertip frame T (= the hand description's tool frame): origin at the hemisphere's centre, +z
// through its pole (the approach direction). Taxel layout: a square 16x16 grid in T's x-y plane,
// side 2 a with a = r_f / sqrt(2) (so that the grid's corners reach the hemisphere's rim),
// projected along z onto the dome: taxel (row, col) sits at x = (col - 7.5) s, y = (row - 7.5) s,
// z = sqrt(r_f^2 - x^2 - y^2), pitch s = 2a/16. Its skin area is s^2 r_f / z (the projected square
// divided by the cosine of its slope). Images are row-major: index = row * 16 + col, row along
// y_T, col along x_T.

#include "handrig/kinematics/se3.hpp"

#include <array>
#include <cstddef>
#include <cstdint>

namespace handrig::hand_description {

inline constexpr std::size_t kTactileRows{16};
inline constexpr std::size_t kTactileCols{16};
inline constexpr std::size_t kTaxels{kTactileRows * kTactileCols};
/// Row-major taxel codes: index = row * kTactileCols + col; row runs along T's y, col along T's x.
using TactileImage = std::array<std::uint16_t, kTaxels>;

/// The fingertip's radius r_f [m] (the hemispherical tactile pad of the hand).
inline constexpr double kFingertipRadiusM{0.02};

struct TactileLayout {
  double fingertip_radius_m{kFingertipRadiusM};
  double pitch_m{0.0};  ///< s = 2 r_f / (sqrt(2) 16), the grid pitch in T's x-y plane
  std::array<kinematics::Vec3, kTaxels> positions_t_m{};  ///< taxel centres on the dome, in T [m]
  std::array<double, kTaxels> areas_m2{};          ///< skin area each taxel represents [m^2]
};

/// The layout for a fingertip of radius `fingertip_radius_m` [m]; throws std::invalid_argument
/// if the radius is not > 0.
TactileLayout make_tactile_layout(double fingertip_radius_m = kFingertipRadiusM);

}  // namespace handrig::hand_description
