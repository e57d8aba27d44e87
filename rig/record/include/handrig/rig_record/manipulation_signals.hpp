#pragma once
// The signals of a manipulation experiment (paper-lift, paper-regrasp), one row of signals.csv
// per control cycle, for the paper's three 6-joint fingers. The controller fills a
// ManipulationSample each cycle and pushes pack(sample) into the RunRecorder; fields it does
// not know stay NaN and are written as `nan`. docs/run-directory.md lists the columns.
//
// Frames: contact forces are x_i, the components in contact frame i, [t1 t2 n] (the paper's
// f_x, f_y, f_z: z is the normal, pointing into the object). Contact coordinates are Montana's:
// (u, v) on the object's surface and on the fingertip's, and the contact angle psi. The object's
// pose is in the palm (spatial) frame: position [m], orientation a unit quaternion (w, x, y, z).

#include "handrig/gfo/solver.hpp"
#include "handrig/rig_record/csv.hpp"

#include <array>
#include <cstdint>
#include <limits>

namespace handrig::rig_record {

inline constexpr int kFingers = 3;
inline constexpr int kJointsPerFinger = 6;
inline constexpr double kNotMeasured = std::numeric_limits<double>::quiet_NaN();

struct FingerSignals {
  /// Desired contact force x_i^d from the optimizer, contact frame (t1, t2, n) [N].
  std::array<double, 3> force_desired_n{kNotMeasured, kNotMeasured, kNotMeasured};
  /// Measured contact force x_i (fingertip force/torque sensor), contact frame [N].
  std::array<double, 3> force_measured_n{kNotMeasured, kNotMeasured, kNotMeasured};
  /// Contact coordinates on the object (u_o, v_o), desired and actual [rad].
  std::array<double, 2> object_contact_desired_rad{kNotMeasured, kNotMeasured};
  std::array<double, 2> object_contact_rad{kNotMeasured, kNotMeasured};
  /// Contact coordinates on the fingertip (u_f, v_f), desired and actual (tactile sensor) [rad].
  std::array<double, 2> finger_contact_desired_rad{kNotMeasured, kNotMeasured};
  std::array<double, 2> finger_contact_rad{kNotMeasured, kNotMeasured};
  /// Contact angle psi, desired and actual [rad].
  double contact_angle_desired_rad{kNotMeasured};
  double contact_angle_rad{kNotMeasured};
  /// Joint positions, commanded and measured [rad], joints 1..6 from the base.
  std::array<double, kJointsPerFinger> joint_position_desired_rad{};
  std::array<double, kJointsPerFinger> joint_position_rad{};
  FingerSignals() {
    joint_position_desired_rad.fill(kNotMeasured);
    joint_position_rad.fill(kNotMeasured);
  }
};

struct ObjectPose {
  std::array<double, 3> position_m{kNotMeasured, kNotMeasured, kNotMeasured};  ///< palm frame [m]
  std::array<double, 4> orientation_wxyz{kNotMeasured, kNotMeasured, kNotMeasured, kNotMeasured};
};

struct ManipulationSample {
  double time_s{0.0};      ///< since the start of the run [s] (lockstep time in lockstep runs)
  std::uint64_t cycle{0};  ///< control cycle index from 0
  /// The plant step whose readings the cycle used: the key of plant.csv's rows (on the bus the
  /// SYNC number, in process the plant's step count).
  std::uint64_t sync{0};
  std::array<FingerSignals, kFingers> fingers{};
  ObjectPose object_desired{};
  ObjectPose object_estimate{};  ///< the controller's estimate (the truth is plant.csv's)
  double gfo_solve_time_us{kNotMeasured};  ///< wall time of this cycle's solve [us]
  int gfo_iterations{0};
  gfo::SolveStatus gfo_status{gfo::SolveStatus::optimal};
  double cycle_compute_us{kNotMeasured};  ///< the cycle's computation, receive to send [us]
  bool deadline_missed{false};            ///< the cycle's commands went out after its deadline
};

/// The signals.csv schema (106 columns, in the order documented in docs/run-directory.md).
const CsvSchema& manipulation_schema();

/// Packs a sample into a row of manipulation_schema(). Does not allocate.
void pack(const ManipulationSample& sample, Row& row) noexcept;
/// The inverse of pack (a row read back from signals.csv).
void unpack(const Row& row, ManipulationSample& sample) noexcept;

}  // namespace handrig::rig_record
