#pragma once
// The controller's cycle record as a row of signals.csv (rig/record's ManipulationSample: the
// object's pose there is always the controller's estimate), and the plant's state as a row of
// plant.csv (rig/record's PlantTruthSample), both in the same units and frames.

#include "handrig/grasp_controller/grasp_controller.hpp"
#include "handrig/manipulation/contact_kinematics.hpp"
#include "handrig/hand_plant/hand_plant.hpp"
#include "handrig/rig_record/manipulation_signals.hpp"
#include "handrig/rig_record/plant_truth.hpp"

#include <cstdint>

namespace handrig::rig_loop {

/// Fills every field of `sample` the record knows; `sync` is the plant step whose readings the
/// cycle used (the key that joins it with plant.csv). Does not allocate.
void fill_sample(const grasp_controller::CycleRecord& record, std::uint64_t cycle, std::uint64_t sync,
                 rig_record::ManipulationSample& sample) noexcept;

/// The charts the truth's contact coordinates and contact frames are read in: the object's and
/// the fingertip's spheres (the plant's radii). Built at set-up (the charts throw on a bad radius).
struct TruthCharts {
  manipulation::SphereChart object;
  manipulation::SphereChart fingertip;
  static TruthCharts of(const hand_plant::HandPlantConfig& plant);
};

/// The plant's state after `sync` steps as a plant.csv row: the object's pose and twist, per
/// finger the contact point, the finger's force on the object in W and in the fingertip's contact
/// frame at the true contact, the depth, the true contact coordinates and the joints. Does not
/// allocate.
void fill_plant_truth(const hand_plant::HandState& state, const TruthCharts& charts, std::uint64_t sync,
                      rig_record::PlantTruthSample& sample) noexcept;

}  // namespace handrig::rig_loop
