#include "handrig/rig_run/in_process_runner.hpp"
#include "handrig/rig_run/check.hpp"

#include "single_process_record.hpp"

#include "handrig/rig_record/manipulation_signals.hpp"
#include "handrig/rig_record/run_directory.hpp"
#include "handrig/rig_record/run_recorder.hpp"
#include "handrig/rig_record/summary.hpp"
#include "handrig/rig_loop/run_end.hpp"
#include "handrig/rig_loop/signals.hpp"
#include "handrig/rig_resolve/resolve.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

namespace handrig::rig_run {
namespace {

using nlohmann::json;

/// What the in-process run records in place of the bus counters: there is no bus.
constexpr const char* kBus = "in-process (none): controller and plant in one process, no CAN frames";

json faults_json(const ManipulationExperiment& e) {
  json out = json::array();
  for (const ScheduledFault& f : e.faults) {
    out.push_back({{"type", f.type},
                   {"finger", f.finger},
                   {"at_s", f.at_s},
                   {"effect", "F/T sensor silent (readings stale) and the finger's devices reported lost"}});
  }
  return out;
}

// The recorded loop and the summary, once the run directory exists.
InProcessResult record_in_process(const ManipulationExperiment& e, rig_loop::InProcessRun& run_loop,
                                  const rig_record::RunDirectory& run, std::chrono::system_clock::time_point started,
                                  std::chrono::steady_clock::time_point wall_start) {
  const double period = e.control_period_s;
  rig_loop::ControlLoop& loop = run_loop.loop();
  detail::SingleProcessRecord record(e, run, loop, "run started in process (controller and plant, no bus)");

  // The loop: nothing below allocates until it ends.
  std::size_t next_fault = 0;
  std::array<char, 104> text{};
  while (true) {
    const double t_next = static_cast<double>(run_loop.cycles()) * period;
    while (next_fault < e.faults.size() && e.faults[next_fault].at_s <= t_next + 1e-9) {
      const ScheduledFault& f = e.faults[next_fault];
      run_loop.set_force_sensor_silent(f.finger, true, true);
      std::snprintf(text.data(), text.size(), "ft_lost: F/T sensor silent, devices reported lost");
      // The device as the bus names it (the emulator's ft<finger>, 0-based like faults[].finger).
      std::array<char, 24> source{};
      std::snprintf(source.data(), source.size(), "ft%zu", f.finger);
      loop.record_event(
          rig_record::make_event(t_next, rig_record::EventKind::fault_injected, source.data(), text.data()));
      ++next_fault;
    }
    if (!run_loop.step()) break;
  }

  json done = record.finish("in-process", "plant.csv (the plant stepped in this process)", started, wall_start);
  done["bus"] = kBus;
  done["deadline_rule"] = "in process: a cycle misses its deadline when the controller's step takes longer than "
                          "the control period (cycle_compute_us); the plant's time is simulated";
  done["faults_injected"] = faults_json(e);
  record.write_summary(done);
  record.print_result(done);

  InProcessResult result;
  result.run_directory = run.path();
  result.exit_status = record.record_status();
  if (run_loop.plant_failed()) result.exit_status = 1;
  return result;
}

}  // namespace

InProcessResult run_in_process(const ManipulationExperiment& e, const std::filesystem::path& out) {
  // Set-up before the run directory exists: a grasp or a controller that cannot be built
  // leaves nothing.
  refuse_bus_only_faults(e);
  const rig_loop::InProcessConfig config = rig_resolve::in_process_config(e);
  std::unique_ptr<rig_loop::InProcessRun> loop;
  try {
    loop = std::make_unique<rig_loop::InProcessRun>(config);
  } catch (const std::exception& error) {
    throw ExperimentError(e.source + ": the in-process run cannot be set up: " + error.what());
  }

  const auto started = std::chrono::system_clock::now();
  const auto wall_start = std::chrono::steady_clock::now();
  const rig_record::RunDirectory run = rig_record::RunDirectory::create(out, e.name, "manipulation", started);
  rig_record::write_new_file(run.file("config.yaml"), resolved_yaml(e, to_string(RunMode::in_process)));
  std::printf("rig run: %s (in process) -> %s\n", e.name.c_str(), run.path().c_str());
  std::fflush(stdout);

  try {
    return record_in_process(e, *loop, run, started, wall_start);
  } catch (const std::exception& error) {
    // The run had begun: say in its summary how it ended, then report the error.
    json summary = rig_record::incomplete_summary(e.name, "manipulation", started);
    summary["status"] = "aborted";
    summary["mode"] = "in-process";
    summary["error"] = error.what();
    summary["finished_utc"] = rig_record::utc_iso8601(std::chrono::system_clock::now());
    rig_record::replace_file_atomically(run.file("summary.json"), summary.dump(2) + "\n");
    throw;
  }
}

}  // namespace handrig::rig_run
