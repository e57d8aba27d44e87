#pragma once
// The one control loop of the rig, for every hand (grasp_controller::HandInterface): `rig control` (the
// hand on the bus, bus_hand::BusHand), `rig run --in-process` (the plant in process,
// PlantHand) and the tests of both. One cycle:
//
//   read      hand.read(now, inputs): the cycle's readings (HandRead: ready, complete, sync)
//   step      GraspController::step(inputs), once the hand is ready
//   write     hand.write(now, record): the cycle's commands
//   record    the signals.csv row (and, where the loop sees the plant, the plant.csv row), the
//             controller's phase changes and its fault as events, the run's summary metrics
//   end       the end-of-run rule (EndRule), the one rule of every loop
//
// Nothing in cycle() allocates or throws. The run's summary.json has one schema from here
// (summary_json); each runner adds what only it knows (the bus's counters, the truth's source).

#include "handrig/grasp_controller/grasp_controller.hpp"
#include "handrig/grasp_controller/hand_interface.hpp"
#include "handrig/rig_record/manipulation_signals.hpp"
#include "handrig/rig_record/plant_truth.hpp"
#include "handrig/rig_record/run_recorder.hpp"
#include "handrig/rig_record/summary.hpp"
#include "handrig/rig_loop/run_end.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdint>
#include <string>

namespace handrig::rig_loop {

/// Where a loop sees the plant's truth (in process, the plant itself; on the bus nowhere: the
/// bus runner joins the emulator's plant.csv afterwards).
class TruthSource {
 public:
  TruthSource() = default;
  TruthSource(const TruthSource&) = delete;
  TruthSource& operator=(const TruthSource&) = delete;
  virtual ~TruthSource() = default;
  /// The plant's state after `sync` steps as a plant.csv row (null: not known). Called after
  /// read() in the same cycle; must not allocate.
  virtual const rig_record::PlantTruthSample* truth(std::uint64_t sync) noexcept = 0;
};

/// Where a loop writes its record. Not owned; null members are not written.
struct LoopRecord {
  /// signals.csv and events.jsonl.
  rig_record::RunRecorder* signals{nullptr};
  /// plant.csv (only with a TruthSource).
  rig_record::RunRecorder* truth{nullptr};
  /// A full ring: wait for the writer (simulated time, no deadline at stake: nothing is lost),
  /// or drop and count (real time and the bus: the cycle must not wait).
  bool wait_when_full{false};
};

struct ControlLoopConfig {
  EndRuleConfig end{};
  /// A cycle whose read-to-write computation (step and write) takes longer misses its deadline
  /// [us]; 0: no deadline (lockstep on the bus, where each cycle waits for its frames).
  double deadline_us{0.0};
  /// Sizes the summary's buffers: the cycles the run may take.
  std::uint64_t planned_cycles{1};
  /// End after this many cycles (0: no limit), as `rig control --cycles`.
  std::uint64_t max_cycles{0};
};

class ControlLoop {
 public:
  /// `hand`, `controller`, `truth` (may be null) and the record's recorders are not owned and
  /// must outlive the loop. Throws std::invalid_argument naming a bad field.
  ControlLoop(const ControlLoopConfig& config, grasp_controller::HandInterface& hand, grasp_controller::GraspController& controller,
              const LoopRecord& record = {}, TruthSource* truth = nullptr);
  ControlLoop(const ControlLoop&) = delete;
  ControlLoop& operator=(const ControlLoop&) = delete;

  /// Where the record goes, set before the first cycle (a runner that builds the loop before
  /// its run directory exists). Throws std::logic_error once the loop has run, or for a plant.csv
  /// recorder without a TruthSource.
  void set_record(const LoopRecord& record);
  /// hand.start(now): `now` is the controller clock's zero.
  void start(std::chrono::microseconds now) noexcept;
  /// One cycle at `now` [us, the loop's time base]. Returns false once the run is over: by the
  /// end rule, the cycle limit, the time limit in cycles the controller did not step, or the
  /// hand's failure (then the cycle has no new record).
  bool cycle(std::chrono::microseconds now) noexcept;
  /// An event of the runner's own (the start, a fault it injects) into events.jsonl, by the
  /// record's rule for a full ring (LoopRecord::wait_when_full). Nothing without a recorder.
  void record_event(const rig_record::Event& event) noexcept;
  /// Ends the run from outside (a signal): EndRule::stop.
  void stop(const char* reason) noexcept { end_.stop(reason); }

  /// The controller stepped in the last cycle.
  [[nodiscard]] bool stepped() const noexcept { return record_ != nullptr; }
  /// The last stepped cycle's record (a default one, phase bring_up, before the first).
  [[nodiscard]] const grasp_controller::CycleRecord& record() const noexcept;
  /// The last stepped cycle's record, or null before the first.
  [[nodiscard]] const grasp_controller::CycleRecord* last_record() const noexcept { return last_; }
  [[nodiscard]] const grasp_controller::ControllerInputs& inputs() const noexcept { return inputs_; }
  [[nodiscard]] const grasp_controller::HandRead& last_read() const noexcept { return read_; }
  [[nodiscard]] const EndRule& end_rule() const noexcept { return end_; }
  [[nodiscard]] const rig_record::ManipulationSummary& summary() const noexcept { return summary_; }
  [[nodiscard]] const grasp_controller::GraspController& controller() const noexcept { return controller_; }
  /// Cycles run so far (read() calls).
  [[nodiscard]] std::uint64_t cycles() const noexcept { return cycles_; }
  /// The last cycle's step and write [us of wall time].
  [[nodiscard]] double last_compute_us() const noexcept { return compute_us_; }
  /// The truth at the end, where the loop saw it (TruthSource).
  [[nodiscard]] EndTruth end_truth() const noexcept;

  /// The part of summary.json every loop writes alike: the metrics (rig_record::ManipulationSummary),
  /// the end (end_summary), the controller's counters and `record` (of `signals_stats`). Not
  /// const: the metrics sort their samples for the percentiles.
  [[nodiscard]] nlohmann::json summary_json(const std::string& algorithm,
                                            const rig_record::RecorderStats& signals_stats);

 private:
  template <typename Entry>
  void push(rig_record::RunRecorder* recorder, const Entry& entry) noexcept;
  void record_cycle(const grasp_controller::CycleRecord& rec) noexcept;

  ControlLoopConfig config_{};
  grasp_controller::HandInterface& hand_;
  grasp_controller::GraspController& controller_;
  LoopRecord record_sinks_{};
  TruthSource* truth_{nullptr};
  EndRule end_;
  rig_record::ManipulationSummary summary_;
  grasp_controller::ControllerInputs inputs_{};
  grasp_controller::HandRead read_{};
  const grasp_controller::CycleRecord* record_{nullptr};
  const grasp_controller::CycleRecord* last_{nullptr};
  grasp_controller::CycleRecord idle_record_{};
  rig_record::ManipulationSample sample_{};
  rig_record::Row row_{};
  grasp_controller::Phase phase_{grasp_controller::Phase::bring_up};
  std::uint64_t cycles_{0};
  std::uint64_t stepped_cycles_{0};
  double compute_us_{0.0};
  bool truth_seen_{false};
  kinematics::Vec3 last_object_position_m_{kinematics::Vec3::Zero()};
  double object_z_at_fault_m_{0.0};
  bool fault_recorded_{false};
};

}  // namespace handrig::rig_loop
