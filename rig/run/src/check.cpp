#include "handrig/rig_run/check.hpp"

#include "handrig/rig_loop/in_process.hpp"
#include "handrig/rig_resolve/resolve.hpp"
#include "handrig/rig_virtual_bus/virtual_bus_run.hpp"

#include <stdexcept>
#include <string>

namespace handrig::rig_run {

const char* to_string(RunMode mode) noexcept {
  switch (mode) {
    case RunMode::in_process: return "in-process";
    case RunMode::virtual_bus: return "virtual-bus";
    case RunMode::virtual_bus_realtime: return "virtual-bus-realtime";
    case RunMode::bus: break;
  }
  return "bus";
}

void refuse_bus_only_faults(const ManipulationExperiment& e) {
  for (std::size_t i = 0; i < e.faults.size(); ++i) {
    if (e.faults[i].type != "ft_lost") {
      throw ExperimentError(e.source + ": faults[" + std::to_string(i) + "]: " + e.faults[i].type +
                            " needs the bus: run it without --in-process");
    }
  }
}

void refuse_record_without_tables(const ManipulationExperiment& e, RunMode mode) {
  if (!e.record_tables && (mode == RunMode::bus || mode == RunMode::virtual_bus_realtime)) {
    throw ExperimentError(e.source + ": run.record: summary is for the runs in one process in lockstep (--in-process, "
                                     "--virtual-bus): this run measures the truth from its tables");
  }
}

void check_run(const ManipulationExperiment& e, RunMode mode) {
  if (mode == RunMode::in_process) refuse_bus_only_faults(e);
  refuse_record_without_tables(e, mode);
  try {
    // Every mode builds the controller's and the plant's configurations from these; in process
    // the run itself is built (the plant's world, the controller's grasp), as rig run builds it
    // before its run directory exists.
    const rig_loop::InProcessConfig config = rig_resolve::in_process_config(e);
    if (mode == RunMode::in_process) (void)rig_loop::InProcessRun{config};
    if (mode == RunMode::virtual_bus_realtime && !e.bus_wire)
      throw std::invalid_argument("bus.wire is none: real time on the in-process bus needs bit rates");
    if (mode == RunMode::virtual_bus || mode == RunMode::virtual_bus_realtime)
      (void)rig_virtual_bus::virtual_bus_config(e);
  } catch (const ExperimentError&) {
    throw;
  } catch (const std::exception& error) {
    throw ExperimentError(e.source + ": " + error.what());
  }
}

}  // namespace handrig::rig_run
