#pragma once
// One cycle of the manipulation controller (paper Sec. VII, law (53)), without the optimizer and
// without CAN: readings in (joint positions, tactile images, F/T wrenches), the references in
// (object trajectory, contact plan, desired contact forces x_i^d from the optimizer), joint
// commands out. The fixed description (ManipulationModel) is built once and throws on a bad
// configuration; the working data (ManipulationWorkspace) is sized at set-up; step() allocates
// nothing, throws nothing and returns a status.
//
// Per finger i, each cycle:
//   1. alpha_fi from the tactile image (TactileEstimator); with no contact on the pad, from the
//      geometry (the line of centres) instead, flagged.
//   2. g_{T_i O} from forward kinematics and the object pose estimate; eta_i by inverting the
//      contact map with the measured alpha_fi (contact_from_pose).
//   3. x_i from the F/T reading, in L_fi (contact_force_from_wrench), less the configured bias.
//   4. V^d_{W T_i} = Ad(g_{T_i O}) V^d_O + Ad(g_{T_i L_fi}) (V^1(eta_i, eta'^d_i) + C_i (x^d_i - x_i))
//      in T_i, with V^1 = rolling_twist for the finger's contact model.
//   5. Joint command by damped least squares, limits applied and counted (map_fingertip_twist).
// The object's position may be replaced by the mean of the centres the contacts imply
// (p_c + R z_f for each finger in contact whose joints are not held; FingerInput::joints_held);
// its orientation comes from the caller, or (option)
// is integrated from the fingers' measured motion (estimate_object_twist).

#include "handrig/hand_description/hand_model.hpp"
#include "handrig/hand_description/tactile_layout.hpp"
#include "handrig/manipulation/contact_kinematics.hpp"
#include "handrig/manipulation/contact_state.hpp"
#include "handrig/manipulation/joint_mapping.hpp"
#include "handrig/manipulation/object_estimate.hpp"
#include "handrig/manipulation/trajectory.hpp"

#include <array>
#include <cstdint>

namespace handrig::manipulation {

/// C_i (6 x d, d = 3 or 4; the columns beyond d are ignored): maps a force error in L_f
/// [N, N, N, N m] to a relative twist in L_f [m/s, rad/s]. Units [m/(N s)] and [rad/(N s)].
using ComplianceMatrix = Eigen::Matrix<double, 6, 4>;

/// The paper's experiments: C_i = 0.001 [I_3x3 0]^T [m/(N s)].
ComplianceMatrix paper_compliance();

struct ManipulationConfig {
  double object_radius_m{0.122};                     ///< R (the experiments; 0.110 in the simulation)
  double fingertip_radius_m{hand_description::kFingertipRadiusM};  ///< r_f
  std::array<ContactKind, hand_description::kFingers> contact_kinds{ContactKind::point_with_friction, ContactKind::point_with_friction,
                                                        ContactKind::point_with_friction};
  std::array<ComplianceMatrix, hand_description::kFingers> compliance{paper_compliance(), paper_compliance(), paper_compliance()};
  CommandMode command_mode{CommandMode::velocity};
  JointMappingConfig joints{};  ///< includes the cycle time dt
  TactileEstimatorConfig tactile{};
  /// F/T bias (f [N], tau [N m]) in each sensor frame, subtracted from the reading.
  std::array<Vec6, hand_description::kFingers> ft_bias_s{Vec6::Zero(), Vec6::Zero(), Vec6::Zero()};
  /// Replace the object position estimate by the mean centre implied by the contacts in touch.
  bool object_position_from_contacts{true};
  /// Follow the object's orientation by integrating the twist the touching fingers' measured
  /// motion implies (FingerInput::qd_rad_s), starting from the first cycle's input orientation;
  /// otherwise the input orientation is used each cycle.
  bool object_orientation_from_fingers{false};
  /// Optional feedback on the object pose error (0: pure feed-forward, as (53) is written)
  /// [1/s]: V_O += (k_p R^T (p^d - p), k_r log(R^T R^d)).
  double object_position_gain_per_s{0.0};
  double object_orientation_gain_per_s{0.0};
  /// A finger whose tip is further than this from the object's surface [m] counts as not touching.
  double max_gap_m{0.003};
};

/// The fixed description: built once, read by every cycle.
struct ManipulationModel {
  hand_description::HandModel hand{};
  ManipulationConfig config{};
  SphereChart object{SphereChart::object(0.122)};
  SphereChart fingertip{SphereChart::fingertip(hand_description::kFingertipRadiusM)};
  TactileEstimator tactile{hand_description::make_tactile_layout(), TactileEstimatorConfig{}};
};

/// Validates `config` against `hand` and builds the model. Throws std::invalid_argument with a
/// message naming the field (e.g. "ManipulationConfig.object_radius_m must be > 0").
ManipulationModel make_manipulation_model(const hand_description::HandModel& hand, const ManipulationConfig& config);

/// The readings and references of one finger.
struct FingerInput {
  FingerJoints q_rad{FingerJoints::Zero()};  ///< measured joint positions [rad]
  /// True: q_rad is not this cycle's measurement but the last one, held (the feedback did not
  /// come). The finger's fingertip then does not enter the object's position estimate (the
  /// other fingers' fresh ones do); the rest of its step uses the held joints as they are.
  bool joints_held{false};
  /// measured joint velocities [rad/s] (used only with object_orientation_from_fingers)
  FingerJoints qd_rad_s{FingerJoints::Zero()};
  hand_description::TactileImage tactile{};              ///< the tactile image (codes)
  Vec6 ft_wrench_s{Vec6::Zero()};            ///< F/T reading (f [N], tau [N m]) in the sensor frame S
  /// False: the F/T reading is not to be used this cycle (stale, saturated, faulty); the force
  /// term C_i (x^d - x) of (53) is then zero for this finger.
  bool force_valid{true};
  /// x_i^d: the desired force on the object in L_f [N, N, N, N m] (the optimizer's x_i in gfo's
  /// contact frame [t1 t2 n] with t1 = x_f; the 4th component only for a soft finger).
  Vec4 x_desired{Vec4::Zero()};
  ContactPlanPoint plan{};                   ///< alpha_o'^d, psi'^d (zero: hold the contact)
};

struct CycleInput {
  std::array<FingerInput, hand_description::kFingers> fingers{};
  /// Estimate of g_W,O: its orientation is used as given (unless object_orientation_from_fingers,
  /// then only on the first cycle); its position unless object_position_from_contacts.
  Se3 object_pose_w{};
  ObjectReference object_reference{};  ///< g^d_W,O and V^d_O (ObjectTrajectory::at)
};

enum class ContactSource : std::uint8_t {
  tactile,   ///< alpha_f from the tactile image
  geometry,  ///< no contact on the pad: alpha_f from the line of centres
};

struct FingerOutput {
  ContactCoordinates eta{};            ///< eta_i [rad]
  ContactSource source{ContactSource::geometry};
  bool touching{false};                ///< gap below max_gap_m
  double gap_m{0.0};                   ///< surface distance along the line of centres [m]
  double normal_misalignment_rad{0.0};  ///< between the measured alpha_f's normal and the line of centres
  TactileEstimate tactile{};
  Vec4 x_measured{Vec4::Zero()};       ///< x_i in L_f [N, N, N, N m]
  Vec6 rolling_twist_lf{Vec6::Zero()};  ///< V^1 in L_f [m/s, rad/s]
  ContactRates planned_rates{};        ///< eta'^d implied by the plan and the contact model
  Vec2 alpha_f_desired{Vec2::Zero()};  ///< alpha_f^d integrated from the plan [rad]
  Vec6 twist_desired_t{Vec6::Zero()};  ///< V^d_{W,T}, body twist of the fingertip in T [m/s, rad/s]
  JointCommand command{};
};

struct CycleOutput {
  std::array<FingerOutput, hand_description::kFingers> fingers{};
  Se3 object_pose_used_w{};  ///< the object pose the cycle used (position possibly from contacts)
  int touching_fingers{0};
  ObjectTwistEstimate object_twist{};  ///< from the fingers' motion (object_orientation_from_fingers)
};

enum class StepStatus : std::uint8_t {
  ok,            ///< every finger touching with a tactile contact
  degraded,      ///< some finger not touching or without a tactile contact (commands still valid)
  invalid_input,  ///< a non-finite reading or reference: zero velocity, set-points held
};

/// Working data, sized at set-up: the position set-points and the integrated alpha_f^d, counters.
struct ManipulationWorkspace {
  std::array<FingerJoints, hand_description::kFingers> q_setpoint{};
  std::array<Vec2, hand_description::kFingers> alpha_f_desired{};
  bool alpha_f_desired_valid{false};
  std::uint64_t cycles{0};
  std::uint64_t velocity_clamps{0};  ///< joint-cycles whose velocity was limited
  std::uint64_t position_clamps{0};  ///< joint-cycles whose set-point was held at a limit
  std::uint64_t invalid_inputs{0};
  /// The integrated object orientation R_W,O (object_orientation_from_fingers).
  Mat3 object_rotation_w{Mat3::Identity()};
  bool object_rotation_valid{false};
  std::uint64_t object_twist_unobservable{0};  ///< cycles whose contacts did not determine the twist
  /// Each finger's last tactile image and the estimate made from it. A scan comes every few
  /// cycles and the same image is passed on in between; the estimate is a pure function of the
  /// image, so it is made again only when the image differs (most of the estimator's cost saved,
  /// none of its results changed).
  std::array<hand_description::TactileImage, hand_description::kFingers> tactile_image{};
  std::array<TactileEstimate, hand_description::kFingers> tactile_estimate{};
  std::array<bool, hand_description::kFingers> tactile_estimate_valid{};
};

/// A workspace whose set-points start at the measured joint positions.
ManipulationWorkspace make_workspace(const ManipulationModel& model,
                                     const std::array<FingerJoints, hand_description::kFingers>& q_measured_rad);

/// One cycle. Allocates nothing.
StepStatus step(const ManipulationModel& model, ManipulationWorkspace& ws, const CycleInput& in,
                CycleOutput& out) noexcept;

/// The contact frame of finger i as gfo's contact (for building the optimizer's grasp): position
/// [m] and inward normal in O, first tangent x_f, from the cycle's output and the object pose.
struct ContactFrameO {
  Vec3 position_o_m{Vec3::Zero()};
  Vec3 normal_o{Vec3::UnitZ()};   ///< into the object (= z_f)
  Vec3 tangent_o{Vec3::UnitX()};  ///< x_f
};
ContactFrameO contact_frame_in_object(const ManipulationModel& model, const ContactCoordinates& eta) noexcept;

}  // namespace handrig::manipulation
