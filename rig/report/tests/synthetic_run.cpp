// Writes a synthetic manipulation run directory (signals.csv in the manipulation schema, events,
// summary.json, and the plant's truth in plant.csv) through the record library, the way the
// runners do, for the report tests:
// `synthetic_run OUT lift|regrasp [incomplete]` prints the run directory ("incomplete": the
// final summary is not written, as after a kill). The signals are made-up smooth
// curves, not a simulation: desired normal forces ramping to 5 N with a measured force lagging
// them, the object rising 100 mm in 2 s with a 0.5 mm lag (the estimate) and a 0.3 mm lag (the
// truth), true contact forces between desired and measured, and for the regrasp contact
// coordinates moving to the symmetric grasp.
#include "handrig/rig_record/manipulation_signals.hpp"
#include "handrig/rig_record/plant_truth.hpp"
#include "handrig/rig_record/run_recorder.hpp"
#include "handrig/rig_record/summary.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

using namespace handrig::rig_record;

int main(int argc, char** argv) {
  if (argc < 3 || argc > 4 || (std::string(argv[2]) != "lift" && std::string(argv[2]) != "regrasp") ||
      (argc == 4 && std::string(argv[3]) != "incomplete")) {
    std::fprintf(stderr, "usage: synthetic_run OUT lift|regrasp [incomplete]\n");
    return 2;
  }
  const bool regrasp = std::string(argv[2]) == "regrasp";
  const std::string name = regrasp ? "synthetic-regrasp" : "synthetic-lift";
  const auto start = std::chrono::system_clock::now();
  const RunDirectory run = RunDirectory::create(argv[1], name, "manipulation", start);
  write_new_file(run.file("config.yaml"), "experiment: " + name + "\nkind: manipulation\nsynthetic: true\n");
  constexpr std::size_t kCycles = 2000;
  RunRecorder recorder(run, "signals.csv", manipulation_schema(),
                       RecorderOptions{.row_capacity = kCycles + 16});
  RunRecorder truth_recorder(run.file("plant.csv"), {}, plant_truth_schema(), RecorderOptions{.row_capacity = kCycles + 16});
  PlantTruthSample truth;
  ManipulationSummary summary(kCycles);
  recorder.push(make_event(0.0, EventKind::state_change, "controller", "inactive -> active"));
  ManipulationSample s;
  Row row;
  for (std::size_t k = 0; k < kCycles; ++k) {
    const double t = 0.001 * static_cast<double>(k);
    s.time_s = t;
    s.cycle = k;
    for (std::size_t f = 0; f < 3; ++f) {
      FingerSignals& finger = s.fingers[f];
      const double desired = 5.0 * (1.0 - std::exp(-t / 0.2)) + 0.2 * static_cast<double>(f);
      const double lagged =
          5.0 * (1.0 - std::exp(-std::max(t - 0.02, 0.0) / 0.2)) + 0.2 * static_cast<double>(f);
      finger.force_desired_n = {-1.96, 0.0, desired};
      finger.force_measured_n = {-1.96 + 0.05 * std::sin(10 * t), 0.0, lagged};
      const double v0 = (std::array{151.8, -94.5, 34.5})[f] * std::numbers::pi / 180.0;
      const double v1 = (std::array{120.0, 0.0, -120.0})[f] * std::numbers::pi / 180.0;
      const double blend = regrasp ? std::min(t / 1.5, 1.0) : 0.0;
      finger.object_contact_desired_rad = {0.0, v0 + blend * (v1 - v0)};
      finger.object_contact_rad = {0.002 * std::sin(5 * t), v0 + std::max(blend - 0.01, 0.0) * (v1 - v0)};
      finger.finger_contact_desired_rad = {0.0, 0.3 * blend};
      finger.finger_contact_rad = {0.001, 0.3 * std::max(blend - 0.01, 0.0)};
      finger.contact_angle_desired_rad = 0.0;
      finger.contact_angle_rad = 0.001;
      if (!regrasp) {  // the lift does not track contact coordinates
        finger.object_contact_desired_rad = {kNotMeasured, kNotMeasured};
      }
      for (std::size_t j = 0; j < 6; ++j) {
        finger.joint_position_desired_rad[j] = 0.1 * static_cast<double>(j) + 0.05 * t;
        finger.joint_position_rad[j] = 0.1 * static_cast<double>(j) + 0.05 * t - 1e-4;
      }
    }
    s.object_desired.position_m = {0.0, 0.0, 0.05 * t};
    s.object_estimate.position_m = {0.0, 0.0, 0.05 * t - 0.0005 * (1.0 - std::exp(-t / 0.1))};
    s.object_desired.orientation_wxyz = {1, 0, 0, 0};
    s.object_estimate.orientation_wxyz = {1, 0, 0, 0};
    s.sync = k;
    truth.sync = k;
    truth.time_s = t;
    truth.object.position_m = {0.0, 0.0, 0.05 * t - 0.0003 * (1.0 - std::exp(-t / 0.1))};
    truth.object.orientation_wxyz = {1, 0, 0, 0};
    for (std::size_t f = 0; f < 3; ++f) {
      truth.fingers[f].in_contact = true;
      truth.fingers[f].force_contact_n = {s.fingers[f].force_desired_n[0], 0.0,
                                          0.5 * (s.fingers[f].force_desired_n[2] + s.fingers[f].force_measured_n[2])};
    }
    s.gfo_solve_time_us = 1.5 + 0.5 * static_cast<double>(k % 10) / 10.0;
    s.gfo_iterations = 1 + static_cast<int>(k % 3);
    s.gfo_status = handrig::gfo::SolveStatus::optimal;
    s.cycle_compute_us = 40.0;
    s.deadline_missed = k == 1234;
    pack(s, row);
    recorder.push(row);
    pack(truth, row);
    truth_recorder.push(row);
    summary.add(s, &truth);
  }
  recorder.push(make_event(1.234, EventKind::fault, "controller", "deadline missed"));
  const RecorderStats stats = recorder.finish();
  (void)truth_recorder.finish();
  if (argc == 4) {  // as a run killed before its end: the summary stays incomplete
    std::printf("%s\n", run.path().c_str());
    return 0;
  }
  nlohmann::json done = incomplete_summary(name, "manipulation", start);
  done["status"] = "completed";
  done["finished_utc"] = utc_iso8601(std::chrono::system_clock::now());
  done["duration_s"] = 0.001 * static_cast<double>(kCycles);
  done["synthetic"] = true;
  done.update(summary.metrics_json(regrasp ? "dual-newton" : "newton-recursive"));
  const BusCounters bus[] = {{"vcan0", 12000, 0, 0}, {"vcan1", 6000, 1, 2}};
  done["bus"] = bus_json(bus);
  done["faults_injected"] = nlohmann::json::array();
  done["record"] = {{"rows_written", stats.rows_written}, {"rows_dropped", stats.rows_dropped}};
  replace_file_atomically(run.file("summary.json"), done.dump(2) + "\n");
  std::printf("%s\n", run.path().c_str());
  return stats.rows_dropped == 0 ? 0 : 1;
}
