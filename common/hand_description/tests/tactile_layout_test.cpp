#include "handrig/hand_description/tactile_layout.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace handrig::hand_description {
namespace {

TEST(TactileLayout, DefaultRadius_PitchAndCornerTaxelFromTheGridFormula) {
  const TactileLayout layout{make_tactile_layout()};
  // s = 2 (0.02 / sqrt 2) / 16 = 1.7678 mm.
  EXPECT_NEAR(layout.pitch_m, 0.04 / std::sqrt(2.0) / 16.0, 1e-15);
  // Taxel (0, 0): x = y = -7.5 s, on the dome.
  const double s{layout.pitch_m};
  const kinematics::Vec3& p{layout.positions_t_m[0]};
  EXPECT_NEAR(p.x(), -7.5 * s, 1e-15);
  EXPECT_NEAR(p.y(), -7.5 * s, 1e-15);
  EXPECT_NEAR(p.norm(), 0.02, 1e-15);
  // Taxel (row 3, col 12): x along col, y along row.
  const kinematics::Vec3& q{layout.positions_t_m[3 * 16 + 12]};
  EXPECT_NEAR(q.x(), 4.5 * s, 1e-15);
  EXPECT_NEAR(q.y(), -4.5 * s, 1e-15);
  // Area: s^2 r / z.
  EXPECT_NEAR(layout.areas_m2[0], s * s * 0.02 / p.z(), 1e-18);
}

TEST(TactileLayout, NonPositiveRadius_Throws) {
  EXPECT_THROW(make_tactile_layout(0.0), std::invalid_argument);
}

}  // namespace
}  // namespace handrig::hand_description
