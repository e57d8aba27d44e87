#include "handrig/rig_record/plant_truth.hpp"

#include <string>
#include <vector>

namespace handrig::rig_record {
namespace {

constexpr const char* kAxes[3] = {"x", "y", "z"};

CsvSchema build_schema() {
  std::vector<Column> c;
  auto add = [&c](std::string name, std::string description) {
    c.push_back(Column{std::move(name), {}, std::move(description)});
  };
  add("time_s", "the plant's time [s]");
  add("sync", "the plant's step count: the SYNC whose readings showed this state (signals.csv's sync)");
  for (const char* axis : kAxes) add(std::string("object_") + axis + "_m", "true object position, W [m]");
  for (const char* q : {"qw", "qx", "qy", "qz"})
    add(std::string("object_") + q, "true object orientation, unit quaternion (w, x, y, z), W");
  for (const char* axis : kAxes) add(std::string("object_v") + axis + "_m_s", "true velocity of the object's centre, W [m/s]");
  for (const char* axis : kAxes) add(std::string("object_w") + axis + "_rad_s", "true angular velocity of the object, W [rad/s]");
  for (int f = 1; f <= kFingers; ++f) {
    const std::string p = "finger" + std::to_string(f) + "_";
    add(p + "in_contact", "1 if the fingertip touches the object in the plant, else 0");
    for (const char* axis : kAxes) add(p + "contact_" + axis + "_m", "true contact point, W [m] (nan without contact)");
    for (const char* axis : kAxes)
      add(p + "force_w_" + axis + "_n", "true force of the finger on the object, W [N]");
    for (const char* axis : kAxes)
      add(p + "force_" + axis + "_n",
          std::string("true force of the finger on the object, contact frame L_f at the true contact, ") + axis +
              " (z: pressing) [N]");
    add(p + "depth_m", "interpenetration of fingertip and object [m]");
    add(p + "slip_m_s", "slip speed: the object's surface sliding on the fingertip's at the contact, tangential [m/s]");
    add(p + "object_u_rad", "true contact coordinate u_o on the object [rad]");
    add(p + "object_v_rad", "true contact coordinate v_o on the object [rad]");
    add(p + "finger_u_rad", "true contact coordinate u_f on the fingertip [rad]");
    add(p + "finger_v_rad", "true contact coordinate v_f on the fingertip [rad]");
    for (int j = 1; j <= kJointsPerFinger; ++j) add(p + "q" + std::to_string(j) + "_rad", "true joint position [rad]");
  }
  return CsvSchema(std::move(c));
}

}  // namespace

const CsvSchema& plant_truth_schema() {
  static const CsvSchema schema = build_schema();
  return schema;
}

void pack(const PlantTruthSample& s, Row& row) noexcept {
  std::size_t i = 0;
  auto put = [&row, &i](double value) { row.values[i++] = value; };
  put(s.time_s);
  put(static_cast<double>(s.sync));
  for (const double v : s.object.position_m) put(v);
  for (const double v : s.object.orientation_wxyz) put(v);
  for (const double v : s.object_velocity_m_s) put(v);
  for (const double v : s.object_angular_velocity_rad_s) put(v);
  for (const FingerTruth& f : s.fingers) {
    put(f.in_contact ? 1.0 : 0.0);
    for (const double v : f.contact_point_w_m) put(v);
    for (const double v : f.force_on_object_w_n) put(v);
    for (const double v : f.force_contact_n) put(v);
    put(f.depth_m);
    put(f.slip_speed_m_s);
    for (const double v : f.object_contact_rad) put(v);
    for (const double v : f.finger_contact_rad) put(v);
    for (const double v : f.joint_position_rad) put(v);
  }
}

void unpack(const Row& row, PlantTruthSample& s) noexcept {
  std::size_t i = 0;
  auto get = [&row, &i]() { return row.values[i++]; };
  s.time_s = get();
  s.sync = row_count(get());
  for (double& v : s.object.position_m) v = get();
  for (double& v : s.object.orientation_wxyz) v = get();
  for (double& v : s.object_velocity_m_s) v = get();
  for (double& v : s.object_angular_velocity_rad_s) v = get();
  for (FingerTruth& f : s.fingers) {
    f.in_contact = get() != 0.0;
    for (double& v : f.contact_point_w_m) v = get();
    for (double& v : f.force_on_object_w_n) v = get();
    for (double& v : f.force_contact_n) v = get();
    f.depth_m = get();
    f.slip_speed_m_s = get();
    for (double& v : f.object_contact_rad) v = get();
    for (double& v : f.finger_contact_rad) v = get();
    for (double& v : f.joint_position_rad) v = get();
  }
}

}  // namespace handrig::rig_record
