#pragma once
// The manipulation experiment (read by rig/experiment) as `rig run` uses it; its translation into
// the controller's and the plant's configurations is rig_resolve's.

#include "handrig/rig_support/yaml_reader.hpp"
#include "handrig/rig_experiment/manipulation_experiment.hpp"

namespace handrig::rig_run {

using rig_experiment::ManipulationExperiment;
using rig_experiment::parse_manipulation;
using rig_experiment::resolved_yaml;
using rig_experiment::ScheduledFault;
/// A configuration error naming the file, the key and the line.
using ExperimentError = rig_support::ConfigError;

}  // namespace handrig::rig_run
