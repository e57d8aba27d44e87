#include "handrig/rig_loop/signals.hpp"

#include <Eigen/Geometry>

namespace handrig::rig_loop {
namespace {

void set_pose(const kinematics::Se3& pose, rig_record::ObjectPose& out) noexcept {
  for (int j{0}; j < 3; ++j) out.position_m[static_cast<std::size_t>(j)] = pose.translation(j);
  const Eigen::Quaterniond q{pose.rotation};
  out.orientation_wxyz = {q.w(), q.x(), q.y(), q.z()};
}

}  // namespace

void fill_sample(const grasp_controller::CycleRecord& rec, std::uint64_t cycle, std::uint64_t sync,
                 rig_record::ManipulationSample& s) noexcept {
  s.time_s = rec.time_s;
  s.cycle = cycle;
  s.sync = sync;
  for (std::size_t i{0}; i < grasp_controller::kFingers; ++i) {
    rig_record::FingerSignals& f{s.fingers[i]};
    for (std::size_t j{0}; j < 3; ++j) {
      const auto row{static_cast<Eigen::Index>(j)};
      f.force_desired_n[j] = rec.x_desired[i](row);
      // An F/T reading the controller did not use is not a measurement of this cycle.
      f.force_measured_n[j] = rec.force_reading_used[i] ? rec.x_measured[i](row) : rig_record::kNotMeasured;
    }
    const manipulation::ContactCoordinates& eta{rec.eta[i]};
    const manipulation::ContactCoordinates& want{rec.eta_desired[i]};
    f.object_contact_rad = {eta.alpha_o(0), eta.alpha_o(1)};
    f.object_contact_desired_rad = {want.alpha_o(0), want.alpha_o(1)};
    f.finger_contact_rad = {eta.alpha_f(0), eta.alpha_f(1)};
    f.finger_contact_desired_rad = {want.alpha_f(0), want.alpha_f(1)};
    f.contact_angle_rad = eta.psi_rad;
    f.contact_angle_desired_rad = want.psi_rad;
    const grasp_controller::FingerCommandOut& cmd{rec.commands[i]};
    for (std::size_t j{0}; j < static_cast<std::size_t>(hand_description::kFingerJoints); ++j) {
      const auto row{static_cast<Eigen::Index>(j)};
      f.joint_position_rad[j] = rec.q_rad[i](row);
      f.joint_position_desired_rad[j] = cmd.send ? cmd.position_rad(row) : rig_record::kNotMeasured;
    }
  }
  set_pose(rec.object_desired_w, s.object_desired);
  set_pose(rec.object_estimated_w, s.object_estimate);
  s.gfo_solve_time_us = rec.solved_this_cycle ? rec.solve_time_us : rig_record::kNotMeasured;
  s.gfo_iterations = rec.solve_iterations;
  s.gfo_status = rec.solve_status;
}

TruthCharts TruthCharts::of(const hand_plant::HandPlantConfig& plant) {
  return TruthCharts{manipulation::SphereChart::object(plant.world.object_radius_m),
                     manipulation::SphereChart::fingertip(plant.world.fingertip_radius_m)};
}

void fill_plant_truth(const hand_plant::HandState& state, const TruthCharts& charts, std::uint64_t sync,
                      rig_record::PlantTruthSample& s) noexcept {
  s.time_s = state.time_s;
  s.sync = sync;
  const contact_world::RigidBodyState& object{state.object};
  for (std::size_t j{0}; j < 3; ++j) {
    const auto row{static_cast<Eigen::Index>(j)};
    s.object.position_m[j] = object.position_m(row);
    s.object_velocity_m_s[j] = object.linear_velocity_m_per_s(row);
    s.object_angular_velocity_rad_s[j] = object.angular_velocity_rad_per_s(row);
  }
  const Eigen::Quaterniond& q{object.orientation};
  s.object.orientation_wxyz = {q.w(), q.x(), q.y(), q.z()};
  const kinematics::Mat3 r_wo{q.normalized().toRotationMatrix()};
  for (std::size_t i{0}; i < grasp_controller::kFingers; ++i) {
    const hand_plant::FingerState& finger{state.fingers[i]};
    rig_record::FingerTruth& f{s.fingers[i]};
    for (std::size_t j{0}; j < f.joint_position_rad.size(); ++j)
      f.joint_position_rad[j] = finger.position_rad(static_cast<Eigen::Index>(j));
    const contact_world::ContactSample& c{finger.contact};
    f.in_contact = c.active;
    f.depth_m = c.active ? c.depth_m : 0.0;
    f.slip_speed_m_s = c.active ? finger.slip_speed_m_per_s : 0.0;
    for (std::size_t j{0}; j < 3; ++j) {
      const auto row{static_cast<Eigen::Index>(j)};
      f.force_on_object_w_n[j] = c.active ? c.force_on_object_w_n(row) : 0.0;
      f.contact_point_w_m[j] = c.active ? c.point_w_m(row) : rig_record::kNotMeasured;
    }
    if (!c.active) {
      f.force_contact_n = {0.0, 0.0, 0.0};
      f.object_contact_rad = {rig_record::kNotMeasured, rig_record::kNotMeasured};
      f.finger_contact_rad = {rig_record::kNotMeasured, rig_record::kNotMeasured};
      continue;
    }
    // The contact point's coordinates on each surface: the ray from the sphere's centre through
    // it (coordinates() ignores the length, so the contact's depth does not matter).
    const manipulation::Vec2 alpha_o{charts.object.coordinates(r_wo.transpose() * (c.point_w_m - object.position_m))};
    const kinematics::Se3& g_wt{finger.fingertip_pose_w};
    const manipulation::Vec2 alpha_f{charts.fingertip.coordinates(g_wt.rotation.transpose() * (c.point_w_m - g_wt.translation))};
    f.object_contact_rad = {alpha_o(0), alpha_o(1)};
    f.finger_contact_rad = {alpha_f(0), alpha_f(1)};
    const kinematics::Mat3 r_t_lf{charts.fingertip.contact_frame(alpha_f).rotation};
    const kinematics::Vec3 x{r_t_lf.transpose() * (g_wt.rotation.transpose() * c.force_on_object_w_n)};
    f.force_contact_n = {x(0), x(1), x(2)};
  }
}

}  // namespace handrig::rig_loop
