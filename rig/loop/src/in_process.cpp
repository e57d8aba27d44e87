#include "handrig/rig_loop/in_process.hpp"

#include "handrig/canopen/tactile.hpp"

#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>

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

InProcessRun::InProcessRun(const InProcessConfig& config) : config_{config} {
  if (config.tactile_period_cycles <= 0) throw std::invalid_argument{"InProcessConfig.tactile_period_cycles must be > 0"};
  if (!(config.max_duration_s > 0.0)) throw std::invalid_argument{"InProcessConfig.max_duration_s must be > 0"};
  plant::HandPlantConfig plant_config{config.plant};
  control::GraspControllerConfig controller_config{config.controller};
  if (config.bus_tactile_codes) {
    // The bus carries 8-bit codes of kTactilePressureKpaPerCount: make the plant's array produce
    // exactly those, and tell the estimator their scale.
    plant_config.tactile.bits = 8;
    plant_config.tactile.full_scale_pressure_pa = 255.0 * canopen::kTactilePressureKpaPerCount * 1e3;
    controller_config.manipulation.tactile.pascal_per_count = canopen::kTactilePressureKpaPerCount * 1e3;
  }
  plant_ = std::make_unique<plant::HandPlant>(plant_config);

  std::array<hand::ContactSite, hand::kFingers> sites{};
  for (std::size_t i{0}; i < hand::kFingers; ++i)
    sites[i] = hand::object_chart_site(config.grasp.alpha_o[i](0), config.grasp.alpha_o[i](1));
  const auto& world{plant_config.world};
  const std::array<hand::FingerJoints, hand::kFingers> q0{
      hand::solve_grasp(plant_->model(), config.grasp.object_center_w_m, world.object_radius_m,
                        world.fingertip_radius_m, sites, config.grasp.squeeze_depth_m)};
  plant::RigidBodyState object{};
  object.position_m = config.grasp.object_center_w_m;
  plant_->reset(object, q0);
  command_ = plant::hold(q0);

  controller_config.motion.object_start_w.rotation = kin::Mat3::Identity();
  controller_config.motion.object_start_w.translation = config.grasp.object_center_w_m;
  controller_config.manipulation.object_radius_m = world.object_radius_m;
  controller_config.manipulation.fingertip_radius_m = world.fingertip_radius_m;
  controller_config.geometry = plant_config.geometry;
  controller_config.manipulation.joints.cycle_s = plant_config.sync_period_s;
  controller_config.object_mass_kg = world.object_mass_kg;
  controller_config.gravity_m_s2 = world.gravity_m_per_s2;
  controller_ = std::make_unique<control::GraspController>(controller_config);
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

  const control::Phase phase{record_->decision.phase};
  if (phase == control::Phase::fault) {
    if (fault_since_s_ < 0.0) fault_since_s_ = inputs_.time_s;
    if (inputs_.time_s - fault_since_s_ >= config_.run_on_after_fault_s) return false;
  }
  if (phase == control::Phase::releasing || phase == control::Phase::done) return false;
  return inputs_.time_s + period < config_.max_duration_s;
}

InProcessSample InProcessRun::sample() const noexcept { return InProcessSample{record_, &plant_->state()}; }
const control::GraspController& InProcessRun::controller() const noexcept { return *controller_; }
const plant::HandPlant& InProcessRun::plant() const noexcept { return *plant_; }

}  // namespace handrig::rig_loop
