#pragma once
// `rig run --check`: what a run makes sure of before its run directory exists, without making
// the run. A campaign (rig sweep) checks every run it plans this way before any task starts.

#include "handrig/rig_run/manipulation_experiment.hpp"

#include <cstdint>

namespace handrig::rig_run {

enum class RunMode : std::uint8_t {
  bus,                   ///< rig emulate and rig control as processes on SocketCAN
  in_process,            ///< --in-process
  virtual_bus,           ///< --virtual-bus (lockstep)
  virtual_bus_realtime,  ///< --virtual-bus --realtime
};

/// The mode as config.yaml and summary.json name it ("bus", "in-process", "virtual-bus",
/// "virtual-bus-realtime"): one name for the run and its check, whose resolved texts must agree
/// (rig sweep knows a finished run by its config.yaml).
[[nodiscard]] const char* to_string(RunMode mode) noexcept;

/// Throws ExperimentError (naming the file and what is wrong) where a run of `experiment` in
/// `mode` would refuse to start: the faults the mode cannot inject, the controller's, the
/// plant's and (on the in-process bus) the buses' configurations; in process the run itself is
/// built (a grasp the fingers cannot reach is refused), a few milliseconds. The bus runner's
/// interfaces are not looked at: they are named or provided when it starts.
void check_run(const ManipulationExperiment& experiment, RunMode mode);

/// The in-process run injects only `ft_lost`: any other fault needs the bus (ExperimentError).
void refuse_bus_only_faults(const ManipulationExperiment& experiment);

/// `run.record: summary` keeps no tables, so only a lockstep run in one process can have it: the
/// bus runner and the real-time run measure the truth from signals.csv and plant.csv
/// (ExperimentError).
void refuse_record_without_tables(const ManipulationExperiment& experiment, RunMode mode);

}  // namespace handrig::rig_run
