#include "handrig/rig_loop/signals.hpp"

#include <Eigen/Geometry>

namespace handrig::rig_loop {
namespace {

void set_pose(const kin::Se3& pose, record::ObjectPose& out) noexcept {
  for (int j{0}; j < 3; ++j) out.position_m[static_cast<std::size_t>(j)] = pose.translation(j);
  const Eigen::Quaterniond q{pose.rotation};
  out.orientation_wxyz = {q.w(), q.x(), q.y(), q.z()};
}

}  // namespace

void fill_sample(const control::CycleRecord& rec, std::uint64_t cycle, record::ManipulationSample& s) noexcept {
  s.time_s = rec.time_s;
  s.cycle = cycle;
  for (std::size_t i{0}; i < control::kFingers; ++i) {
    record::FingerSignals& f{s.fingers[i]};
    for (std::size_t j{0}; j < 3; ++j) {
      const auto row{static_cast<Eigen::Index>(j)};
      f.force_desired_n[j] = rec.x_desired[i](row);
      // An F/T reading the controller did not use is not a measurement of this cycle.
      f.force_measured_n[j] = rec.force_reading_used[i] ? rec.x_measured[i](row) : record::kNotMeasured;
    }
    const manip::ContactCoordinates& eta{rec.eta[i]};
    const manip::ContactCoordinates& want{rec.eta_desired[i]};
    f.object_contact_rad = {eta.alpha_o(0), eta.alpha_o(1)};
    f.object_contact_desired_rad = {want.alpha_o(0), want.alpha_o(1)};
    f.finger_contact_rad = {eta.alpha_f(0), eta.alpha_f(1)};
    f.finger_contact_desired_rad = {want.alpha_f(0), want.alpha_f(1)};
    f.contact_angle_rad = eta.psi_rad;
    f.contact_angle_desired_rad = want.psi_rad;
    const control::FingerCommandOut& cmd{rec.commands[i]};
    for (std::size_t j{0}; j < static_cast<std::size_t>(hand::kFingerJoints); ++j) {
      const auto row{static_cast<Eigen::Index>(j)};
      f.joint_position_rad[j] = rec.q_rad[i](row);
      f.joint_position_desired_rad[j] = cmd.send ? cmd.position_rad(row) : record::kNotMeasured;
    }
  }
  set_pose(rec.object_desired_w, s.object_desired);
  set_pose(rec.object_estimated_w, s.object_actual);
  s.gfo_solve_time_us = rec.solved_this_cycle ? rec.solve_time_us : record::kNotMeasured;
  s.gfo_iterations = rec.solve_iterations;
  s.gfo_status = rec.solve_status;
}

void fill_plant_truth(const plant::HandState& truth, record::ManipulationSample& s) noexcept {
  for (std::size_t j{0}; j < 3; ++j) s.object_actual.position_m[j] = truth.object.position_m(static_cast<Eigen::Index>(j));
  const Eigen::Quaterniond& q{truth.object.orientation};
  s.object_actual.orientation_wxyz = {q.w(), q.x(), q.y(), q.z()};
}

}  // namespace handrig::rig_loop
