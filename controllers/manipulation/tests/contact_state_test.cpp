// The tactile estimator against the plant's tactile model (plant_models/plant_sensors: Hertz footprint,
// 12-bit codes; an independent source), and the F/T conversion against the plant's wrench of a
// known point force.
#include "handrig/manipulation/contact_state.hpp"
#include "handrig/hand_description/hand_model.hpp"
#include "handrig/plant_sensors/ft_sensor.hpp"
#include "handrig/plant_sensors/tactile_array.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <iostream>

namespace handrig::manipulation {
namespace {

constexpr double kRf{hand_description::kFingertipRadiusM};

struct Stats {
  double rms_m{0.0};
  double max_m{0.0};
  double max_force_rel{0.0};
  int samples{0};
};

// Arc-length error of the estimate over a grid of contact points |u_f|, |v_f| <= limit and forces.
Stats measure(double limit_rad, const plant_sensors::TactileConfig& tc, std::initializer_list<double> forces = {1.0, 3.0, 10.0, 20.0},
              bool refine = false) {
  const plant_sensors::TactileArray array{tc};
  TactileEstimatorConfig ec{};
  ec.paraboloid_refinement = refine;
  const TactileEstimator est{hand_description::make_tactile_layout(kRf), ec};
  const SphereChart chart{SphereChart::fingertip(kRf)};
  Stats s{};
  double sum2{0.0};
  hand_description::TactileImage image{};
  for (double u{-limit_rad}; u <= limit_rad + 1e-12; u += limit_rad / 7.0) {
    for (double v{-limit_rad}; v <= limit_rad + 1e-12; v += limit_rad / 7.0) {
      for (double force : forces) {
        const Vec3 truth{chart.point(Vec2{u + 0.0123, v - 0.0071})};  // off the grid's symmetry
        array.sample(truth, force, image);
        const TactileEstimate e{est.estimate(image)};
        EXPECT_TRUE(e.in_contact);
        const double err{kRf * std::acos(std::clamp(e.point_t_m.dot(truth) / (kRf * kRf), -1.0, 1.0))};
        sum2 += err * err;
        s.max_m = std::max(s.max_m, err);
        s.max_force_rel = std::max(s.max_force_rel, std::abs(e.force_n - force) / force);
        ++s.samples;
      }
    }
  }
  s.rms_m = std::sqrt(sum2 / s.samples);
  return s;
}

TEST(TactileEstimator, InteriorContacts_WithinAThirdOfThePitchOfThePlantsFootprint) {
  // Pitch 1.77 mm; requirement: rms below 0.2 mm, worst case below 0.6 mm (a third of a pitch). Interior: |u_f|, |v_f| <= 0.45 rad (the footprint stays on the pad).
  const Stats s{measure(0.45, plant_sensors::TactileConfig{})};
  std::cout << "[tactile accuracy, interior] samples " << s.samples << " rms " << s.rms_m * 1e3 << " mm, max "
            << s.max_m * 1e3 << " mm, max force error " << s.max_force_rel * 100 << " %\n";
  for (double f : {1.0, 3.0, 10.0, 20.0}) {
    const Stats one{measure(0.45, plant_sensors::TactileConfig{}, {f})};
    std::cout << "[tactile accuracy, interior, " << f << " N] rms " << one.rms_m * 1e3 << " mm, max "
              << one.max_m * 1e3 << " mm, max force error " << one.max_force_rel * 100 << " %\n";
  }
  EXPECT_LT(s.rms_m, 0.2e-3);
  EXPECT_LT(s.max_m, 0.6e-3);
  EXPECT_LT(s.max_force_rel, 0.20);  // the 1 N footprint covers only a few taxels
}

TEST(TactileEstimator, ParaboloidRefinement_NearExactOnTheHertzFootprintFromThreeNewtons) {
  // The refinement assumes the footprint's shape (p^2 a paraboloid, Hertz), which is the plant's:
  // against it the error is that of quantization. At 1 N (< 6 taxels) the centroid stands.
  for (double f : {1.0, 3.0, 10.0, 20.0}) {
    const Stats one{measure(0.45, plant_sensors::TactileConfig{}, {f}, true)};
    std::cout << "[tactile accuracy, paraboloid fit, " << f << " N] rms " << one.rms_m * 1e3 << " mm, max "
              << one.max_m * 1e3 << " mm\n";
    if (f >= 3.0) {
      EXPECT_LT(one.max_m, 0.01e-3);
    }
  }
  const Stats edge{measure(0.62, plant_sensors::TactileConfig{}, {1.0, 3.0, 10.0, 20.0}, true)};
  std::cout << "[tactile accuracy, paraboloid fit, to 0.62 rad] rms " << edge.rms_m * 1e3 << " mm, max "
            << edge.max_m * 1e3 << " mm\n";
}

TEST(TactileEstimator, EightBitArray_StillSubMillimetre) {
  plant_sensors::TactileConfig tc{};
  tc.bits = 8;
  const Stats s{measure(0.45, tc)};
  std::cout << "[tactile accuracy, 8 bit] rms " << s.rms_m * 1e3 << " mm, max " << s.max_m * 1e3 << " mm\n";
  EXPECT_LT(s.max_m, 0.6e-3);
}

TEST(TactileEstimator, NearThePadsEdge_DegradesButStaysUnderAPitch) {
  const Stats s{measure(0.62, plant_sensors::TactileConfig{})};
  std::cout << "[tactile accuracy, to 0.62 rad] rms " << s.rms_m * 1e3 << " mm, max " << s.max_m * 1e3 << " mm\n";
  EXPECT_LT(s.max_m, 1.77e-3);
}

TEST(TactileEstimator, StuckTaxelFarAway_IgnoredByTheWindow) {
  plant_sensors::TactileConfig tc{};
  tc.stuck_taxels = {{0, 2000}};  // corner taxel, 40 deg from the pole
  const plant_sensors::TactileArray array{tc};
  const TactileEstimator est{hand_description::make_tactile_layout(kRf), TactileEstimatorConfig{}};
  hand_description::TactileImage image{};
  const Vec3 truth{SphereChart::fingertip(kRf).point(Vec2{0.1, 0.05})};
  array.sample(truth, 5.0, image);
  const TactileEstimate e{est.estimate(image)};
  ASSERT_TRUE(e.in_contact);
  EXPECT_LT((e.point_t_m - truth).norm(), 0.3e-3);
}

TEST(TactileEstimator, BlankImage_NoContact) {
  const TactileEstimator est{hand_description::make_tactile_layout(kRf), TactileEstimatorConfig{}};
  hand_description::TactileImage image{};
  image.fill(1);  // below the threshold
  EXPECT_FALSE(est.estimate(image).in_contact);
}

TEST(TactileEstimator, BadConfig_Throws) {
  TactileEstimatorConfig c{};
  c.window_rad = 0.0;
  EXPECT_THROW((TactileEstimator{hand_description::make_tactile_layout(kRf), c}), std::invalid_argument);
}

TEST(ContactForce, FromThePlantsWrenchOfAKnownForce_RecoversXInTheContactFrame) {
  const hand_description::HandModel hand{hand_description::make_hand_model(hand_description::HandGeometry{})};
  const hand_description::FingerJoints q{(hand_description::FingerJoints{} << 0.1, 0.3, -0.4, 0.2, 0.6, -0.1).finished()};
  const Se3 g_wt{hand_description::fingertip_pose_w(hand[1], q)};
  const Se3 g_ws{g_wt * hand[1].tip_to_sensor};
  const SphereChart chart{SphereChart::fingertip(kRf)};
  const Vec2 alpha_f{0.2, -0.15};
  const Se3 g_t_lf{chart.contact_frame(alpha_f)};
  // The finger pushes on the object with x = (0.4, -0.3, 6.0) N in L_f: the object pushes back.
  const Vec3 x{0.4, -0.3, 6.0};
  const Mat3 r_w_lf{g_wt.rotation * g_t_lf.rotation};
  const Vec3 point_w{g_wt.apply(g_t_lf.translation)};
  const Vec6 wrench_s{plant_sensors::point_force_wrench_in_sensor_frame(g_ws, point_w, -(r_w_lf * x))};
  const Vec4 got{contact_force_from_wrench(wrench_s, hand[1].tip_to_sensor, g_t_lf)};
  EXPECT_TRUE(got.head<3>().isApprox(x, 1e-12));
  EXPECT_NEAR(got(3), 0.0, 1e-12);
  // The line of action enters the tip at the contact point.
  Vec3 p{};
  ASSERT_TRUE(contact_point_from_wrench(wrench_s, hand[1].tip_to_sensor, kRf, 0.1, p));
  EXPECT_TRUE(p.isApprox(g_t_lf.translation, 1e-9));
}

TEST(ContactForce, SoftFingerTorsion_IsTheMomentAboutTheNormal) {
  // A pure moment 0.01 N m about z_f applied by the finger on the object: the sensor sees -0.01
  // about z_f (sensor axes parallel to T's).
  const hand_description::HandModel hand{hand_description::make_hand_model(hand_description::HandGeometry{})};
  const SphereChart chart{SphereChart::fingertip(kRf)};
  const Se3 g_t_lf{chart.contact_frame(Vec2{-0.1, 0.3})};
  Vec6 wrench_s{Vec6::Zero()};
  wrench_s.tail<3>() = -0.01 * g_t_lf.rotation.col(2);
  const Vec4 got{contact_force_from_wrench(wrench_s, hand[0].tip_to_sensor, g_t_lf)};
  EXPECT_NEAR(got(3), 0.01, 1e-15);
  EXPECT_NEAR(got.head<3>().norm(), 0.0, 1e-15);
}

}  // namespace
}  // namespace handrig::manipulation
