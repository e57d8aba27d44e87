#pragma once
// The plant's truth, one row of plant.csv per plant step, written by whoever runs the plant: the
// emulator process on the bus (`rig emulate --truth`), the in-process run beside signals.csv.
// It is what the rig grades the controller against (docs/run-directory.md "plant.csv"); the
// controller never sees it. Rows are keyed by `sync`, the plant's step count, which signals.csv
// carries too: the readings a control cycle used came from the plant after that many steps.
//
// Frames: W is the palm (spatial) frame. The contact force is the finger's force on the object,
// in W and in the fingertip's contact frame L_f at the true contact point (Montana's chart, the
// frame of the controller's x_i: x, y tangential, z pressing). Contact coordinates are the true
// (u_o, v_o) on the object and (u_f, v_f) on the fingertip.

#include "handrig/rig_record/csv.hpp"
#include "handrig/rig_record/manipulation_signals.hpp"

#include <array>
#include <cstdint>

namespace handrig::rig_record {

struct FingerTruth {
  bool in_contact{false};  ///< the plant has a contact between fingertip and object this step
  std::array<double, 3> contact_point_w_m{kNotMeasured, kNotMeasured, kNotMeasured};
  std::array<double, 3> force_on_object_w_n{0.0, 0.0, 0.0};  ///< the finger's force on the object, W [N]
  std::array<double, 3> force_contact_n{0.0, 0.0, 0.0};      ///< the same in L_f at the true contact [N]
  double depth_m{0.0};                                        ///< interpenetration [m]
  /// The object's surface sliding on the fingertip's at the contact [m/s] (0 without contact).
  double slip_speed_m_s{0.0};
  std::array<double, 2> object_contact_rad{kNotMeasured, kNotMeasured};  ///< true (u_o, v_o)
  std::array<double, 2> finger_contact_rad{kNotMeasured, kNotMeasured};  ///< true (u_f, v_f)
  std::array<double, kJointsPerFinger> joint_position_rad{};
};

struct PlantTruthSample {
  double time_s{0.0};     ///< the plant's time [s]
  std::uint64_t sync{0};  ///< the plant's step count (the SYNC that sampled it)
  ObjectPose object{};    ///< W
  std::array<double, 3> object_velocity_m_s{0.0, 0.0, 0.0};      ///< of its centre, W
  std::array<double, 3> object_angular_velocity_rad_s{0.0, 0.0, 0.0};  ///< W
  std::array<FingerTruth, kFingers> fingers{};
};

/// The plant.csv schema (docs/run-directory.md lists the columns).
const CsvSchema& plant_truth_schema();
/// Packs a sample into a row of plant_truth_schema(). Does not allocate.
void pack(const PlantTruthSample& sample, Row& row) noexcept;
/// The inverse of pack (a row read back from plant.csv).
void unpack(const Row& row, PlantTruthSample& sample) noexcept;

}  // namespace handrig::rig_record
