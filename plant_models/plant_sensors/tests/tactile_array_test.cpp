#include "handrig/plant_sensors/tactile_array.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace handrig::plant_sensors {
namespace {

struct Moments {
  double force_n{0.0};
  kinematics::Vec3 centroid_m{kinematics::Vec3::Zero()};
  std::uint16_t peak{0};
};

// The force the image stands for (sum of pressure x area) and its pressure-weighted centroid.
Moments moments(const TactileArray& array, const TactileImage& image) {
  Moments m{};
  for (std::size_t k{0}; k < kTaxels; ++k) {
    const double f{image[k] * array.pascal_per_count() * array.taxel_area_m2(k)};
    m.force_n += f;
    m.centroid_m += f * array.taxel_position_m(k);
    m.peak = std::max(m.peak, image[k]);
  }
  if (m.force_n > 0.0) m.centroid_m /= m.force_n;
  return m;
}

TEST(TactileArray, PolarContact_ImageIntegratesToTheForceAndPeaksAtHertzP0) {
  const TactileConfig config{};
  const TactileArray array{config};
  const double force{5.0};
  TactileImage image{};
  array.sample(kinematics::Vec3{0, 0, config.fingertip_radius_m}, force, image);
  const Moments m{moments(array, image)};
  EXPECT_NEAR(m.force_n, force, 0.05 * force);
  // The pole lies between the four central taxels: centroid on the axis.
  EXPECT_NEAR(m.centroid_m.head<2>().norm(), 0.0, 1e-5);
  // Hertz: a = (3 F R* / 4 E*)^(1/3), p0 = 3 F / (2 pi a^2); the central taxels sit 1.25 mm off
  // the pole, where p = p0 sqrt(1 - d^2/a^2).
  const double r_star{1.0 / (1.0 / 0.02 + 1.0 / 0.122)};
  const double a{std::cbrt(3.0 * force * r_star / (4.0 * 1e6))};
  EXPECT_NEAR(array.contact_radius_m(force), a, 1e-15);
  const double p0{3.0 * force / (2.0 * M_PI * a * a)};
  const double d{0.02 * std::acos(array.taxel_position_m(7 * 16 + 7).z() / 0.02)};
  EXPECT_NEAR(m.peak * array.pascal_per_count(), p0 * std::sqrt(1.0 - d * d / (a * a)), array.pascal_per_count());
}

TEST(TactileArray, OffAxisContact_CentroidFollowsTheContactPoint) {
  const TactileArray array{TactileConfig{}};
  const kinematics::Vec3 point{0.004, -0.003, std::sqrt(0.02 * 0.02 - 0.004 * 0.004 - 0.003 * 0.003)};
  TactileImage image{};
  array.sample(point, 3.0, image);
  const Moments m{moments(array, image)};
  EXPECT_NEAR(m.centroid_m.x(), 0.004, 3e-4);  // [m], within a sixth of the 1.77 mm pitch
  EXPECT_NEAR(m.centroid_m.y(), -0.003, 3e-4);
}

TEST(TactileArray, NoForce_AllZero) {
  const TactileArray array{TactileConfig{}};
  TactileImage image{};
  image.fill(7);
  array.sample(kinematics::Vec3{0, 0, 0.02}, 0.0, image);
  for (std::uint16_t v : image) EXPECT_EQ(v, 0);
}

TEST(TactileArray, HugeForce_SaturatesAtFullScaleEightBit) {
  TactileConfig config{};
  config.bits = 8;
  const TactileArray array{config};
  TactileImage image{};
  array.sample(kinematics::Vec3{0, 0, 0.02}, 500.0, image);
  EXPECT_EQ(array.max_code(), 255);
  EXPECT_EQ(image[7 * 16 + 7], 255);
}

TEST(TactileArray, DeadAndStuckTaxels_OverrideTheFootprint) {
  TactileConfig config{};
  config.dead_taxels = {7 * 16 + 7};
  config.stuck_taxels = {{0, 1234}};
  const TactileArray array{config};
  TactileImage image{};
  array.sample(kinematics::Vec3{0, 0, 0.02}, 5.0, image);
  EXPECT_EQ(image[7 * 16 + 7], 0);
  EXPECT_GT(image[7 * 16 + 8], 0);
  EXPECT_EQ(image[0], 1234);
  config.bits = 10;
  EXPECT_THROW(TactileArray{config}, std::invalid_argument);
}

}  // namespace
}  // namespace handrig::plant_sensors
