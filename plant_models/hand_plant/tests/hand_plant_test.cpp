#include "handrig/hand_plant/hand_plant.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

namespace handrig::hand_plant {
namespace {

constexpr double kSync{1e-3};  // [s]

struct Grasp {
  RigidBodyState object{};
  std::array<FingerJoints, kFingers> q{};
};

// The paper's simulated grasp: three contacts on the equator at longitudes 2pi/3, 0, -2pi/3, each
// fingertip commanded `depth_m` into the sphere, which starts at rest at (0, 0, 0.56).
Grasp equator_grasp(const HandPlant& plant, double depth_m) {
  Grasp g{};
  g.object.position_m = kinematics::Vec3{0.0, 0.0, 0.56};
  const auto& w{plant.config().world};
  const auto& angles{plant.config().geometry.base_angles_rad};
  g.q = solve_grasp(plant.model(), g.object.position_m, w.object_radius_m, w.fingertip_radius_m,
                    {ContactSite{angles[0], 0.0}, ContactSite{angles[1], 0.0}, ContactSite{angles[2], 0.0}},
                    depth_m);
  return g;
}

// The fingers at the equator grasp's joints, the object far below at the origin and contact
// simulation off: the fingers move free.
Grasp free_fingers(HandPlant& plant) {
  const Grasp g{equator_grasp(plant, 0.0)};
  plant.reset(RigidBodyState{}, g.q);
  for (std::size_t i{0}; i < kFingers; ++i) plant.set_finger_in_contact_simulation(i, false);
  return g;
}

// 15 N of contact spring: after the fingers' compliance (J Kp^-1 J^T) gives way, ~10 N remain,
// above the 3.92 N each finger needs for mu = 0.5 to carry a third of 5.89 N.
constexpr double kSqueezeDepth{15.0 / 3.0e4};  // [m]

TEST(HandPlant, SymmetricSqueezeHeldByPositionServos_ObjectStaysWithinATenthOfAMillimetre) {
  HandPlant plant{HandPlantConfig{}};
  const Grasp g{equator_grasp(plant, kSqueezeDepth)};
  plant.reset(g.object, g.q);
  const HandCommand cmd{hold(g.q)};
  double worst{0.0};
  for (int k{0}; k < 1000; ++k) {
    ASSERT_EQ(plant.step(kSync, cmd), PlantStatus::ok);
    worst = std::max(worst, (plant.state().object.position_m - g.object.position_m).norm());
  }
  EXPECT_LT(worst, 1e-4);  // [m]
  RecordProperty("worst_displacement_m", std::to_string(worst));
  std::printf("worst object displacement over 1 s: %.3e m\n", worst);
  // Equilibrium, G x = -f_gravity: the three contact forces carry the weight and cancel sideways.
  const double weight{0.6 * 9.81};
  kinematics::Vec3 total{kinematics::Vec3::Zero()};
  for (const FingerState& f : plant.state().fingers) {
    ASSERT_TRUE(f.contact.active);
    total += f.contact.force_on_object_w_n;
    // By symmetry each finger carries a third of the weight, by friction.
    EXPECT_NEAR(f.contact.force_on_object_w_n.z(), weight / 3.0, 1e-3);
    const double normal{f.contact.force_on_object_w_n.dot(f.contact.normal_w)};
    EXPECT_GT(normal, 1.2 * (weight / 3.0) / 0.5);  // inside the cone with margin
    std::printf("normal force %.3f N, depth %.3e m\n", normal, f.contact.depth_m);
  }
  EXPECT_NEAR(total.z(), weight, 1e-3);
  EXPECT_LT(total.head<2>().norm(), 1e-3);
}

TEST(HandPlant, FtSensorInAGrasp_ReadsTheContactForceWithinItsNoise) {
  HandPlant plant{HandPlantConfig{}};
  const Grasp g{equator_grasp(plant, kSqueezeDepth)};
  plant.reset(g.object, g.q);
  const HandCommand cmd{hold(g.q)};
  for (int k{0}; k < 200; ++k) plant.step(kSync, cmd);
  const FtSensorConfig& ft{plant.config().ft};
  constexpr int kSamples{400};
  std::array<kinematics::Vec3, kFingers> mean_force_w{};
  for (kinematics::Vec3& m : mean_force_w) m.setZero();  // Eigen does not zero on {}
  for (int k{0}; k < kSamples; ++k) {
    plant.step(kSync, cmd);
    for (std::size_t i{0}; i < kFingers; ++i) {
      const FingerState& f{plant.state().fingers[i]};
      mean_force_w[i] += f.sensor_pose_w.rotation * f.ft.wrench.head<3>() / kSamples;
    }
  }
  const double weight{0.6 * 9.81};
  const double tolerance{4.0 * ft.force_noise_stddev_n / std::sqrt(kSamples) + ft.force_resolution_n};
  for (std::size_t i{0}; i < kFingers; ++i) {
    const FingerState& f{plant.state().fingers[i]};
    // The fingertip is pushed down by a third of the weight (the known answer) ...
    EXPECT_NEAR(mean_force_w[i].z(), -weight / 3.0, tolerance) << "finger " << i;
    // ... and outward by the simulated normal force.
    EXPECT_NEAR(mean_force_w[i].dot(f.contact.normal_w), -f.contact.force_on_object_w_n.dot(f.contact.normal_w),
                tolerance) << "finger " << i;
  }
}

TEST(HandPlant, FreeFingerJointStep_FollowsTheLinearServoResponse) {
  HandPlantConfig config{};
  config.integrator.input_hold = InputHold::zero_order;  // a step stays a step
  HandPlant plant{config};
  const Grasp g{free_fingers(plant)};
  std::array<FingerJoints, kFingers> target{g.q};
  target[1](1) += 0.005;  // shoulder of finger 1
  const HandCommand cmd{hold(target)};
  const JointServoParams p{};
  const double wn{std::sqrt(p.kp_n_m_per_rad / p.inertia_kg_m2)};
  const double zeta{(p.viscous_damping_n_m_s_per_rad + p.kd_n_m_s_per_rad) / (2.0 * std::sqrt(p.kp_n_m_per_rad * p.inertia_kg_m2))};
  const double wd{wn * std::sqrt(1.0 - zeta * zeta)};
  for (int k{1}; k <= 50; ++k) {
    ASSERT_EQ(plant.step(kSync, cmd), PlantStatus::ok);
    const double t{k * kSync};
    const double expected{0.005 * (1.0 - std::exp(-zeta * wn * t) *
                                             (std::cos(wd * t) + zeta / std::sqrt(1.0 - zeta * zeta) * std::sin(wd * t)))};
    // 1e-7 rad (2e-5 of the step): the default integrator tolerances (1e-6, 1e-8 rad) at work.
    EXPECT_NEAR(plant.state().fingers[1].position_rad(1) - g.q[1](1), expected, 1e-7) << "t = " << t;
  }
}

TEST(HandPlant, SameInputs_SameStateBitForBit) {
  auto run = [](HandState& out) {
    HandPlant plant{HandPlantConfig{}};
    const Grasp g{equator_grasp(plant, kSqueezeDepth)};
    plant.reset(g.object, g.q);
    for (int k{0}; k < 300; ++k) {
      std::array<FingerJoints, kFingers> q{g.q};
      q[0](1) += 0.002 * std::sin(0.05 * k);  // a moving finger: rolling, sliding
      q[2](2) -= 0.001 * std::sin(0.03 * k);
      plant.step(kSync, hold(q));
    }
    out = plant.state();
  };
  HandState a{};
  HandState b{};
  run(a);
  run(b);
  EXPECT_EQ(std::memcmp(a.object.position_m.data(), b.object.position_m.data(), 3 * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(a.object.orientation.coeffs().data(), b.object.orientation.coeffs().data(), 4 * sizeof(double)), 0);
  for (std::size_t i{0}; i < kFingers; ++i) {
    EXPECT_EQ(std::memcmp(a.fingers[i].position_rad.data(), b.fingers[i].position_rad.data(), 6 * sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(a.fingers[i].ft.wrench.data(), b.fingers[i].ft.wrench.data(), 6 * sizeof(double)), 0);
    EXPECT_EQ(a.fingers[i].tactile, b.fingers[i].tactile);
  }
  EXPECT_GT((a.object.position_m - kinematics::Vec3{0, 0, 0.56}).norm(), 1e-6);  // it did move
}

TEST(HandPlant, ResetThenSameInputs_ReplaysBitForBit) {
  HandPlant plant{HandPlantConfig{}};
  const Grasp g{equator_grasp(plant, kSqueezeDepth)};
  auto run = [&](HandState& out) {
    plant.reset(g.object, g.q);
    for (int k{0}; k < 200; ++k) {
      std::array<FingerJoints, kFingers> q{g.q};
      q[1](0) += 0.003 * std::sin(0.04 * k);
      plant.step(kSync, hold(q));
    }
    out = plant.state();
  };
  HandState a{};
  HandState b{};
  run(a);
  run(b);
  EXPECT_EQ(std::memcmp(a.object.position_m.data(), b.object.position_m.data(), 3 * sizeof(double)), 0);
  for (std::size_t i{0}; i < kFingers; ++i) {
    EXPECT_EQ(std::memcmp(a.fingers[i].velocity_rad_per_s.data(), b.fingers[i].velocity_rad_per_s.data(), 6 * sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(a.fingers[i].ft.wrench.data(), b.fingers[i].ft.wrench.data(), 6 * sizeof(double)), 0);
  }
}

// A step told that its scan is not read (TactileScan::skip) changes nothing else, and the images
// of the steps that do sample are those of a plant that samples every step: an image depends on
// its own step's contact only.
TEST(HandPlant, TactileSkippedBetweenScans_SampledImagesAndAllElseBitForBit) {
  HandPlant every{HandPlantConfig{}};
  HandPlant tenth{HandPlantConfig{}};
  const Grasp g{equator_grasp(every, kSqueezeDepth)};
  every.reset(g.object, g.q);
  tenth.reset(g.object, g.q);
  int compared_scans{0};
  for (int k{1}; k <= 300; ++k) {
    std::array<FingerJoints, kFingers> q{g.q};
    q[0](1) += 0.002 * std::sin(0.05 * k);  // the contacts move over the taxels
    q[2](2) -= 0.001 * std::sin(0.03 * k);
    const bool scan{k % 10 == 0};
    ASSERT_EQ(every.step(kSync, hold(q)), PlantStatus::ok);
    ASSERT_EQ(tenth.step(kSync, hold(q), scan ? TactileScan::sample : TactileScan::skip), PlantStatus::ok);
    const HandState& a{every.state()};
    const HandState& b{tenth.state()};
    ASSERT_EQ(std::memcmp(a.object.position_m.data(), b.object.position_m.data(), 3 * sizeof(double)), 0) << k;
    ASSERT_EQ(std::memcmp(a.object.orientation.coeffs().data(), b.object.orientation.coeffs().data(), 4 * sizeof(double)), 0);
    for (std::size_t i{0}; i < kFingers; ++i) {
      ASSERT_EQ(std::memcmp(a.fingers[i].position_rad.data(), b.fingers[i].position_rad.data(), 6 * sizeof(double)), 0);
      ASSERT_EQ(std::memcmp(a.fingers[i].ft.wrench.data(), b.fingers[i].ft.wrench.data(), 6 * sizeof(double)), 0);
      if (scan) {
        ASSERT_EQ(a.fingers[i].tactile, b.fingers[i].tactile) << "step " << k << " finger " << i;
        ++compared_scans;
      }
    }
  }
  EXPECT_EQ(compared_scans, 90);
  // The images were not all alike (the test saw the contacts move).
  EXPECT_NE(every.state().fingers[0].tactile, hand_description::TactileImage{});
}

TEST(HandPlant, Tactile_ShowsTheContactNearTheFingertipPole) {
  HandPlant plant{HandPlantConfig{}};
  const Grasp g{equator_grasp(plant, kSqueezeDepth)};
  plant.reset(g.object, g.q);
  for (int k{0}; k < 100; ++k) plant.step(hold(g.q));  // the configured SYNC period, 1 ms
  for (const FingerState& f : plant.state().fingers) {
    // The contact is on the fingertip's axis: the four central taxels are the brightest.
    std::size_t best{0};
    for (std::size_t k{1}; k < hand_description::kTaxels; ++k)
      if (f.tactile[k] > f.tactile[best]) best = k;
    const std::size_t row{best / hand_description::kTactileCols};
    const std::size_t col{best % hand_description::kTactileCols};
    EXPECT_TRUE((row == 7 || row == 8) && (col == 7 || col == 8)) << row << "," << col;
    EXPECT_GT(f.tactile[best], 0);
  }
}

// The slip speed by hand: an object spinning at 2 rad/s about z through its centre at the
// origin moves its surface point (0.05, 0, 0) at (0, 0.1, 0) m/s, all of it tangential to the
// normal (1, 0, 0); a fingertip translating along the normal adds nothing; one translating with
// the surface at (0, 0.1, 0) removes it; one spinning at 2 rad/s about z through the origin
// moves with the surface there too.
TEST(ContactSlip, ClosedFormCases) {
  RigidBodyState object{};
  object.angular_velocity_rad_per_s = kinematics::Vec3{0.0, 0.0, 2.0};
  const kinematics::Vec3 p{0.05, 0.0, 0.0};
  const kinematics::Vec3 n{1.0, 0.0, 0.0};
  kinematics::Vec6 tip{kinematics::Vec6::Zero()};
  EXPECT_NEAR(contact_slip_speed_m_per_s(object, tip, p, n), 0.1, 1e-15);
  tip.head<3>() = kinematics::Vec3{0.3, 0.0, 0.0};
  EXPECT_NEAR(contact_slip_speed_m_per_s(object, tip, p, n), 0.1, 1e-15);
  tip.head<3>() = kinematics::Vec3{0.3, 0.1, 0.0};
  EXPECT_NEAR(contact_slip_speed_m_per_s(object, tip, p, n), 0.0, 1e-15);
  tip.setZero();
  tip.tail<3>() = kinematics::Vec3{0.0, 0.0, 2.0};
  EXPECT_NEAR(contact_slip_speed_m_per_s(object, tip, p, n), 0.0, 1e-15);
  // The object's centre moved to (1, 0, 0) with the point 0.05 beyond: the spin's lever is the
  // same, the fingertip's (about W's origin) is 21 times longer: slip |0.1 - 2.1| = 2 m/s.
  object.position_m = kinematics::Vec3{1.0, 0.0, 0.0};
  EXPECT_NEAR(contact_slip_speed_m_per_s(object, tip, kinematics::Vec3{1.05, 0.0, 0.0}, n), 2.0, 1e-12);
}

// The fingertip's twist in W against the finite difference of its pose: the fingertip frame's
// origin p_T moves at v + omega x p_T (a central difference of p_T over two steps).
TEST(HandPlant, FingertipTwist_MatchesTheFingertipsMotion) {
  HandPlantConfig config{};
  HandPlant plant{config};
  const Grasp g{free_fingers(plant)};
  HandCommand cmd{hold(g.q)};
  for (auto& j : cmd.fingers[2].joints) {
    j.mode = JointCommandMode::velocity;
    j.velocity_rad_per_s = 0.2;
  }
  for (int k{0}; k < 100; ++k) ASSERT_EQ(plant.step(kSync, cmd), PlantStatus::ok);  // past the servos' lag
  const kinematics::Vec3 before{plant.state().fingers[2].fingertip_pose_w.translation};
  ASSERT_EQ(plant.step(kSync, cmd), PlantStatus::ok);
  const kinematics::Vec6 twist{plant.state().fingers[2].fingertip_twist_w};
  const kinematics::Vec3 at{plant.state().fingers[2].fingertip_pose_w.translation};
  ASSERT_EQ(plant.step(kSync, cmd), PlantStatus::ok);
  const kinematics::Vec3 after{plant.state().fingers[2].fingertip_pose_w.translation};
  const kinematics::Vec3 difference{(after - before) / (2.0 * kSync)};
  const kinematics::Vec3 from_twist{twist.head<3>() + twist.tail<3>().cross(at)};
  ASSERT_GT(difference.norm(), 0.01);  // it moves (6 joints at 0.2 rad/s)
  EXPECT_LT((from_twist - difference).norm(), 1e-3 * difference.norm()) << from_twist.transpose() << " vs "
                                                                         << difference.transpose();
}

}  // namespace
}  // namespace handrig::hand_plant
