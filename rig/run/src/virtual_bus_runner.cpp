#include "handrig/rig_run/virtual_bus_runner.hpp"
#include "handrig/rig_run/check.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <thread>

#include "emulated_faults.hpp"
#include "handrig/rig_record/run_directory.hpp"
#include "handrig/rig_record/summary.hpp"
#include "handrig/rig_resolve/resolve.hpp"
#include "handrig/rig_support/stop_signals.hpp"
#include "handrig/rig_virtual_bus/real_time_run.hpp"
#include "handrig/rig_virtual_bus/virtual_bus_run.hpp"
#include "single_process_record.hpp"

namespace handrig::rig_run {
namespace {

using nlohmann::json;

/// p50 / p99 / p99.9 / max of one timing figure over the stepped cycles.
struct Spread {
  explicit Spread(std::size_t capacity) : values(capacity) {}
  rig_record::PercentileBuffer values;
  [[nodiscard]] json to_json() {
    const auto number = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
    return {{"p50", number(values.percentile(50.0))},
            {"p99", number(values.percentile(99.0))},
            {"p99_9", number(values.percentile(99.9))},
            {"max", number(values.max())},
            {"samples", values.size()}};
  }
};

double us(std::int64_t ns) { return static_cast<double>(ns) * 1e-3; }

/// What the timing section is made of, in either time mode.
struct TimingSource {
  std::span<const rig_virtual_bus::CycleTiming> timings;
  std::uint64_t beyond_record{0};
  std::int64_t period_ns{1'000'000};
  std::int64_t start_ns{0};
  /// A SYNC is late when it goes out more than this after its due time [ns] (lockstep: 0, any
  /// delay is the previous cycle's overrun; real time: the wake-up's scheduling latency is
  /// always some microseconds).
  std::int64_t sync_late_after_ns{0};
  const char* clock{""};
  const char* rule{""};
};

// timing.csv and the summary's timing section, from the run's cycle timings.
json write_timing(const TimingSource& source, const rig_record::RunDirectory& run) {
  const std::int64_t period_ns = source.period_ns;
  const std::span<const rig_virtual_bus::CycleTiming> timings = source.timings;
  std::FILE* csv = std::fopen(run.file("timing.csv").c_str(), "w");
  if (csv == nullptr) throw std::runtime_error("cannot write " + run.file("timing.csv").string());
  std::fprintf(csv, "cycle,sync_due_s,sync_late_us,feedback_us,command_us,compute_us,complete,stepped,command_late\n");
  Spread command(timings.size()), feedback(timings.size()), sync_late(timings.size()), compute(timings.size());
  std::uint64_t command_late = 0, sync_late_cycles = 0, incomplete = 0, undelivered = 0, stepped = 0;
  for (const rig_virtual_bus::CycleTiming& t : timings) {
    const bool delivered = t.commands_delivered_ns > 0;
    const bool late = delivered && t.commands_delivered_ns > t.sync_due_ns + period_ns;
    const double command_us =
        delivered ? us(t.commands_delivered_ns - t.sync_sent_ns) : std::numeric_limits<double>::quiet_NaN();
    std::fprintf(csv, "%llu,%.6f,%.3f,%.3f,%.3f,%.3f,%d,%d,%d\n", static_cast<unsigned long long>(t.cycle),
                 us(t.sync_due_ns - source.start_ns) * 1e-6, us(t.sync_sent_ns - t.sync_due_ns),
                 us(t.feedback_in_ns - t.sync_sent_ns), command_us, t.compute_us, t.complete ? 1 : 0, t.stepped ? 1 : 0,
                 late ? 1 : 0);
    if (!t.stepped) continue;
    ++stepped;
    feedback.values.add(us(t.feedback_in_ns - t.sync_sent_ns));
    sync_late.values.add(us(t.sync_sent_ns - t.sync_due_ns));
    compute.values.add(t.compute_us);
    if (delivered) {
      command.values.add(command_us);
    } else {
      ++undelivered;
    }
    if (late) ++command_late;
    if (t.sync_sent_ns - t.sync_due_ns > source.sync_late_after_ns) ++sync_late_cycles;
    if (!t.complete) ++incomplete;
  }
  if (std::fclose(csv) != 0) throw std::runtime_error("cannot write " + run.file("timing.csv").string());
  return {{"clock", source.clock},
          {"period_us", us(period_ns)},
          {"cycles", timings.size()},
          {"stepped_cycles", stepped},
          {"cycles_beyond_record", source.beyond_record},
          {"sync_to_last_command_us", command.to_json()},
          {"sync_to_feedback_us", feedback.to_json()},
          {"sync_lateness_us", sync_late.to_json()},
          {"controller_compute_us", compute.to_json()},
          {"deadline_misses",
           {{"command_late", command_late},
            {"sync_late", sync_late_cycles},
            {"feedback_incomplete", incomplete},
            {"commands_not_seen_delivered", undelivered},
            {"rule", source.rule}}}};
}

json wire_json(const ManipulationExperiment& e) {
  return e.bus_wire ? json{{"nominal_bit_per_s", e.bus_wire->nominal_bit_per_s}, {"data_bit_per_s", e.bus_wire->data_bit_per_s}}
                    : json("none: frames take no time");
}

/// `before_cycles`: the wire's counters when the first SYNC was due (the boot-up's frames), or
/// null where the cycles' time includes them (real time).
json bus_json(std::size_t b, const can::WireCounters& w, const can::ChannelCounters& c, const can::FaultCounters& f,
              double elapsed_ns, bool wire, const can::WireCounters* before_cycles = nullptr) {
  const std::int64_t boot_busy_ns = before_cycles != nullptr ? before_cycles->busy_ns : 0;
  return {{"name", "virtual" + std::to_string(b)},
          {"frames_on_wire", w.frames},
          // Over the cycles' time: the boot-up before the first SYNC is reported apart.
          {"utilization", wire ? json(static_cast<double>(w.busy_ns - boot_busy_ns) / elapsed_ns) : json(nullptr)},
          {"boot_up_frames", before_cycles != nullptr ? json(before_cycles->frames) : json(nullptr)},
          {"boot_up_wire_us", before_cycles != nullptr && wire ? json(us(boot_busy_ns)) : json(nullptr)},
          {"stuff_bits", w.stuff_bits},
          {"max_queueing_us", us(w.max_queueing_ns)},
          {"controller_frames_sent", c.frames_sent},
          {"controller_frames_given_up", c.frames_given_up},
          {"faults_dropped", f.dropped}};
}

constexpr const char* kLockstepRule =
    "command_late: the cycle's last command frame delivered after the next SYNC was due; sync_late: the SYNC went "
    "out after its due time (the previous cycle overran); feedback_incomplete: some finger's joint or F/T reading "
    "was not the answer to this SYNC when the controller computed. Plant-step overruns and wake-up lateness are real time's (--realtime)";

InProcessResult record_on_virtual_bus(const ManipulationExperiment& e, rig_virtual_bus::VirtualBusRun& r,
                                      const rig_record::RunDirectory& run,
                                      std::chrono::system_clock::time_point started,
                                      std::chrono::steady_clock::time_point wall_start) {
  detail::SingleProcessRecord record(e, run, r.loop(),
                                     "run started on the in-process bus (controller and emulated devices, one process)");
  while (r.cycle()) {
  }
  r.finish();
  json done = record.finish("virtual-bus", "plant.csv (the emulator's plant, stepped in this process)", started,
                            wall_start);
  done["bus"] = std::string{"in-process CAN bus ("} + e.bus_layout + ", " + std::to_string(r.bus_count()) +
                " bus(es)), the emulator on the other end";
  json timing = write_timing(
      TimingSource{.timings = r.timings(),
                   .beyond_record = r.timings_beyond_capacity(),
                   .period_ns = r.period().count() * 1000,
                   .start_ns = r.start_ns(),
                   .clock = "the in-process bus's, lockstep: each frame delivered when its last bit is on the wire, "
                            "the emulator answering it then, the controller computing in no bus time; cycle k due at "
                            "k periods",
                   .rule = kLockstepRule},
      run);
  timing["wire"] = wire_json(e);
  timing["buses"] = json::array();
  for (std::size_t b = 0; b < r.bus_count(); ++b) {
    timing["buses"].push_back(bus_json(b, r.bus(b).wire_counters(), r.controller_channel(b).counters(),
                                       r.bus(b).fault_counters(), static_cast<double>(r.now_ns() - r.start_ns()),
                                       e.bus_wire.has_value(), &r.wire_before_cycles(b)));
  }
  done["timing"] = timing;
  done["deadline_rule"] = "see timing.deadline_misses";
  done["faults_injected"] = detail::emulated_faults_json(
      e, rig_resolve::emulator_description(e, std::vector<std::string>(r.bus_count(), "virtual"), true));
  done["emulator"] = {{"cycles", r.emulator().counters().cycles},
                      {"plant_errors", r.emulator().counters().plant_errors},
                      {"frames_handled", r.emulator().counters().frames_handled}};
  record.write_summary(done);
  record.print_result(done);
  const json& t = done["timing"];
  std::printf("  timing (bus clock): SYNC to last command p50 %s us p99 %s us max %s us; misses: %s command late, "
              "%s SYNC late\n",
              t["sync_to_last_command_us"]["p50"].dump().c_str(), t["sync_to_last_command_us"]["p99"].dump().c_str(),
              t["sync_to_last_command_us"]["max"].dump().c_str(), t["deadline_misses"]["command_late"].dump().c_str(),
              t["deadline_misses"]["sync_late"].dump().c_str());

  InProcessResult result;
  result.run_directory = run.path();
  result.exit_status = record.record_status();
  if (r.emulator().counters().plant_errors > 0) result.exit_status = 1;
  return result;
}

}  // namespace

constexpr const char* kRealTimeRule =
    "command_late: the cycle's last command frame delivered after the next SYNC was due; sync_late: the controller "
    "woke (and sent its SYNC) more than 10 % of the period after its deadline; feedback_incomplete: the feedback "
    "wait ended without some finger's joint or F/T reading answering this SYNC (the controller computed without "
    "it; a device found silent the cycle before is not waited for); plant overruns: "
    "emulator.plant_overruns (a plant step ended after its next deadline)";

InProcessResult record_real_time(const ManipulationExperiment& e, rig_virtual_bus::RealTimeRun& r,
                                 const rig_record::RunDirectory& run, std::chrono::system_clock::time_point started,
                                 std::chrono::steady_clock::time_point wall_start) {
  detail::SingleProcessRecord record(e, run, r.loop(),
                                     "run started in real time on the in-process bus (controller and emulated devices "
                                     "on their own threads, one process)",
                                     detail::SingleProcessRecord::Time::real);
  const rig_support::StopSignals signals;  // Ctrl-C ends the run cleanly, its record whole
  r.run(&record.truth_recorder(), &rig_support::stop_signal_received);
  json done = record.finish("virtual-bus-realtime", "plant.csv (the emulator's plant, written by its bus thread)",
                            started, wall_start);
  const std::int64_t period_ns = r.period().count() * 1000;
  json timing = write_timing(
      TimingSource{.timings = r.timings(),
                   .beyond_record = r.timings_beyond_capacity(),
                   .period_ns = period_ns,
                   .start_ns = r.start_ns(),
                   .sync_late_after_ns = period_ns / 10,
                   .clock = "the steady clock (CLOCK_MONOTONIC), real time: the controller at absolute deadlines, the "
                            "emulator's plant at its own, frames delayed by the wire and by the waking thread; "
                            "sync_lateness_us is the controller's wake-up lateness",
                   .rule = kRealTimeRule},
      run);
  timing["wire"] = wire_json(e);
  timing["feedback_wait_us"] = static_cast<double>(r.feedback_wait().count()) * 1e-3;
  timing["buses"] = json::array();
  for (std::size_t b = 0; b < r.buses().size(); ++b) {
    timing["buses"].push_back(bus_json(b, r.buses().wire_counters(b), r.controller_channel(b).counters(),
                                       r.buses().fault_counters(b), static_cast<double>(r.end_ns() - r.buses().start_ns()),
                                       true));
  }
  const emulator::EmulatorCounters ec = r.emulator().counters();
  const emulator::HandEmulator::WakeLateness& wake = r.emulator().real_time_wake_lateness();
  const auto number = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  timing["plant"] = {{"steps", ec.real_time_steps},
                     {"overruns", ec.overruns},
                     {"worst_overrun_us", ec.worst_late_us},
                     {"wake_lateness_us",
                      {{"p50", number(wake.percentile_us(50.0))},
                       {"p99", number(wake.percentile_us(99.0))},
                       {"p99_9", number(wake.percentile_us(99.9))},
                       {"max", number(wake.max_us)},
                       {"samples", wake.count},
                       {"resolution_us", 1.0}}}};
  timing["deadline_misses"]["plant_overrun"] = ec.overruns;
  const rig_virtual_bus::RealTimeSetup& got = r.setup();
  timing["system"] = {
      {"memory_locked", got.memory_locked},
      {"memory_lock_error", got.memory_lock_error},
      {"scheduling",
       {{"controller", got.controller_fifo ? "SCHED_FIFO" : "SCHED_OTHER"},
        {"plant", got.plant_fifo ? "SCHED_FIFO" : "SCHED_OTHER"},
        {"emulator_bus_thread", got.bus_thread_fifo ? "SCHED_FIFO" : "SCHED_OTHER"}}},
      {"cpus", std::thread::hardware_concurrency()}};
  done["timing"] = timing;
  done["bus"] = std::string{"in-process CAN bus ("} + e.bus_layout + ", " + std::to_string(r.buses().size()) +
                " bus(es)) in real time, the emulator on its own threads";
  done["deadline_rule"] = "see timing.deadline_misses";
  done["faults_injected"] = detail::emulated_faults_json(
      e, rig_resolve::emulator_description(e, std::vector<std::string>(r.buses().size(), "virtual"), false));
  done["emulator"] = {{"cycles", ec.cycles}, {"plant_errors", ec.plant_errors}, {"frames_handled", ec.frames_handled}};
  record.write_summary(done);
  record.print_result(done);
  const json& t = done["timing"];
  std::printf("  timing (real time, %s): SYNC to last command p50 %s us p99 %s us max %s us; misses: %s command late, "
              "%s feedback incomplete, %s plant overruns, %s SYNC late\n",
              got.controller_fifo ? "SCHED_FIFO" : "SCHED_OTHER", t["sync_to_last_command_us"]["p50"].dump().c_str(),
              t["sync_to_last_command_us"]["p99"].dump().c_str(), t["sync_to_last_command_us"]["max"].dump().c_str(),
              t["deadline_misses"]["command_late"].dump().c_str(),
              t["deadline_misses"]["feedback_incomplete"].dump().c_str(), t["plant"]["overruns"].dump().c_str(),
              t["deadline_misses"]["sync_late"].dump().c_str());
  InProcessResult result;
  result.run_directory = run.path();
  result.exit_status = record.record_status();
  if (ec.plant_errors > 0) result.exit_status = 1;
  if (rig_support::stop_signal_received() != 0) result.exit_status = 3;
  return result;
}

InProcessResult run_on_virtual_bus(const ManipulationExperiment& e, const std::filesystem::path& out,
                                   const VirtualBusOptions& options) {
  refuse_record_without_tables(e, options.realtime ? RunMode::virtual_bus_realtime : RunMode::virtual_bus);
  std::unique_ptr<rig_virtual_bus::VirtualBusRun> r;
  std::unique_ptr<rig_virtual_bus::RealTimeRun> rt;
  try {
    if (options.realtime) {
      if (!e.bus_wire) throw std::invalid_argument("bus.wire is none: real time on the in-process bus needs bit rates");
      rt = std::make_unique<rig_virtual_bus::RealTimeRun>(rig_virtual_bus::RealTimeRunConfig{
          .sides = rig_virtual_bus::virtual_bus_config(e), .fifo_priority = options.fifo_priority});
    } else {
      r = std::make_unique<rig_virtual_bus::VirtualBusRun>(rig_virtual_bus::virtual_bus_config(e));
    }
  } catch (const std::exception& error) {
    throw ExperimentError(e.source + ": the run on the in-process bus cannot be set up: " + error.what());
  }
  const auto started = std::chrono::system_clock::now();
  const auto wall_start = std::chrono::steady_clock::now();
  const rig_record::RunDirectory run = rig_record::RunDirectory::create(out, e.name, "manipulation", started);
  const char* mode = to_string(options.realtime ? RunMode::virtual_bus_realtime : RunMode::virtual_bus);
  rig_record::write_new_file(run.file("config.yaml"), resolved_yaml(e, mode));
  std::printf("rig run: %s (in-process bus%s) -> %s\n", e.name.c_str(), options.realtime ? ", real time" : "",
              run.path().c_str());
  std::fflush(stdout);
  try {
    if (rt) return record_real_time(e, *rt, run, started, wall_start);
    return record_on_virtual_bus(e, *r, run, started, wall_start);
  } catch (const std::exception& error) {
    json summary = rig_record::incomplete_summary(e.name, "manipulation", started);
    summary["status"] = "aborted";
    summary["mode"] = mode;
    summary["error"] = error.what();
    summary["finished_utc"] = rig_record::utc_iso8601(std::chrono::system_clock::now());
    rig_record::replace_file_atomically(run.file("summary.json"), summary.dump(2) + "\n");
    throw;
  }
}

}  // namespace handrig::rig_run
