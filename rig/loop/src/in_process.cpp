#include "handrig/rig_loop/in_process.hpp"

#include <chrono>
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

InitialGrasp paper_initial_grasp(const hand::HandGeometry& geometry) {
  return nearest_finger_grasp(geometry, manip::paper_experiment_contacts());
}

InitialGrasp nearest_finger_grasp(const hand::HandGeometry& geometry,
                                  const std::array<manip::Vec2, hand::kFingers>& contacts) {
  InitialGrasp grasp{};
  std::array<bool, hand::kFingers> taken{};
  for (std::size_t finger{0}; finger < hand::kFingers; ++finger) {
    std::size_t best{hand::kFingers};
    for (std::size_t c{0}; c < hand::kFingers; ++c) {
      if (taken[c]) continue;
      if (best == hand::kFingers || angular_distance(contacts[c](1), geometry.base_angles_rad[finger]) <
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

bool same_geometry(const hand::HandGeometry& a, const hand::HandGeometry& b) {
  return a.links.shoulder_height_m == b.links.shoulder_height_m && a.links.upper_arm_m == b.links.upper_arm_m &&
         a.links.forearm_m == b.links.forearm_m && a.links.wrist_to_tip_m == b.links.wrist_to_tip_m &&
         a.links.sensor_to_tip_m == b.links.sensor_to_tip_m && a.base_radius_m == b.base_radius_m &&
         a.base_angles_rad == b.base_angles_rad && a.lower_limits_rad == b.lower_limits_rad &&
         a.upper_limits_rad == b.upper_limits_rad;
}

// The controller's model of the hand and the object against the plant: taken as given, never
// patched here (one place sets them: rig_resolve::in_process_config).
void check_controller_models_plant(const InProcessConfig& c) {
  const control::GraspControllerConfig& k = c.controller;
  const plant::HandPlantConfig& p = c.plant;
  require_same(same_geometry(k.geometry, p.geometry), "geometry", "plant.geometry");
  require_same(k.manipulation.object_radius_m == p.world.object_radius_m, "manipulation.object_radius_m",
               "plant.world.object_radius_m");
  require_same(k.manipulation.fingertip_radius_m == p.world.fingertip_radius_m, "manipulation.fingertip_radius_m",
               "plant.world.fingertip_radius_m");
  require_same(k.object_mass_kg == p.world.object_mass_kg, "object_mass_kg", "plant.world.object_mass_kg");
  require_same(k.gravity_m_s2 == p.world.gravity_m_per_s2, "gravity_m_s2", "plant.world.gravity_m_per_s2");
  require_same(k.manipulation.joints.cycle_s == p.sync_period_s, "manipulation.joints.cycle_s", "plant.sync_period_s");
  require_same(k.motion.object_start_w.translation == c.grasp.object_center_w_m &&
                   k.motion.object_start_w.rotation == kin::Mat3::Identity(),
               "motion.object_start_w", "grasp.object_center_w_m (identity orientation)");
  // The plant's codes are p.tactile.bits wide over full_scale_pressure_pa; the estimator reads
  // them at pascal_per_count. Equal to rounding (the scale is a quotient on one side).
  const double plant_pa_per_code =
      p.tactile.full_scale_pressure_pa / static_cast<double>((1U << static_cast<unsigned>(p.tactile.bits)) - 1U);
  require_same(std::abs(k.manipulation.tactile.pascal_per_count - plant_pa_per_code) <= 1e-12 * plant_pa_per_code,
               "manipulation.tactile.pascal_per_count", "plant.tactile (full_scale_pressure_pa / (2^bits - 1))");
}

}  // namespace

InProcessRun::InProcessRun(const InProcessConfig& config) : config_{config}, end_{end_rule_config(config)} {
  check_controller_models_plant(config);
  plant_ = std::make_unique<plant::HandPlant>(config.plant);

  std::array<hand::ContactSite, hand::kFingers> sites{};
  for (std::size_t i{0}; i < hand::kFingers; ++i)
    sites[i] = hand::object_chart_site(config.grasp.alpha_o[i](0), config.grasp.alpha_o[i](1));
  const auto& world{config.plant.world};
  const std::array<hand::FingerJoints, hand::kFingers> q0{
      hand::solve_grasp(plant_->model(), config.grasp.object_center_w_m, world.object_radius_m,
                        world.fingertip_radius_m, sites, config.grasp.squeeze_depth_m)};
  plant::RigidBodyState object{};
  object.position_m = config.grasp.object_center_w_m;
  plant_->reset(object, q0);
  command_ = plant::hold(q0);
  controller_ = std::make_unique<control::GraspController>(config.controller);
}

InProcessRun::~InProcessRun() = default;

void InProcessRun::set_force_sensor_silent(std::size_t finger, bool silent, bool lost) noexcept {
  if (finger >= hand::kFingers) return;
  ft_silent_[finger] = silent;
  ft_lost_[finger] = silent && lost;
}

bool InProcessRun::step() noexcept {
  const double period{plant_->config().sync_period_s};
  if (cycle_ > 0) {
    // SYNC k: the plant advances under the commands of cycle k-1 and is sampled.
    if (plant_->step(command_) != plant::PlantStatus::kOk) {
      plant_failed_ = true;
      end_.stop("the plant's integration failed");
      return false;
    }
  }
  const plant::HandState& state{plant_->state()};
  inputs_.time_s = static_cast<double>(cycle_) * period;
  const bool new_scan{cycle_ % config_.tactile_period_cycles == 0};
  for (std::size_t i{0}; i < hand::kFingers; ++i) {
    const plant::FingerState& f{state.fingers[i]};
    control::FingerReadings& r{inputs_.fingers[i]};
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
  const auto compute_start{std::chrono::steady_clock::now()};
  record_ = &controller_->step(inputs_);
  controller_compute_us_ =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - compute_start).count();
  for (std::size_t i{0}; i < hand::kFingers; ++i) {
    const control::FingerCommandOut& out{record_->commands[i]};
    plant::FingerCommand& cmd{command_.fingers[i]};
    if (!out.send) {
      // No command: a CSP drive holds its last set-point; a CSV drive's RPDO watchdog stops it.
      if (out.mode == manip::CommandMode::Velocity) {
        for (auto& j : cmd.joints) {
          j.mode = plant::JointCommandMode::kVelocity;
          j.velocity_rad_per_s = 0.0;
        }
      }
      continue;
    }
    for (int j{0}; j < hand::kFingerJoints; ++j) {
      plant::JointCommand& jc{cmd.joints[static_cast<std::size_t>(j)]};
      if (out.mode == manip::CommandMode::Velocity) {
        jc.mode = plant::JointCommandMode::kVelocity;
        jc.velocity_rad_per_s = out.velocity_rad_s(j);
      } else {
        // CSP carries positions only: no velocity feed-forward, as on the bus.
        jc.mode = plant::JointCommandMode::kPosition;
        jc.position_rad = out.position_rad(j);
        jc.velocity_rad_per_s = 0.0;
      }
    }
  }
  ++cycle_;

  // Cycle k read the plant after k steps: its sync is k.
  return !end_.observe(inputs_.time_s, static_cast<std::uint64_t>(cycle_ - 1), record_->decision);
}

InProcessSample InProcessRun::sample() const noexcept { return InProcessSample{record_, &plant_->state()}; }
const control::GraspController& InProcessRun::controller() const noexcept { return *controller_; }
const plant::HandPlant& InProcessRun::plant() const noexcept { return *plant_; }

}  // namespace handrig::rig_loop
