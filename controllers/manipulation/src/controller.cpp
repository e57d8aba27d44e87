#include "handrig/manipulation/controller.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace handrig::manipulation {
namespace {

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument{std::string{"ManipulationConfig."} + what};
}

bool finite(const Se3& g) noexcept { return g.rotation.allFinite() && g.translation.allFinite(); }

bool inputs_finite(const CycleInput& in) noexcept {
  if (!finite(in.object_pose_w) || !finite(in.object_reference.pose_w) || !in.object_reference.twist_body_o.allFinite())
    return false;
  for (const FingerInput& f : in.fingers) {
    if (!f.q_rad.allFinite() || !f.qd_rad_s.allFinite() || !f.ft_wrench_s.allFinite() || !f.x_desired.allFinite() ||
        !f.plan.alpha_o_dot.allFinite() || !std::isfinite(f.plan.psi_dot))
      return false;
  }
  return true;
}

}  // namespace

ComplianceMatrix paper_compliance() {
  ComplianceMatrix c{ComplianceMatrix::Zero()};
  c.topLeftCorner<3, 3>() = 0.001 * Mat3::Identity();
  return c;
}

ManipulationModel make_manipulation_model(const hand_description::HandModel& hand, const ManipulationConfig& config) {
  require(config.object_radius_m > 0.0, "object_radius_m must be > 0");
  require(config.fingertip_radius_m > 0.0, "fingertip_radius_m must be > 0");
  require(config.max_gap_m >= 0.0, "max_gap_m must be >= 0");
  require(config.object_position_gain_per_s >= 0.0, "object_position_gain_per_s must be >= 0");
  require(config.object_orientation_gain_per_s >= 0.0, "object_orientation_gain_per_s must be >= 0");
  for (std::size_t i{0}; i < hand_description::kFingers; ++i) {
    require(config.compliance[i].allFinite(), "compliance must be finite");
    require(config.ft_bias_s[i].allFinite(), "ft_bias_s must be finite");
  }
  validate(config.joints);
  for (std::size_t i{0}; i < hand_description::kFingers; ++i) {
    const FingerJoints span{hand[i].chain.upper_limits - hand[i].chain.lower_limits};
    if (!(span.minCoeff() > 2.0 * config.joints.limit_margin_rad))
      throw std::invalid_argument{"ManipulationConfig.joints.limit_margin_rad leaves no range on finger " +
                                  std::to_string(i)};
  }
  ManipulationModel m{hand,
                      config,
                      SphereChart::object(config.object_radius_m),
                      SphereChart::fingertip(config.fingertip_radius_m),
                      TactileEstimator{hand_description::make_tactile_layout(config.fingertip_radius_m), config.tactile}};
  return m;
}

ManipulationWorkspace make_workspace(const ManipulationModel& /*model*/,
                                     const std::array<FingerJoints, hand_description::kFingers>& q_measured_rad) {
  ManipulationWorkspace ws{};
  ws.q_setpoint = q_measured_rad;
  return ws;
}

ContactFrameO contact_frame_in_object(const ManipulationModel& model, const ContactCoordinates& eta) noexcept {
  const Mat3 lo{model.object.gauss_frame(eta.alpha_o)};
  ContactFrameO c{};
  c.position_o_m = model.object.point(eta.alpha_o);
  c.normal_o = -lo.col(2);
  c.tangent_o = lo * contact_rotation(eta.psi_rad).col(0);
  return c;
}

StepStatus step(const ManipulationModel& model, ManipulationWorkspace& ws, const CycleInput& in,
                CycleOutput& out) noexcept {
  const ManipulationConfig& cfg{model.config};
  ++ws.cycles;
  if (!inputs_finite(in)) {
    ++ws.invalid_inputs;
    for (std::size_t i{0}; i < hand_description::kFingers; ++i) {
      out.fingers[i].command = JointCommand{};
      out.fingers[i].command.position_rad = ws.q_setpoint[i];
    }
    return StepStatus::invalid_input;
  }

  // 1. Fingertip poses and tactile contacts; the object position the contacts imply. Each
  // finger's chain pose and spatial Jacobian at the measured joints come from one pass over its
  // exponentials: the pose here, J_b for the joint command (5.) and J_s for the object's twist.
  std::array<kinematics::PoseAndJacobian<hand_description::kFingerJoints>, hand_description::kFingers> chain{};
  std::array<Se3, hand_description::kFingers> g_wt{};
  Vec3 centre_sum{Vec3::Zero()};
  int centres{0};
  for (std::size_t i{0}; i < hand_description::kFingers; ++i) {
    FingerOutput& fo{out.fingers[i]};
    chain[i] = kinematics::pose_and_spatial_jacobian(model.hand[i].chain, in.fingers[i].q_rad);
    g_wt[i] = hand_description::fingertip_pose_w(model.hand[i], chain[i].pose);
    if (!ws.tactile_estimate_valid[i] || ws.tactile_image[i] != in.fingers[i].tactile) {
      ws.tactile_image[i] = in.fingers[i].tactile;
      ws.tactile_estimate[i] = model.tactile.estimate(in.fingers[i].tactile);
      ws.tactile_estimate_valid[i] = true;
    }
    fo.tactile = ws.tactile_estimate[i];
    // A held joint reading places the fingertip where it was, not where it is: it must not move
    // the estimate of where the object is.
    if (fo.tactile.in_contact && !in.fingers[i].joints_held) {
      const Vec3 z_f_w{g_wt[i].rotation * model.fingertip.gauss_frame(fo.tactile.alpha_f).col(2)};
      centre_sum += g_wt[i].apply(fo.tactile.point_t_m) + model.object.radius_m() * z_f_w;
      ++centres;
    }
  }
  Se3 g_wo{in.object_pose_w};
  if (cfg.object_orientation_from_fingers) {
    if (!ws.object_rotation_valid) {
      ws.object_rotation_w = in.object_pose_w.rotation;
      ws.object_rotation_valid = true;
    }
    g_wo.rotation = ws.object_rotation_w;
  }
  if (cfg.object_position_from_contacts && centres > 0) g_wo.translation = centre_sum / static_cast<double>(centres);
  out.object_pose_used_w = g_wo;

  // The object's desired body twist, in the estimated object frame, plus optional feedback.
  const Se3 g_o_od{g_wo.inverse() * in.object_reference.pose_w};
  Vec6 v_o{kinematics::adjoint(g_o_od) * in.object_reference.twist_body_o};
  if (cfg.object_position_gain_per_s > 0.0) v_o.head<3>() += cfg.object_position_gain_per_s * g_o_od.translation;
  if (cfg.object_orientation_gain_per_s > 0.0)
    v_o.tail<3>() += cfg.object_orientation_gain_per_s * kinematics::log_so3(g_o_od.rotation);

  bool degraded{false};
  out.touching_fingers = 0;
  const double dt{cfg.joints.cycle_s};
  for (std::size_t i{0}; i < hand_description::kFingers; ++i) {
    const FingerInput& fi{in.fingers[i]};
    FingerOutput& fo{out.fingers[i]};
    // 2. Contact coordinates by inverting the contact map.
    const Se3 g_ot{g_wo.inverse() * g_wt[i]};
    const ContactFromPose c{fo.tactile.in_contact ? contact_from_pose(model.object, model.fingertip, g_ot, fo.tactile.alpha_f)
                                                  : contact_from_pose(model.object, model.fingertip, g_ot)};
    fo.eta = c.eta;
    fo.source = fo.tactile.in_contact ? ContactSource::tactile : ContactSource::geometry;
    fo.gap_m = c.gap_m;
    fo.normal_misalignment_rad = c.normal_misalignment_rad;
    fo.touching = c.gap_m <= cfg.max_gap_m;
    if (fo.touching) ++out.touching_fingers;
    degraded = degraded || !fo.touching || !fo.tactile.in_contact;

    // 3. Measured contact force in L_f.
    const Se3 g_t_lf{model.fingertip.contact_frame(fo.eta.alpha_f)};
    fo.x_measured = contact_force_from_wrench(fi.ft_wrench_s - cfg.ft_bias_s[i], model.hand[i].tip_to_sensor, g_t_lf);
    const ContactKind kind{cfg.contact_kinds[i]};
    if (kind == ContactKind::point_with_friction) fo.x_measured(3) = 0.0;

    // 4. Law (53).
    fo.rolling_twist_lf = rolling_twist(kind, model.object.geometry(fo.eta.alpha_o), model.fingertip.geometry(fo.eta.alpha_f),
                                        fo.eta.psi_rad, fi.plan.alpha_o_dot, fi.plan.psi_dot, &fo.planned_rates);
    // An F/T reading the caller could not trust (stale, saturated, faulty) must not steer the
    // finger: without it the force term is zero and the finger follows the object's motion.
    Vec4 force_error{fi.force_valid ? Vec4{fi.x_desired - fo.x_measured} : Vec4::Zero()};
    if (kind == ContactKind::point_with_friction) force_error(3) = 0.0;
    const Vec6 relative_lf{fo.rolling_twist_lf + cfg.compliance[i] * force_error};
    fo.twist_desired_t = kinematics::adjoint_inverse(g_ot) * v_o + kinematics::adjoint(g_t_lf) * relative_lf;

    if (!ws.alpha_f_desired_valid) ws.alpha_f_desired[i] = fo.eta.alpha_f;
    else ws.alpha_f_desired[i] += dt * fo.planned_rates.alpha_f_dot;
    fo.alpha_f_desired = ws.alpha_f_desired[i];

    // 5. Joint command.
    fo.command = map_fingertip_twist(model.hand[i].chain, kinematics::body_jacobian(chain[i]), fi.q_rad, ws.q_setpoint[i],
                                     fo.twist_desired_t, cfg.command_mode, cfg.joints);
    ws.q_setpoint[i] = fo.command.position_rad;
    ws.velocity_clamps += static_cast<std::uint64_t>(fo.command.velocity_clamps);
    ws.position_clamps += static_cast<std::uint64_t>(fo.command.position_clamps);
  }
  ws.alpha_f_desired_valid = true;

  // The object's twist from the fingers' measured motion; its rotation advances the orientation
  // the next cycle uses.
  if (cfg.object_orientation_from_fingers) {
    std::array<FingerMotion, hand_description::kFingers> motion{};
    for (std::size_t i{0}; i < hand_description::kFingers; ++i) {
      const FingerOutput& fo{out.fingers[i]};
      FingerMotion& fm{motion[i]};
      fm.touching = fo.touching;
      fm.kind = cfg.contact_kinds[i];
      fm.tip_twist_spatial_w = kinematics::adjoint(model.hand[i].base_pose_w) * (chain[i].spatial_jacobian * in.fingers[i].qd_rad_s);
      fm.contact_point_w_m = g_wo.apply(model.object.point(fo.eta.alpha_o));
      fm.normal_w = g_wo.rotation * model.object.gauss_frame(fo.eta.alpha_o).col(2);
    }
    out.object_twist = estimate_object_twist(motion);
    if (out.object_twist.valid) {
      ws.object_rotation_w = kinematics::exp_so3(out.object_twist.twist_spatial_w.tail<3>() * dt) * ws.object_rotation_w;
    } else {
      ++ws.object_twist_unobservable;
    }
  }
  return degraded ? StepStatus::degraded : StepStatus::ok;
}

}  // namespace handrig::manipulation
