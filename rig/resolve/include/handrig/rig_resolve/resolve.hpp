#pragma once
// A manipulation experiment resolved into the configurations of what runs it. Every setting of
// the experiment file that the controller or the plant uses is translated here, once: `rig run
// --in-process` (in_process_config), `rig control` (its node configuration starts from
// controller_config) and the bus runner's emulator file (from in_process_config's grasp) all
// start from these functions, so the bus and the in-process run cannot read one key two ways.

#include "handrig/grasp_controller/grasp_controller.hpp"
#include "handrig/rig_experiment/manipulation_experiment.hpp"
#include "handrig/rig_loop/in_process.hpp"

#include <array>

namespace handrig::rig_resolve {

/// The grasp controller as the experiment configures it: the optimizer, the compliance, the
/// assumed friction, the phases, the motion and its start (the object's centre, identity
/// orientation), the command mode, the grasp-loss rule, and the object's radius and mass as the
/// controller models them. What depends on the transport (the tactile codes' scale, the cycle
/// length of the joint mapping) is set by the loop that runs it.
control::GraspControllerConfig controller_config(const rig_experiment::ManipulationExperiment& experiment);

/// The experiment's contacts (u_o, v_o) [rad], each given to the finger whose base is nearest in
/// longitude (rig_loop::nearest_finger_grasp), in the fingers' order.
std::array<manip::Vec2, hand::kFingers> initial_contacts_rad(const rig_experiment::ManipulationExperiment& experiment,
                                                             const hand::HandGeometry& geometry);

/// The in-process run's configuration: the plant (object, friction, SYNC period), the
/// controller (controller_config), the initial grasp and the run's limits.
rig_loop::InProcessConfig in_process_config(const rig_experiment::ManipulationExperiment& experiment);

}  // namespace handrig::rig_resolve
