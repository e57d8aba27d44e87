#include "handrig/rig_run/bus_runner.hpp"
#include "handrig/rig_run/check.hpp"

#include "emulated_faults.hpp"

#include <unistd.h>

#include <array>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <thread>

#include "child_process.hpp"
#include "handrig/rig_resolve/resolve.hpp"
#include "handrig/can/interfaces.hpp"
#include "handrig/rig_record/plant_truth.hpp"
#include "handrig/rig_record/run_directory.hpp"
#include "handrig/rig_record/summary.hpp"
#include "handrig/rig_record/table_reader.hpp"
#include "handrig/rig_support/stop_signals.hpp"
#include "run_progress.hpp"
#include "run_watchdog.hpp"

namespace handrig::rig_run {

namespace {

using nlohmann::json;
using namespace std::chrono_literals;

/// The file the providing `rig run` (outside User-Mode Linux) creates to ask the supervisor
/// inside to stop: the two kernels share files (hostfs), not signals.
constexpr const char* kStopRequest = "stop-request";
constexpr int kExitCompleted = 0;
constexpr int kExitAborted = 1;
constexpr int kExitNoBus = 2;
constexpr int kExitStopped = 3;
/// How long a lockstep cycle of the controller waits for a frame that does not come [ms]. The
/// emulator answers a SYNC within its step (well under 1 ms natively, ~5 ms under User-Mode
/// Linux). A frame the bus lost (fault-frame-loss) never comes and costs this much wall time
/// once (a device that missed its frame is not waited for again until it sends). A frame merely
/// delayed past it by a loaded machine is counted late and the cycle goes on with the previous
/// reading, which makes the lockstep result depend on the load: at 100 ms that happened with
/// two builds beside a bus run (9 of 127,692 frames late, the lift's errors up 10-fold). 500 ms
/// is five times that margin, at a price in the frame-loss experiment: each lost frame the
/// controller waited for costs the whole wait, 133 of them 66 s of its 84 s (2026-12-22, 53 s
/// more than at 100 ms). The lift loses none and is unchanged (62 s).
constexpr const char* kLockstepWaitMs = "500";

// ---------------------------------------------------------------------------------------------
// The interfaces' kernel counters, read from sysfs (vcan counts every frame it carries).

struct InterfaceStatistics {
  std::map<std::string, std::uint64_t> values{};
};

InterfaceStatistics read_statistics(const std::string& name) {
  InterfaceStatistics s;
  for (const char* key : {"tx_packets", "rx_packets", "tx_errors", "rx_errors", "tx_dropped", "rx_dropped"}) {
    std::ifstream in{"/sys/class/net/" + name + "/statistics/" + key};
    std::uint64_t v = 0;
    if (in >> v) s.values[key] = v;
  }
  return s;
}

/// Frames per interface in a candump -L log ("(time) iface frame").
std::map<std::string, std::uint64_t> logged_frames(const std::filesystem::path& log) {
  std::map<std::string, std::uint64_t> out;
  std::ifstream in{log};
  std::string stamp;
  std::string iface;
  std::string frame;
  while (in >> stamp >> iface >> frame) ++out[iface];
  return out;
}

json read_json_file(const std::filesystem::path& path) {
  std::ifstream in{path};
  if (!in) return json{};
  std::stringstream text;
  text << in.rdbuf();
  return json::parse(text.str(), nullptr, false);
}

std::string tail_of(const std::filesystem::path& path, std::size_t lines) {
  std::ifstream in{path};
  std::vector<std::string> all;
  std::string line;
  while (std::getline(in, line)) all.push_back(line);
  std::string out;
  for (std::size_t i = all.size() > lines ? all.size() - lines : 0; i < all.size(); ++i) out += all[i] + "\n";
  return out;
}

// The end's truth, as the in-process run gives it (rig_loop::end_summary): the object's true
// position at the last cycle's sync and its height at the fault's, from the emulator's
// plant.csv. Left null where plant.csv has no such row (the summary's "truth" says why).
void join_end_truth(const std::filesystem::path& plant, json& end) {
  const rig_record::CsvSchema& schema = rig_record::plant_truth_schema();
  const rig_record::TableRead table = rig_record::read_table(plant, schema);
  const std::size_t sync = schema.index_of("sync");
  const std::size_t x = schema.index_of("object_x_m");
  const std::size_t y = schema.index_of("object_y_m");
  const std::size_t z = schema.index_of("object_z_m");
  auto row_at = [&](const json& key) -> const rig_record::Row* {
    if (!key.is_number_unsigned()) return nullptr;
    const std::uint64_t wanted = key.get<std::uint64_t>();
    for (const rig_record::Row& row : table.rows) {
      if (rig_record::row_count(row.values[sync], ~std::uint64_t{0}) == wanted) return &row;
    }
    return nullptr;
  };
  if (const rig_record::Row* last = row_at(end.value("sync", json(nullptr)))) {
    end["object_position_m"] = {rig_record::number_or_null(last->values[x]), rig_record::number_or_null(last->values[y]),
                                rig_record::number_or_null(last->values[z])};
  }
  if (end.contains("fault_sync")) {
    if (const rig_record::Row* at_fault = row_at(end["fault_sync"])) end["object_z_at_fault_m"] = rig_record::number_or_null(at_fault->values[z]);
  }
}

std::vector<std::string> interface_arguments(const std::vector<std::string>& interfaces) {
  std::vector<std::string> out;
  for (const std::string& name : interfaces) {
    out.push_back("--iface");
    out.push_back(name);
  }
  return out;
}

bool stop_requested(const rig_record::RunDirectory& run) {
  return rig_support::stop_signal_received() != 0 || std::filesystem::exists(run.file(kStopRequest));
}

bool progress_wanted(ProgressDisplay display) {
  return display == ProgressDisplay::automatic && ::isatty(STDOUT_FILENO) == 1;
}

// ---------------------------------------------------------------------------------------------
// The supervisor: the three processes on named interfaces.

struct Ending {
  std::string status{"completed"};
  std::string reason{};
  int exit_status{kExitCompleted};
};

int supervise(const ManipulationExperiment& e, const BusRunOptions& o, const rig_record::RunDirectory& run,
              std::chrono::system_clock::time_point started) {
  const auto wall_start = std::chrono::steady_clock::now();
  const std::vector<std::string>& ifaces = o.interfaces;
  rig_record::write_new_file(run.file("config.yaml"), resolved_yaml(e, to_string(RunMode::bus)));
  const rig_resolve::EmulatorDescription emulator = rig_resolve::emulator_description(e, ifaces, o.lockstep);
  rig_record::write_new_file(run.file("emulator.yaml"), rig_resolve::emulator_yaml(emulator));

  const rig_support::StopSignals signals;
  const bool progress = progress_wanted(o.progress);
  const std::string rig = o.rig_executable.string();
  const char* time_flag = o.lockstep ? "--lockstep" : "--realtime";
  Ending ending;
  json processes = json::object();

  // The bus log first, and only once candump listens on every interface: it must see the
  // controller's first frame.
  std::map<std::string, int> receivers_before;
  for (const std::string& name : ifaces) receivers_before[name] = can::registered_receivers(name);
  // Line-buffered (stdbuf -oL, coreutils), so that bus.log grows frame by frame and the runner can
  // tell when candump has written everything the bus carried (below); a 4 MiB receive buffer, so
  // that a candump slowed by its writes (under User-Mode Linux) falls behind without losing frames.
  std::vector<std::string> dump{"stdbuf", "-oL", "candump", "-L", "-r", "4194304"};
  for (const std::string& name : ifaces) dump.push_back(name);
  ChildProcess candump{"candump (the bus log)", dump, run.file("bus.log"), run.file("candump.out")};
  const auto listening_by = std::chrono::steady_clock::now() + 10s;
  bool listening = false;
  while (!listening && candump.running() && std::chrono::steady_clock::now() < listening_by) {
    listening = true;
    for (const std::string& name : ifaces) listening = listening && can::registered_receivers(name) > receivers_before[name];
    if (!listening) std::this_thread::sleep_for(5ms);
  }
  // The run's frames are counted from here: from now on candump logs every frame the kernel
  // carries (devices not started by us, as with --no-emulator, may have sent some before).
  std::map<std::string, InterfaceStatistics> before;
  for (const std::string& name : ifaces) before[name] = read_statistics(name);
  std::unique_ptr<ChildProcess> control;
  std::unique_ptr<ChildProcess> emulate;
  if (!listening) {
    ending = {"aborted", "candump (the bus log) did not start listening within 10 s: " + candump.describe() + "; " +
                             tail_of(run.file("candump.out"), 5),
              kExitAborted};
  } else {
    // The controller resets the devices (NMT) and waits for their boot-up, so the order in which
    // the two come up does not matter.
    std::vector<std::string> c{rig, "control", o.experiment_file.string(), time_flag, "--lockstep-wait-ms", kLockstepWaitMs,
                               "--signals", run.file("signals.csv").string(),
                               "--summary", run.file("controller-summary.json").string()};
    for (const std::string& a : interface_arguments(ifaces)) c.push_back(a);
    control = std::make_unique<ChildProcess>("rig control", c, run.file("controller.out"), run.file("controller.out"));
    if (o.start_emulator) {
      std::vector<std::string> m{rig, "emulate", run.file("emulator.yaml").string(), time_flag, "--events",
                                 run.file("emulator-events.jsonl").string(), "--truth", run.file("plant.csv").string(),
                                 "--control", ""};
      for (const std::string& a : interface_arguments(ifaces)) m.push_back(a);
      emulate = std::make_unique<ChildProcess>("rig emulate", m, run.file("emulator.out"), run.file("emulator.out"));
    }

    RunProgress watch{run.path()};
    while (true) {
      if (stop_requested(run)) {
        ending = {"aborted",
                  rig_support::stop_signal_received() != 0
                      ? std::string("stopped by signal ") + ::sigabbrev_np(rig_support::stop_signal_received())
                      : std::string("stopped on request (Ctrl-C)"),
                  kExitStopped};
        break;
      }
      if (!control->running()) break;  // the controller ends the run
      if (emulate && !emulate->running()) {
        ending = {"aborted", "rig emulate " + emulate->describe() + " while the controller ran: " +
                                 tail_of(run.file("emulator.out"), 3), kExitAborted};
        break;
      }
      if (!candump.running()) {
        ending = {"aborted", "candump (the bus log) " + candump.describe() + ": " + tail_of(run.file("candump.out"), 3),
                  kExitAborted};
        break;
      }
      if (progress) show_progress(stdout, e.name, watch.poll());
      std::this_thread::sleep_for(50ms);
    }
    if (progress) {
      show_progress(stdout, e.name, watch.poll());
      end_progress(stdout);
    }
    // Stop what still runs: the controller first (it sends NMT stop to the devices), then the
    // emulator, then the log, which so holds the last frame of both.
    control->stop(SIGTERM, 10s);
    if (emulate) emulate->stop(SIGTERM, 10s);
    // The bus is quiet now, but candump may still be behind: a SIGTERM would end it with frames
    // unread in its socket. Stop it once bus.log holds every frame the kernel counted.
    std::uint64_t carried = 0;
    for (const std::string& name : ifaces) {
      InterfaceStatistics now = read_statistics(name);
      carried += now.values["tx_packets"] - before[name].values["tx_packets"];
    }
    const auto drained_by = std::chrono::steady_clock::now() + 60s;
    auto logged_total = [&run] {
      std::uint64_t n = 0;
      for (const auto& [name, count] : logged_frames(run.file("bus.log"))) n += count;
      return n;
    };
    while (candump.running() && logged_total() < carried && std::chrono::steady_clock::now() < drained_by)
      std::this_thread::sleep_for(100ms);
  }
  candump.stop(SIGTERM, 5s);
  for (const ChildProcess* p : {control.get(), emulate.get()}) {
    if (p != nullptr) processes[p->name()] = p->describe();
  }
  processes[candump.name()] = candump.describe();
  if (!o.start_emulator) processes["rig emulate"] = "not started (--no-emulator: the devices are someone else's)";

  // The controller's summary is the run's metrics; the rest is the supervisor's.
  json summary = read_json_file(run.file("controller-summary.json"));
  if (!summary.is_object() || summary.value("status", "") == "incomplete") {
    summary = rig_record::incomplete_summary(e.name, "manipulation", started);
    if (ending.status == "completed") {
      ending = {"aborted", "rig control " + (control ? control->describe() : std::string("not started")) +
                               " without a summary: " + tail_of(run.file("controller.out"), 3), kExitAborted};
    }
  }
  if (ending.status == "completed" && control && control->exit_code() != 0) {
    // The controller ended the run by the end rule it applies (rig_loop::EndRule) and said why
    // in its summary; without a reason there it died.
    const bool said = summary.value("status", "") == "aborted" && summary.contains("reason") &&
                      summary["reason"].is_string();
    ending = {"aborted",
              said ? summary["reason"].get<std::string>()
                   : "rig control " + control->describe() + ": " + tail_of(run.file("controller.out"), 3),
              kExitAborted};
  }
  // The metrics against the truth: the controller's record joined with the emulator's plant.csv,
  // measured as in process (rig_record::joined_metrics). They replace the controller's own, which
  // could only compare with its estimate; a missing or partial plant.csv is said in "truth".
  if (std::filesystem::exists(run.file("signals.csv"))) {
    const std::string algorithm = summary.contains("gfo") && summary["gfo"].is_object()
                                      ? summary["gfo"].value("algorithm", e.algorithm)
                                      : e.algorithm;
    summary.update(rig_record::joined_metrics(run.file("signals.csv"), run.file("plant.csv"), algorithm));
    if (summary.contains("end") && summary["end"].is_object()) join_end_truth(run.file("plant.csv"), summary["end"]);
  }
  if (summary.contains("end") && summary["end"].is_object() && summary["end"]["time_s"].is_number())
    summary["simulated_s"] = summary["end"]["time_s"].get<double>() + e.control_period_s;
  summary["contact_plan"] = e.regrasp ? "regrasp" : "hold";
  const json controller_bus = summary.contains("bus") ? summary["bus"] : json::object();
  summary["status"] = ending.status;
  if (!ending.reason.empty()) summary["reason"] = ending.reason;
  summary["mode"] = "bus";
  summary["time"] = o.lockstep ? "lockstep" : "realtime";
  // bus.wire is the in-process bus's model (--virtual-bus); on SocketCAN the interfaces' own bit
  // rates apply (vcan has none), and the summary says so rather than take the key silently.
  summary["wire"] = "not modelled: the interfaces' own timing (vcan has no bit rate; a real bus the rates ip link gave it)";
  summary["finished_utc"] = rig_record::utc_iso8601(std::chrono::system_clock::now());
  summary["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const std::map<std::string, std::uint64_t> logged = logged_frames(run.file("bus.log"));
  json bus = json::object();
  for (const std::string& name : ifaces) {
    const InterfaceStatistics after = read_statistics(name);
    auto delta = [&](const char* key) {
      const auto a = after.values.find(key);
      const auto b = before[name].values.find(key);
      return a != after.values.end() && b != before[name].values.end() ? a->second - b->second : 0;
    };
    const auto in_log = logged.find(name);
    bus[name] = {{"frames", delta("tx_packets")},
                 {"errors", delta("tx_errors") + delta("rx_errors")},
                 {"drops", delta("tx_dropped") + delta("rx_dropped")},
                 {"logged_frames", in_log != logged.end() ? in_log->second : 0},
                 {"controller", controller_bus.contains(name) ? controller_bus[name] : json(nullptr)}};
  }
  summary["bus"] = bus;
  summary["bus_note"] = "frames, errors, drops: the kernel's counters of each interface over the run (sysfs); "
                        "logged_frames: lines of bus.log; controller: the controller's receive counters";
  summary["faults_injected"] = detail::emulated_faults_json(e, emulator);
  json emulator_events = json::object();
  {
    std::ifstream in{run.file("emulator-events.jsonl")};
    std::string line;
    while (std::getline(in, line)) {
      const json event = json::parse(line, nullptr, false);
      if (event.is_object() && event.contains("event")) {
        const std::string kind = event["event"].get<std::string>();
        emulator_events[kind] = emulator_events.value(kind, 0) + 1;
      }
    }
  }
  summary["emulator_events"] = emulator_events;
  summary["processes"] = processes;
  rig_record::replace_file_atomically(run.file("summary.json"), summary.dump(2) + "\n");

  const json& force = summary["force_tracking_error_n"];
  const json& position = summary["object_position_error_mm"];
  const json& estimate = summary["object_estimate_error_mm"];
  std::printf("  %s: %s cycles, force error max %s N, object error (true) max %s mm, estimate error max %s mm%s%s\n",
              ending.status.c_str(), summary.value("cycles", json(0)).dump().c_str(),
              force.is_object() ? force["max"].dump().c_str() : "null",
              position.is_object() ? position["max"].dump().c_str() : "null",
              estimate.is_object() ? estimate["max"].dump().c_str() : "null", ending.reason.empty() ? "" : "; ",
              ending.reason.c_str());
  std::fflush(stdout);
  return ending.exit_status;
}

// ---------------------------------------------------------------------------------------------
// The provider: no interfaces named, so rig/bus/with_can_bus.sh gives a bus and this command runs
// again inside it; this process follows the run directory and relays Ctrl-C.

int run_with_provided_bus(const ManipulationExperiment& e, const BusRunOptions& o, const rig_record::RunDirectory& run,
                          std::chrono::system_clock::time_point started) {
  const std::string layout_ifaces = e.bus_layout == "one_bus"
                                        ? "--iface \"$HANDRIG_VCAN_IFACE\""
                                        : "--iface \"$HANDRIG_VCAN_IFACE\" --iface \"$HANDRIG_VCAN_IFACE2\" "
                                          "--iface \"$HANDRIG_VCAN_IFACE3\"";
  const std::vector<std::string> argv{
      "bash",
      o.bus_script.string(),
      "--workdir",
      std::filesystem::current_path().string(),
      "--",
      "/bin/sh",
      "-c",
      "exec \"$0\" run \"$1\" --run-dir \"$2\" --no-progress " + std::string(o.lockstep ? "--lockstep " : "--realtime ") +
          (o.start_emulator ? "" : "--no-emulator ") + layout_ifaces,
      o.rig_executable.string(),
      std::filesystem::absolute(o.experiment_file).string(),
      run.path().string()};
  const rig_support::StopSignals signals;
  const bool progress = progress_wanted(o.progress);
  ChildProcess bus{"the bus (rig/bus/with_can_bus.sh)", argv, run.file("bus-provider.out"), run.file("bus-provider.out")};
  RunProgress watch{run.path()};
  int relayed_signal = 0;
  auto relayed_at = std::chrono::steady_clock::now();
  while (bus.running()) {
    if (rig_support::stop_signal_received() != 0 && relayed_signal == 0) {
      // Inside User-Mode Linux a signal cannot reach the supervisor: ask through the run directory.
      relayed_signal = rig_support::stop_signal_received();
      relayed_at = std::chrono::steady_clock::now();
      rig_record::replace_file_atomically(run.file(kStopRequest), "stop\n");
    }
    // SIGTERM first: with_can_bus.sh then kills User-Mode Linux's process group and removes what
    // it made; a SIGKILL would leave that to the parent-death signals and the watchdog.
    if (relayed_signal != 0 && std::chrono::steady_clock::now() - relayed_at > 30s) bus.stop(SIGTERM, 5s);
    if (progress) show_progress(stdout, e.name, watch.poll());
    std::this_thread::sleep_for(100ms);
  }
  if (progress) end_progress(stdout);
  // What the supervisor inside printed (its end line, errors) comes back through the script.
  std::fputs(tail_of(run.file("bus-provider.out"), 20).c_str(), stdout);
  const json summary = read_json_file(run.file("summary.json"));
  if (summary.is_object() && summary.value("status", "") != "incomplete") return bus.exit_code() < 0 ? kExitAborted : bus.exit_code();
  // The supervisor never wrote its summary: no bus, or the machine under it died.
  json aborted = rig_record::incomplete_summary(e.name, "manipulation", started);
  aborted["status"] = "aborted";
  aborted["mode"] = "bus";
  aborted["reason"] = (bus.exit_code() == kExitNoBus ? "no SocketCAN bus could be had: " : "the bus ") + bus.describe() +
                      " before the run's summary was written: " + tail_of(run.file("bus-provider.out"), 5);
  aborted["processes"] = {{bus.name(), bus.describe()}};
  aborted["finished_utc"] = rig_record::utc_iso8601(std::chrono::system_clock::now());
  rig_record::replace_file_atomically(run.file("summary.json"), aborted.dump(2) + "\n");
  std::fprintf(stderr, "rig run: %s\n", aborted["reason"].get<std::string>().c_str());
  return bus.exit_code() == kExitNoBus ? kExitNoBus : kExitAborted;
}

}  // namespace

int run_on_bus(const ManipulationExperiment& e, const BusRunOptions& o) {
  refuse_record_without_tables(e, RunMode::bus);
  const std::size_t wanted = e.bus_layout == "one_bus" ? 1 : 3;
  const std::vector<std::string>& named = o.interfaces.empty() ? e.bus_interfaces : o.interfaces;
  if (!named.empty()) {
    if (named.size() != wanted) {
      throw ExperimentError(e.source + ": layout " + e.bus_layout + " needs " + std::to_string(wanted) +
                            " interface(s), " + std::to_string(named.size()) + " named (--iface or bus.interfaces)");
    }
    for (const std::string& name : named) {
      if (!can::is_can_interface(name))
        throw ExperimentError(name + " is not a CAN interface on this machine (see `ip -details link show`)");
    }
  } else if (!std::filesystem::exists(o.bus_script)) {
    throw ExperimentError("no interface named and the bus script " + o.bus_script.string() + " is missing");
  }
  // The emulator's configuration is checked before anything is written.
  (void)rig_resolve::in_process_config(e);

  const auto started = std::chrono::system_clock::now();
  std::optional<rig_record::RunDirectory> run;
  if (!o.run_directory.empty()) {
    run = rig_record::RunDirectory::open(o.run_directory);
  } else {
    run = rig_record::RunDirectory::create(o.out, e.name, "manipulation", started);
    std::printf("rig run: %s (on the bus%s) -> %s\n", e.name.c_str(),
                named.empty() ? ", provided by rig/bus/with_can_bus.sh" : "", run->path().c_str());
    std::fflush(stdout);
  }
  // With --set the run's experiment is the document they made: every process reads that one.
  BusRunOptions with_file = o;
  if (!o.experiment_text.empty()) {
    rig_record::write_new_file(run->file("experiment.yaml"), o.experiment_text);
    with_file.experiment_file = run->file("experiment.yaml");
    with_file.experiment_text.clear();
  }
  // Before the first child: whatever way this process ends, the run's processes end with it.
  const RunWatchdog watchdog;
  if (named.empty()) return run_with_provided_bus(e, with_file, *run, started);
  BusRunOptions on_named = with_file;
  on_named.interfaces = named;
  return supervise(e, on_named, *run, started);
}

}  // namespace handrig::rig_run
