#include "handrig/rig_loop/plant_hand.hpp"

#include <stdexcept>

namespace handrig::rig_loop {

namespace {

int checked_tactile_period(int cycles) {
  if (cycles <= 0) throw std::invalid_argument{"PlantHand: tactile_period_cycles must be > 0"};
  return cycles;
}

}  // namespace

PlantHand::PlantHand(const hand_plant::HandPlantConfig& plant, const InitialGrasp& grasp, int tactile_period_cycles)
    : plant_{std::make_unique<hand_plant::HandPlant>(plant)},
      charts_{TruthCharts::of(plant)},
      tactile_period_cycles_{checked_tactile_period(tactile_period_cycles)} {
  std::array<hand_description::ContactSite, hand_description::kFingers> sites{};
  for (std::size_t i{0}; i < hand_description::kFingers; ++i)
    sites[i] = hand_description::object_chart_site(grasp.alpha_o[i](0), grasp.alpha_o[i](1));
  const auto& world{plant.world};
  const std::array<hand_description::FingerJoints, hand_description::kFingers> q0{hand_description::solve_grasp(
      plant_->model(), grasp.object_center_w_m, world.object_radius_m, world.fingertip_radius_m, sites,
      grasp.squeeze_depth_m)};
  contact_world::RigidBodyState object{};
  object.position_m = grasp.object_center_w_m;
  plant_->reset(object, q0);
  command_ = hand_plant::hold(q0);
}

PlantHand::~PlantHand() = default;

void PlantHand::start(std::chrono::microseconds /*now*/) noexcept {}

void PlantHand::set_force_sensor_silent(std::size_t finger, bool silent, bool lost) noexcept {
  if (finger >= hand_description::kFingers) return;
  ft_silent_[finger] = silent;
  ft_lost_[finger] = silent && lost;
}

grasp_controller::HandRead PlantHand::read(std::chrono::microseconds /*now*/, grasp_controller::ControllerInputs& inputs) noexcept {
  grasp_controller::HandRead out{};
  // Read k (from 0) sees the plant after k steps: SYNC k advances it under the commands of
  // cycle k - 1, then it is sampled.
  const std::uint64_t steps{reads_};
  const bool new_scan{reads_ % static_cast<std::uint64_t>(tactile_period_cycles_) == 0};
  // Only a step whose scan this read passes on computes the tactile images (TactileScan).
  if (steps > 0 && plant_->step(command_, new_scan ? hand_plant::TactileScan::sample : hand_plant::TactileScan::skip) !=
                       hand_plant::PlantStatus::ok) {
    out.failure = "the plant's integration failed";
    return out;
  }
  const hand_plant::HandState& state{plant_->state()};
  inputs.time_s = static_cast<double>(steps) * plant_->config().sync_period_s;
  for (std::size_t i{0}; i < hand_description::kFingers; ++i) {
    const hand_plant::FingerState& f{state.fingers[i]};
    grasp_controller::FingerReadings& r{inputs.fingers[i]};
    r.q_rad = f.position_rad;
    r.joints_fresh = true;
    r.wrench_fresh = !ft_silent_[i];
    if (!ft_silent_[i]) {
      r.wrench_s = f.ft.wrench;
      r.wrench_saturated = f.ft.saturated_mask != 0;
    }
    r.wrench_fault = false;
    if (new_scan) {
      r.tactile = f.tactile;
      r.tactile_valid = true;
    }
    r.health.operational = !ft_lost_[i];
    r.health.lost = ft_lost_[i];
    r.health.faulted = false;
  }
  ++reads_;
  out.ready = true;
  out.sync = steps;
  return out;
}

void PlantHand::write(std::chrono::microseconds /*now*/, const grasp_controller::CycleRecord* record) noexcept {
  if (record == nullptr) return;
  for (std::size_t i{0}; i < hand_description::kFingers; ++i) {
    const grasp_controller::FingerCommandOut& out{record->commands[i]};
    hand_plant::FingerCommand& cmd{command_.fingers[i]};
    if (!out.send) {
      if (out.mode == manipulation::CommandMode::velocity) {
        for (auto& j : cmd.joints) {
          j.mode = joint_servo::JointCommandMode::velocity;
          j.velocity_rad_per_s = 0.0;
        }
      }
      continue;
    }
    for (int j{0}; j < hand_description::kFingerJoints; ++j) {
      joint_servo::JointCommand& jc{cmd.joints[static_cast<std::size_t>(j)]};
      if (out.mode == manipulation::CommandMode::velocity) {
        jc.mode = joint_servo::JointCommandMode::velocity;
        jc.velocity_rad_per_s = out.velocity_rad_s(j);
      } else {
        jc.mode = joint_servo::JointCommandMode::position;
        jc.position_rad = out.position_rad(j);
        jc.velocity_rad_per_s = 0.0;
      }
    }
  }
}

const rig_record::PlantTruthSample* PlantHand::truth(std::uint64_t sync) noexcept {
  fill_plant_truth(plant_->state(), charts_, sync, truth_);
  return &truth_;
}

}  // namespace handrig::rig_loop
