#pragma once
// Joint servo dynamics of the fingers: one motor + servo loop per joint, integrated by SUNDIALS
// CVODE over each SYNC interval. Per joint (all quantities on the joint side of the gear):
//
//   J q'' + b q' = tau_motor + tau_ext + tau_stop
//   v_cmd     = sat_vmax( qd_ref + (Kp / Kd) (q_ref - q) )   position mode
//             = sat_vmax( qd_ref )                            velocity mode
//   tau_motor = sat_taumax( Kd (v_cmd - q') )
//
// i.e. a cascade of a proportional position loop feeding a velocity loop, the usual structure of
// joint DSP servo boards. Without an active limit it is exactly the linear PD servo
//   J q'' + (b + Kd) q' + Kp q = Kp q_ref + Kd qd_ref,
// whose step response is the classic second-order one (w_n = sqrt(Kp/J), zeta = (b+Kd)/(2 sqrt(Kp J))).
// The velocity limit bounds the speed a position step is tracked with, the torque limit the
// acceleration. tau_stop is a stiff spring-damper beyond the joint limits (the mechanical stops);
// references are clamped to the limits.

#include <cstdint>
#include <memory>
#include <span>

namespace handrig::joint_servo {

/// Defaults: a geared joint of a small industrial arm (Motoman K-3S-like): a rotor inertia of
/// 2.5e-5 kg m^2 through a 100:1 gear gives J = 0.25 kg m^2 at the joint; the servo's bandwidth is
/// w_n = sqrt(Kp / J) = 200 rad/s with zeta = (b + Kd) / (2 sqrt(Kp J)) = 0.8. With Kp = 1e4 N m/rad
/// a fingertip of the default hand yielded 0.067 mm under 13 N in the equator grasp.
struct JointServoParams {
  double inertia_kg_m2{0.25};                 ///< J: rotor + link inertia reflected to the joint
  double viscous_damping_n_m_s_per_rad{2.0};  ///< b: bearing and gear friction
  double kp_n_m_per_rad{1.0e4};               ///< position gain
  double kd_n_m_s_per_rad{78.0};              ///< velocity gain (> 0)
  double torque_limit_n_m{100.0};             ///< |tau_motor| <= this
  double velocity_limit_rad_per_s{2.0};       ///< |v_cmd| <= this
  double lower_limit_rad{-3.0};               ///< mechanical stop
  double upper_limit_rad{3.0};                ///< mechanical stop
  double stop_stiffness_n_m_per_rad{1.0e6};   ///< spring of the mechanical stop
  double stop_damping_n_m_s_per_rad{2.0e3};   ///< damper of the mechanical stop (only when beyond)
};

/// How CVODE integrates the bank.
enum class ServoMethod : std::uint8_t {
  /// Adams-Moulton with fixed-point iteration: no matrix at all. The servo's poles are at about
  /// 200 rad/s and a mechanical stop's at about 2000 rad/s, so at the steps the accuracy asks for
  /// (tens of microseconds) the problem is not stiff, and this is 3 to 5 times cheaper. Default.
  adams_fixed_point,
  /// BDF with Newton iteration on a dense matrix and the analytic Jacobian: for stiff variants
  /// (much stiffer stops, much smaller inertias).
  bdf_newton_dense,
};

/// How the set-points and loads of one SYNC act over the interval.
enum class InputHold : std::uint8_t {
  /// Held constant over the interval, as sent: a step is a step. Each change is a discontinuity,
  /// across which CVODE is restarted (CVodeReInit), which costs a new start-up every SYNC.
  zero_order,
  /// Ramped linearly from the previous SYNC's value to this one's over the interval, as joint
  /// servo boards interpolate streamed set-points: the right-hand side stays continuous in time,
  /// CVODE keeps its order and step size, and the reference lags the command by one SYNC. Default.
  first_order,
};

struct ServoIntegratorConfig {
  ServoMethod method{ServoMethod::adams_fixed_point};
  InputHold input_hold{InputHold::first_order};
  double relative_tolerance{1e-6};
  double absolute_tolerance_rad{1e-8};  ///< for positions (5 nm at 0.5 m); velocities use it per second
  long max_internal_steps{5000};        ///< per SYNC interval
};

enum class JointCommandMode : std::uint8_t { position, velocity };

/// One joint's set-point for the next SYNC interval (held constant over it).
struct JointCommand {
  JointCommandMode mode{JointCommandMode::position};
  double position_rad{0.0};          ///< q_ref (position mode)
  double velocity_rad_per_s{0.0};    ///< qd_ref (feed-forward in position mode)
};

enum class ServoStatus : std::uint8_t { ok, invalid_argument, integration_failed };

/// A bank of independent joints integrated as one CVODE system (state: q then q', 2n values).
/// Allocates at construction only; advance() does not allocate.
class JointServoBank {
 public:
  /// Throws std::invalid_argument on a bad parameter, std::runtime_error if CVODE set-up fails.
  JointServoBank(std::span<const JointServoParams> joints, const ServoIntegratorConfig& config);
  ~JointServoBank();
  JointServoBank(const JointServoBank&) = delete;
  JointServoBank& operator=(const JointServoBank&) = delete;
  JointServoBank(JointServoBank&&) noexcept;
  JointServoBank& operator=(JointServoBank&&) noexcept;

  [[nodiscard]] std::size_t size() const noexcept;
  /// Sets the state [rad], [rad/s] (spans of size()), holds it as the command, restarts the clock
  /// at 0 and the integrator's history, so that a run after reset() replays bit for bit.
  void reset(std::span<const double> positions_rad, std::span<const double> velocities_rad_per_s);
  /// Integrates over dt_s [s] with the commands and external joint torques [N m] (e.g. J^T F of
  /// the contact wrench) held or ramped over the interval (see InputHold). Spans must have size()
  /// entries. A change of a joint's mode is always a restart (zero-order) for that change.
  ServoStatus advance(double dt_s, std::span<const JointCommand> commands,
                      std::span<const double> external_torques_n_m) noexcept;

  [[nodiscard]] double time_s() const noexcept;
  [[nodiscard]] std::span<const double> positions_rad() const noexcept;
  [[nodiscard]] std::span<const double> velocities_rad_per_s() const noexcept;
  /// tau_motor [N m] at the end of the last interval.
  [[nodiscard]] std::span<const double> motor_torques_n_m() const noexcept;
  /// CVODE's internal steps taken so far (cost diagnostics).
  [[nodiscard]] long internal_steps() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace handrig::joint_servo
