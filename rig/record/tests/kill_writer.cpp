// A stand-in for the controller's loop, for kill_test: records manipulation samples into a new
// run directory under argv[1] until killed (or, with argv[2] = N, for N cycles, then it finishes
// the run properly). Prints the run directory's path on stdout first.
#include "handrig/rig_record/manipulation_signals.hpp"
#include "handrig/rig_record/run_recorder.hpp"
#include "handrig/rig_record/summary.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

using namespace handrig::rig_record;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: kill_writer OUT [CYCLES]\n");
    return 2;
  }
  const long cycles = argc > 2 ? std::strtol(argv[2], nullptr, 10) : -1;
  const auto start = std::chrono::system_clock::now();
  const RunDirectory run = RunDirectory::create(argv[1], "kill-test", "manipulation", start);
  RunRecorder recorder(run, "signals.csv", manipulation_schema(),
                       RecorderOptions{.row_capacity = 4096, .drain_period = std::chrono::milliseconds(2)});
  ManipulationSummary summary(cycles > 0 ? static_cast<std::size_t>(cycles) : 0);
  std::printf("%s\n", run.path().c_str());
  std::fflush(stdout);
  ManipulationSample sample;
  Row row;
  for (long k = 0; cycles < 0 || k < cycles; ++k) {
    const double t = 0.001 * static_cast<double>(k);
    sample.time_s = t;
    sample.cycle = static_cast<std::uint64_t>(k);
    for (std::size_t f = 0; f < 3; ++f) {
      // Numbers of varying length, so that lines vary in length and cross page boundaries.
      sample.fingers[f].force_desired_n = {std::sin(t + static_cast<double>(f)), 0.0, 5.0 + std::cos(3 * t)};
      sample.fingers[f].force_measured_n = {std::sin(t), 1e-3 * static_cast<double>(k % 7), 5.0};
      for (std::size_t j = 0; j < 6; ++j)
        sample.fingers[f].joint_position_rad[j] = 0.1 * static_cast<double>(j) + t;
    }
    sample.object_desired.position_m = {0, 0, 0.01 * t};
    sample.object_estimate.position_m = {0, 0, 0.01 * t - 1e-4};
    sample.gfo_solve_time_us = 2.0 + static_cast<double>(k % 5);
    pack(sample, row);
    recorder.push(row);
    summary.add(sample, nullptr);
    if (k % 50 == 0) {
      recorder.push(
          make_event(t, EventKind::state_change, "controller", "cycle " + std::to_string(k) + " \"quoted\""));
    }
    std::this_thread::sleep_for(std::chrono::microseconds(50));
  }
  const RecorderStats stats = recorder.finish();
  nlohmann::json done = incomplete_summary("kill-test", "manipulation", start);
  done["status"] = "completed";
  done.update(summary.metrics_json("newton-recursive"));
  done["rows_written"] = stats.rows_written;
  replace_file_atomically(run.file("summary.json"), done.dump(2) + "\n");
  return 0;
}
