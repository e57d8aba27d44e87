#pragma once
// The manipulation experiment (read by rig/experiment) as `rig run` uses it, and the in-process
// run's configuration built from it.

#include "handrig/rig/yaml_reader.hpp"
#include "handrig/rig_experiment/manipulation_experiment.hpp"
#include "handrig/rig_loop/in_process.hpp"

namespace handrig::rig_run {

using rig_experiment::ManipulationExperiment;
using rig_experiment::parse_manipulation;
using rig_experiment::resolved_yaml;
using rig_experiment::ScheduledFault;
/// A configuration error naming the file, the key and the line.
using ExperimentError = rig::ConfigError;

/// The in-process run's configuration (plant, controller, grasp, run limits).
rig_loop::InProcessConfig in_process_config(const ManipulationExperiment& experiment);

}  // namespace handrig::rig_run
