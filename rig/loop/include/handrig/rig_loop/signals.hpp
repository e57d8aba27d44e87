#pragma once
// The controller's cycle record as a row of signals.csv (rig/record's ManipulationSample). The
// object's actual pose is the controller's estimate unless the plant's truth is given (in-process
// runs know it; on the bus only the emulator does).

#include "handrig/grasp_controller/grasp_controller.hpp"
#include "handrig/plant/hand_plant.hpp"
#include "handrig/record/manipulation_signals.hpp"

#include <cstdint>

namespace handrig::rig_loop {

/// Fills every field of `sample` the record knows. Does not allocate.
void fill_sample(const control::CycleRecord& record, std::uint64_t cycle, record::ManipulationSample& sample) noexcept;
/// Overwrites the object's actual pose with the plant's (in W) [m].
void fill_plant_truth(const plant::HandState& truth, record::ManipulationSample& sample) noexcept;

}  // namespace handrig::rig_loop
