#include "single_process_record.hpp"

#include <algorithm>
#include <cmath>

#include "handrig/rig_loop/run_end.hpp"
#include "handrig/rig_record/manipulation_signals.hpp"
#include "handrig/rig_record/plant_truth.hpp"
#include "handrig/rig_record/summary.hpp"

namespace handrig::rig_run::detail {
namespace {

// Simulated time: rings of 2048 rows (2 MiB each) drained every 2 ms, and each file made durable
// every 4 MiB by its writer. The lift produces about 30 rows per millisecond of wall time, so a
// ring holds some 60 ms: several drains, and a writer's fdatasync (5-10 ms here) without the
// loop waiting. The fsyncs at the end then wait for 4 MiB at most instead of 22 MB a file
// (25-45 ms each, measured; the disk's flush costs in proportion to what it flushes).
constexpr std::size_t kSimulatedRowCapacity{2048};
constexpr std::chrono::milliseconds kSimulatedDrainPeriod{2};
constexpr std::uint64_t kSimulatedSyncEveryBytes{4U << 20U};

rig_record::RecorderOptions options_for(const ManipulationExperiment& e, SingleProcessRecord::Time time) {
  const auto planned = static_cast<std::size_t>(std::ceil(e.max_duration_s / e.control_period_s)) + 2;
  rig_record::RecorderOptions options;
  if (time == SingleProcessRecord::Time::simulated) {
    // The loop waits for the writer when a ring is full, so the ring need not hold the run: a
    // small one is reused while its pages are warm. One sized for the whole run (16 MiB a file)
    // cost the loop a page fault every 4 rows as it first touched the ring (5 % of the lift).
    options.row_capacity = std::min<std::size_t>(planned, kSimulatedRowCapacity);
    options.drain_period = kSimulatedDrainPeriod;
    options.sync_every_bytes = kSimulatedSyncEveryBytes;
  } else {
    options.row_capacity = std::min<std::size_t>(planned, std::size_t{1} << 14);
  }
  return options;
}

}  // namespace

SingleProcessRecord::SingleProcessRecord(const ManipulationExperiment& e, const rig_record::RunDirectory& run,
                                         rig_loop::ControlLoop& loop, const std::string& start_text, Time time)
    : experiment_{e},
      run_{run},
      loop_{loop},
      // run.record: summary keeps no tables: the loop's rows go nowhere, its events still to
      // events.jsonl, and the summary's metrics are the loop's own, as with the tables. (Real
      // time, which joins the tables, is refused before: rig_run::refuse_record_without_tables.)
      signals_{e.record_tables ? run.file("signals.csv") : std::filesystem::path{}, run.file("events.jsonl"),
               rig_record::manipulation_schema(), options_for(e, time)},
      truth_{e.record_tables ? run.file("plant.csv") : std::filesystem::path{}, {}, rig_record::plant_truth_schema(),
             options_for(e, time)},
      time_{time} {
  const bool simulated = time == Time::simulated;
  loop_.set_record(
      rig_loop::LoopRecord{.signals = &signals_, .truth = simulated ? &truth_ : nullptr, .wait_when_full = simulated});
  loop_.record_event(rig_record::make_event(0.0, rig_record::EventKind::info, "rig", start_text.c_str()));
}

nlohmann::json SingleProcessRecord::finish(const char* mode, const std::string& truth_source,
                                           std::chrono::system_clock::time_point started,
                                           std::chrono::steady_clock::time_point wall_start) {
  // The end, by the rule the loop applied (rig_loop::EndRule).
  const grasp_controller::CycleRecord* last = loop_.last_record();
  const nlohmann::json end = rig_loop::end_summary(loop_.end_rule(), last, loop_.end_truth());
  const std::string status = end["status"].get<std::string>();
  const std::string why = end.value("reason", std::string{});
  signals_.push(rig_record::make_event(last != nullptr ? last->time_s : 0.0, rig_record::EventKind::info, "rig",
                                       "run ended: " + status + (why.empty() ? "" : ": " + why)));
  signals_stats_ = signals_.finish();
  const rig_record::RecorderStats truth_stats = truth_.finish();

  nlohmann::json done = rig_record::incomplete_summary(experiment_.name, "manipulation", started);
  done["finished_utc"] = rig_record::utc_iso8601(std::chrono::system_clock::now());
  done["duration_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  done["mode"] = mode;
  done.update(loop_.summary_json(experiment_.algorithm, signals_stats_));
  // Real time: the loop saw no truth (the emulator's thread wrote it); the measures against it
  // from the two files joined by sync, as the bus runner makes them.
  if (time_ == Time::real)
    done.update(rig_record::joined_metrics(run_.file("signals.csv"), run_.file("plant.csv"), experiment_.algorithm));
  done["truth"]["source"] =
      experiment_.record_tables ? truth_source : "the plant in this process; its rows not kept (run.record: summary)";
  done["truth"]["rows_written"] = truth_stats.rows_written;
  done["simulated_s"] = last != nullptr ? last->time_s + experiment_.control_period_s : 0.0;
  done["contact_plan"] = experiment_.regrasp ? "regrasp" : "hold";
  done["record"]["tables"] = experiment_.record_tables
                                 ? "signals.csv, plant.csv"
                                 : "none (run.record: summary): summary.json and events.jsonl only";
  return done;
}

void SingleProcessRecord::write_summary(const nlohmann::json& summary) const {
  rig_record::replace_file_atomically(run_.file("summary.json"), summary.dump(2) + "\n");
}

void SingleProcessRecord::print_result(const nlohmann::json& done) const {
  const nlohmann::json& force = done["force_tracking_error_n"];
  const nlohmann::json& position = done["object_position_error_mm"];
  const nlohmann::json& estimate = done["object_estimate_error_mm"];
  const std::string status = done["status"].get<std::string>();
  const std::string why = done.value("reason", std::string{});
  std::printf("  %s: %llu cycles, force error max %s N rms %s N, object error (true) max %s mm rms %s mm, "
              "estimate error max %s mm%s%s\n",
              status.c_str(), static_cast<unsigned long long>(loop_.summary().cycles()), force["max"].dump().c_str(),
              force["rms"].dump().c_str(), position["max"].dump().c_str(), position["rms"].dump().c_str(),
              estimate["max"].dump().c_str(), why.empty() ? "" : "; ", why.c_str());
}

int SingleProcessRecord::record_status() const {
  const rig_record::RecorderStats& stats = signals_stats_;
  if (stats.rows_dropped == 0 && stats.write_errors == 0 && stats.events_dropped == 0) return 0;
  std::fprintf(stderr, "rig run: the record is incomplete: %llu rows dropped, %llu events dropped, %llu write errors\n",
               static_cast<unsigned long long>(stats.rows_dropped), static_cast<unsigned long long>(stats.events_dropped),
               static_cast<unsigned long long>(stats.write_errors));
  return 1;
}

}  // namespace handrig::rig_run::detail
