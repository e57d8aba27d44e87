#pragma once
// A grasp for the tests and the bench, built with the test's own formulas: the sphere (R = 0.122 m)
// centred at (0, 0, 0.50) in W with O's axes along W's, the three fingertips pressed 0.5 mm into
// it at the equator sites of the hand's bases (longitudes 2pi/3, 0, -2pi/3), a symmetric tactile
// footprint at each pole, and the F/T reading of a normal push `normal_force_n`.
// Not at 0.56 m (docs/plant-models.md's grasp): there the forearms are horizontal and along the
// normals, joints 4 and 6 coaxial, sigma_min(J_b) = 4.7e-4 (a wrist singularity); at 0.50 m the
// wrist bends (q5 = -0.23 rad) and sigma_min = 0.042.
#include "handrig/hand_description/hand_model.hpp"
#include "handrig/hand_description/tactile_layout.hpp"
#include "handrig/manipulation/controller.hpp"

#include <algorithm>
#include <cmath>

namespace handrig::manipulation::test {

struct Scenario {
  hand_description::HandModel hand{hand_description::make_hand_model(hand_description::HandGeometry{})};
  Vec3 centre_w{0.0, 0.0, 0.50};
  double depth_m{0.0005};
  std::array<FingerJoints, hand_description::kFingers> q{};
  CycleInput input{};

  /// `longitudes_w_rad`: the contact sites' longitudes in W (default: the bases' angles);
  /// `object_yaw_rad`: O turned about z_W by this (a contact at O-longitude v is at W-longitude
  /// v + yaw).
  explicit Scenario(double normal_force_n = 5.0, double centre_z_m = 0.50,
                    std::array<double, hand_description::kFingers> longitudes_w_rad = hand_description::HandGeometry{}.base_angles_rad,
                    double object_yaw_rad = 0.0) {
    centre_w.z() = centre_z_m;
    std::array<hand_description::ContactSite, hand_description::kFingers> sites{};
    for (std::size_t i{0}; i < hand_description::kFingers; ++i) sites[i].longitude_rad = longitudes_w_rad[i];
    input.object_pose_w.rotation = kinematics::exp_so3(Vec3{0.0, 0.0, object_yaw_rad});
    q = hand_description::solve_grasp(hand, centre_w, 0.122, hand_description::kFingertipRadiusM, sites, depth_m);
    const hand_description::TactileLayout layout{hand_description::make_tactile_layout()};
    input.object_pose_w.translation = centre_w;
    input.object_reference.pose_w = input.object_pose_w;
    for (std::size_t i{0}; i < hand_description::kFingers; ++i) {
      FingerInput& f{input.fingers[i]};
      f.q_rad = q[i];
      // A cone of pressure around the pole, 4 mm of arc wide: symmetric about the pole.
      for (std::size_t k{0}; k < hand_description::kTaxels; ++k) {
        const double d{hand_description::kFingertipRadiusM *
                       std::acos(std::clamp(layout.positions_t_m[k].z() / hand_description::kFingertipRadiusM, -1.0, 1.0))};
        f.tactile[k] = static_cast<std::uint16_t>(std::max(0.0, std::round(1000.0 * (1.0 - d / 0.004))));
      }
      // The finger pushes along z_T (= z_f at the pole) with normal_force_n: the object pushes the
      // tip with -normal_force_n z_T at the pole (0, 0, r_f) in T; the sensor sits 0.04 m back
      // along -z_T with T's axes, so f_s = (0, 0, -F) and tau_s = (0, 0, r_f + 0.04) x f_s = 0.
      f.ft_wrench_s = Vec6::Zero();
      f.ft_wrench_s(2) = -normal_force_n;
      f.x_desired = Vec4{0.0, 0.0, normal_force_n, 0.0};
    }
  }
};

}  // namespace handrig::manipulation::test
