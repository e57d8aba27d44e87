#include "handrig/rig_record/manipulation_signals.hpp"

#include <algorithm>
#include <string>
#include <vector>

namespace handrig::rig_record {

namespace {

std::vector<std::string> status_labels() {
  // In the enum's order, so that the row value static_cast<double>(status) indexes them.
  return {std::string(gfo::to_string(gfo::SolveStatus::optimal)),
          std::string(gfo::to_string(gfo::SolveStatus::infeasible)),
          std::string(gfo::to_string(gfo::SolveStatus::max_iterations)),
          std::string(gfo::to_string(gfo::SolveStatus::invalid_input)),
          std::string(gfo::to_string(gfo::SolveStatus::numerical_failure))};
}

CsvSchema build_schema() {
  std::vector<Column> c;
  auto add = [&c](std::string name, std::string description, std::vector<std::string> labels = {}) {
    c.push_back(Column{std::move(name), std::move(labels), std::move(description)});
  };
  add("time_s", "time since the start of the run [s]");
  add("cycle", "control cycle index from 0");
  add("sync", "the plant step whose readings the cycle used (plant.csv's sync)");
  static constexpr const char* kAxes[3] = {"x", "y", "z"};
  for (int f = 1; f <= kFingers; ++f) {
    const std::string p = "finger" + std::to_string(f) + "_";
    for (const char* axis : kAxes) {
      add(p + "force_desired_" + axis + "_n",
          std::string("desired contact force x_i^d, contact-frame ") + axis + " (z: normal) [N]");
    }
    for (const char* axis : kAxes) {
      add(p + "force_" + axis + "_n",
          std::string("measured contact force x_i, contact-frame ") + axis + " [N]");
    }
    add(p + "object_u_desired_rad", "desired contact coordinate u_o on the object [rad]");
    add(p + "object_v_desired_rad", "desired contact coordinate v_o on the object [rad]");
    add(p + "object_u_rad", "actual contact coordinate u_o on the object [rad]");
    add(p + "object_v_rad", "actual contact coordinate v_o on the object [rad]");
    add(p + "finger_u_desired_rad", "desired contact coordinate u_f on the fingertip [rad]");
    add(p + "finger_v_desired_rad", "desired contact coordinate v_f on the fingertip [rad]");
    add(p + "finger_u_rad", "actual (tactile) contact coordinate u_f on the fingertip [rad]");
    add(p + "finger_v_rad", "actual (tactile) contact coordinate v_f on the fingertip [rad]");
    add(p + "psi_desired_rad", "desired contact angle psi [rad]");
    add(p + "psi_rad", "actual contact angle psi [rad]");
    for (int j = 1; j <= kJointsPerFinger; ++j) {
      add(p + "q" + std::to_string(j) + "_desired_rad", "commanded joint position [rad]");
    }
    for (int j = 1; j <= kJointsPerFinger; ++j) {
      add(p + "q" + std::to_string(j) + "_rad", "measured joint position [rad]");
    }
  }
  for (const char* which : {"desired", "estimate"}) {
    const std::string p = std::string("object_") + which + "_";
    const std::string what = which == std::string("desired") ? "desired" : "the controller's estimate of the";
    for (const char* axis : kAxes)
      add(p + axis + "_m", what + " object position, palm frame [m]");
    for (const char* q : {"qw", "qx", "qy", "qz"}) {
      add(p + q, what + " object orientation, unit quaternion (w, x, y, z), palm frame");
    }
  }
  add("gfo_solve_time_us", "wall time of the cycle's optimizer solve [us]");
  add("gfo_iterations", "iterations of the cycle's solve");
  add("gfo_status", "the solve's status", status_labels());
  add("cycle_compute_us", "the cycle's computation time, receive to send [us]");
  add("deadline_missed", "1 if the cycle's commands went out after its deadline, else 0");
  return CsvSchema(std::move(c));
}

}  // namespace

const CsvSchema& manipulation_schema() {
  static const CsvSchema schema = build_schema();
  return schema;
}

void pack(const ManipulationSample& s, Row& row) noexcept {
  std::size_t i = 0;
  auto put = [&row, &i](double value) { row.values[i++] = value; };
  put(s.time_s);
  put(static_cast<double>(s.cycle));
  put(static_cast<double>(s.sync));
  for (const FingerSignals& f : s.fingers) {
    for (const double v : f.force_desired_n) put(v);
    for (const double v : f.force_measured_n) put(v);
    for (const double v : f.object_contact_desired_rad) put(v);
    for (const double v : f.object_contact_rad) put(v);
    for (const double v : f.finger_contact_desired_rad) put(v);
    for (const double v : f.finger_contact_rad) put(v);
    put(f.contact_angle_desired_rad);
    put(f.contact_angle_rad);
    for (const double v : f.joint_position_desired_rad) put(v);
    for (const double v : f.joint_position_rad) put(v);
  }
  for (const ObjectPose* pose : {&s.object_desired, &s.object_estimate}) {
    for (const double v : pose->position_m) put(v);
    for (const double v : pose->orientation_wxyz) put(v);
  }
  put(s.gfo_solve_time_us);
  put(static_cast<double>(s.gfo_iterations));
  put(static_cast<double>(static_cast<int>(s.gfo_status)));
  put(s.cycle_compute_us);
  put(s.deadline_missed ? 1.0 : 0.0);
}

void unpack(const Row& row, ManipulationSample& s) noexcept {
  std::size_t i = 0;
  auto get = [&row, &i]() { return row.values[i++]; };
  s.time_s = get();
  s.cycle = row_count(get());
  s.sync = row_count(get());
  for (FingerSignals& f : s.fingers) {
    for (double& v : f.force_desired_n) v = get();
    for (double& v : f.force_measured_n) v = get();
    for (double& v : f.object_contact_desired_rad) v = get();
    for (double& v : f.object_contact_rad) v = get();
    for (double& v : f.finger_contact_desired_rad) v = get();
    for (double& v : f.finger_contact_rad) v = get();
    f.contact_angle_desired_rad = get();
    f.contact_angle_rad = get();
    for (double& v : f.joint_position_desired_rad) v = get();
    for (double& v : f.joint_position_rad) v = get();
  }
  for (ObjectPose* pose : {&s.object_desired, &s.object_estimate}) {
    for (double& v : pose->position_m) v = get();
    for (double& v : pose->orientation_wxyz) v = get();
  }
  s.gfo_solve_time_us = get();
  s.gfo_iterations = static_cast<int>(std::min<std::uint64_t>(row_count(get()), std::uint64_t{1} << 30));
  // A status outside the labels (a damaged file) reads as numerical_failure: an answer not certified.
  constexpr auto kLast = static_cast<std::uint64_t>(gfo::SolveStatus::numerical_failure);
  s.gfo_status = static_cast<gfo::SolveStatus>(std::min(row_count(get(), kLast), kLast));
  s.cycle_compute_us = get();
  s.deadline_missed = get() != 0.0;
}

}  // namespace handrig::rig_record
