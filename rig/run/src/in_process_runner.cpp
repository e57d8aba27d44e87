#include "handrig/rig_run/in_process_runner.hpp"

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
  const auto planned = static_cast<std::size_t>(std::ceil(e.max_duration_s / period)) + 2;
  rig_record::RecorderOptions options;
  options.row_capacity = std::min<std::size_t>(planned, std::size_t{1} << 14);
  rig_record::RunRecorder recorder(run, "signals.csv", rig_record::manipulation_schema(), options);
  // The plant's truth beside the controller's record, as the emulator writes it on the bus.
  rig_record::RunRecorder truth_recorder(run.file("plant.csv"), {}, rig_record::plant_truth_schema(), options);
  // In-process time is simulated: a full ring makes the loop wait for the writer (no row lost,
  // no deadline at stake).
  rig_loop::ControlLoop& loop = run_loop.loop();
  loop.set_record(rig_loop::LoopRecord{.signals = &recorder, .truth = &truth_recorder, .wait_when_full = true});
  loop.record_event(rig_record::make_event(0.0, rig_record::EventKind::info, "rig",
                                           "run started in process (controller and plant, no bus)"));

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

  // The end, by the rule the loop applied (rig_loop::EndRule), summarized as on the bus.
  const bool plant_failed = run_loop.plant_failed();
  const grasp_controller::CycleRecord* last = loop.last_record();
  const json end = rig_loop::end_summary(loop.end_rule(), last, loop.end_truth());
  const std::string status = end["status"].get<std::string>();
  const std::string why = end.value("reason", std::string{});
  recorder.push(rig_record::make_event(last != nullptr ? last->time_s : 0.0, rig_record::EventKind::info, "rig",
                                   "run ended: " + status + (why.empty() ? "" : ": " + why)));
  const rig_record::RecorderStats stats = recorder.finish();
  const rig_record::RecorderStats truth_stats = truth_recorder.finish();

  json done = rig_record::incomplete_summary(e.name, "manipulation", started);
  done["finished_utc"] = rig_record::utc_iso8601(std::chrono::system_clock::now());
  done["duration_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  done["mode"] = "in-process";
  done.update(loop.summary_json(e.algorithm, stats));
  done["truth"]["source"] = "plant.csv (the plant stepped in this process)";
  done["truth"]["rows_written"] = truth_stats.rows_written;
  done["simulated_s"] = last != nullptr ? last->time_s + period : 0.0;
  done["bus"] = kBus;
  done["deadline_rule"] = "in process: a cycle misses its deadline when the controller's step takes longer than "
                          "the control period (cycle_compute_us); the plant's time is simulated";
  done["faults_injected"] = faults_json(e);
  done["contact_plan"] = e.regrasp ? "regrasp" : "hold";
  rig_record::replace_file_atomically(run.file("summary.json"), done.dump(2) + "\n");

  const json& force = done["force_tracking_error_n"];
  const json& position = done["object_position_error_mm"];
  const json& estimate = done["object_estimate_error_mm"];
  std::printf("  %s: %llu cycles, force error max %s N rms %s N, object error (true) max %s mm rms %s mm, "
              "estimate error max %s mm%s%s\n",
              status.c_str(), static_cast<unsigned long long>(loop.summary().cycles()), force["max"].dump().c_str(),
              force["rms"].dump().c_str(), position["max"].dump().c_str(), position["rms"].dump().c_str(),
              estimate["max"].dump().c_str(), why.empty() ? "" : "; ", why.c_str());

  InProcessResult result;
  result.run_directory = run.path();
  if (plant_failed) result.exit_status = 1;
  if (stats.rows_dropped > 0 || stats.write_errors > 0 || stats.events_dropped > 0) {
    std::fprintf(stderr, "rig run: the record is incomplete: %llu rows dropped, %llu events dropped, %llu write errors\n",
                 static_cast<unsigned long long>(stats.rows_dropped),
                 static_cast<unsigned long long>(stats.events_dropped),
                 static_cast<unsigned long long>(stats.write_errors));
    result.exit_status = 1;
  }
  return result;
}

}  // namespace

InProcessResult run_in_process(const ManipulationExperiment& e, const std::filesystem::path& out) {
  // Set-up before the run directory exists: a grasp or a controller that cannot be built
  // leaves nothing.
  for (std::size_t i = 0; i < e.faults.size(); ++i) {
    if (e.faults[i].type != "ft_lost") {
      throw ExperimentError(e.source + ": faults[" + std::to_string(i) + "]: " + e.faults[i].type +
                            " needs the bus: run it without --in-process");
    }
  }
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
  rig_record::write_new_file(run.file("config.yaml"), resolved_yaml(e, "in-process"));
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
