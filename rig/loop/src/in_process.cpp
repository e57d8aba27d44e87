#include "handrig/rig_loop/in_process.hpp"

#include <chrono>
#include <cstdint>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace handrig::rig_loop {
namespace {

double angular_distance(double a, double b) {
  return std::abs(std::remainder(a - b, 2.0 * std::numbers::pi));
}

}  // namespace

InitialGrasp paper_initial_grasp(const hand_description::HandGeometry& geometry) {
  return nearest_finger_grasp(geometry, manipulation::paper_experiment_contacts());
}

InitialGrasp nearest_finger_grasp(const hand_description::HandGeometry& geometry,
                                  const std::array<manipulation::Vec2, hand_description::kFingers>& contacts) {
  InitialGrasp grasp{};
  std::array<bool, hand_description::kFingers> taken{};
  for (std::size_t finger{0}; finger < hand_description::kFingers; ++finger) {
    std::size_t best{hand_description::kFingers};
    for (std::size_t c{0}; c < hand_description::kFingers; ++c) {
      if (taken[c]) continue;
      if (best == hand_description::kFingers || angular_distance(contacts[c](1), geometry.base_angles_rad[finger]) <
                                        angular_distance(contacts[best](1), geometry.base_angles_rad[finger]))
        best = c;
    }
    taken[best] = true;
    grasp.alpha_o[finger] = contacts[best];
  }
  return grasp;
}

namespace {

EndRuleConfig end_rule_config(const InProcessConfig& config) {
  if (config.tactile_period_cycles <= 0) throw std::invalid_argument{"InProcessConfig.tactile_period_cycles must be > 0"};
  if (!(config.max_duration_s > 0.0)) throw std::invalid_argument{"InProcessConfig.max_duration_s must be > 0"};
  if (!(config.run_on_after_fault_s >= 0.0))
    throw std::invalid_argument{"InProcessConfig.run_on_after_fault_s must be >= 0"};
  return EndRuleConfig{.period_s = config.plant.sync_period_s,
                       .max_duration_s = config.max_duration_s,
                       .run_on_after_fault_s = config.run_on_after_fault_s};
}

void require_same(bool same, const char* field, const char* plant_field) {
  if (!same) {
    throw std::invalid_argument{std::string{"InProcessConfig.controller."} + field + " differs from InProcessConfig." +
                                plant_field +
                                ": the controller must model the plant it runs (rig_resolve::in_process_config "
                                "sets both)"};
  }
}

bool same_geometry(const hand_description::HandGeometry& a, const hand_description::HandGeometry& b) {
  return a.links.shoulder_height_m == b.links.shoulder_height_m && a.links.upper_arm_m == b.links.upper_arm_m &&
         a.links.forearm_m == b.links.forearm_m && a.links.wrist_to_tip_m == b.links.wrist_to_tip_m &&
         a.links.sensor_to_tip_m == b.links.sensor_to_tip_m && a.base_radius_m == b.base_radius_m &&
         a.base_angles_rad == b.base_angles_rad && a.lower_limits_rad == b.lower_limits_rad &&
         a.upper_limits_rad == b.upper_limits_rad;
}

// The controller's model of the hand and the object against the plant: taken as given, never
// patched here (one place sets them: rig_resolve::in_process_config).
void check_controller_models_plant(const InProcessConfig& c) {
  const grasp_controller::GraspControllerConfig& k = c.controller;
  const hand_plant::HandPlantConfig& p = c.plant;
  require_same(same_geometry(k.geometry, p.geometry), "geometry", "plant.geometry");
  require_same(k.manipulation.object_radius_m == p.world.object_radius_m, "manipulation.object_radius_m",
               "plant.world.object_radius_m");
  require_same(k.manipulation.fingertip_radius_m == p.world.fingertip_radius_m, "manipulation.fingertip_radius_m",
               "plant.world.fingertip_radius_m");
  // Not the object's mass, nor the friction coefficient: what the controller believes of them is
  // the experiment's to set apart from the truth (controller.object_mass_kg, controller.mu).
  require_same(k.gravity_m_s2 == p.world.gravity_m_per_s2, "gravity_m_s2", "plant.world.gravity_m_per_s2");
  require_same(k.manipulation.joints.cycle_s == p.sync_period_s, "manipulation.joints.cycle_s", "plant.sync_period_s");
  require_same(k.motion.object_start_w.translation == c.grasp.object_center_w_m &&
                   k.motion.object_start_w.rotation == kinematics::Mat3::Identity(),
               "motion.object_start_w", "grasp.object_center_w_m (identity orientation)");
  // The plant's codes are p.tactile.bits wide over full_scale_pressure_pa; the estimator reads
  // them at pascal_per_count. Equal to rounding (the scale is a quotient on one side).
  const double plant_pa_per_code =
      p.tactile.full_scale_pressure_pa / static_cast<double>((1U << static_cast<unsigned>(p.tactile.bits)) - 1U);
  require_same(std::abs(k.manipulation.tactile.pascal_per_count - plant_pa_per_code) <= 1e-12 * plant_pa_per_code,
               "manipulation.tactile.pascal_per_count", "plant.tactile (full_scale_pressure_pa / (2^bits - 1))");
}

}  // namespace

InProcessRun::InProcessRun(const InProcessConfig& config) : config_{config} {
  const EndRuleConfig end{end_rule_config(config)};
  check_controller_models_plant(config);
  hand_ = std::make_unique<PlantHand>(config.plant, config.grasp, config.tactile_period_cycles);
  controller_ = std::make_unique<grasp_controller::GraspController>(config.controller);
  const double period_s{config.plant.sync_period_s};
  const ControlLoopConfig loop{
      .end = end,
      // A controller step longer than the control period would miss the bus's deadline.
      .deadline_us = period_s * 1e6,
      .planned_cycles = static_cast<std::uint64_t>(std::ceil(config.max_duration_s / period_s)) + 2,
      .max_cycles = 0};
  loop_ = std::make_unique<ControlLoop>(loop, *hand_, *controller_, LoopRecord{}, hand_.get());
}

InProcessRun::~InProcessRun() = default;

bool InProcessRun::step() noexcept {
  // The plant keeps its own time; the loop's is the same cycles x period.
  const auto now = std::chrono::microseconds{
      std::llround(static_cast<double>(loop_->cycles()) * config_.plant.sync_period_s * 1e6)};
  return loop_->cycle(now);
}

InProcessSample InProcessRun::sample() const noexcept {
  return InProcessSample{loop_->last_record(), &hand_->plant().state()};
}

}  // namespace handrig::rig_loop
