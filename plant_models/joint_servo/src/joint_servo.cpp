#include "handrig/joint_servo/joint_servo.hpp"

#include "handrig/sundials/handles.hpp"

#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace handrig::joint_servo {

namespace {

using sundials::ContextPtr;
using sundials::CvodePtr;
using sundials::LinearSolverPtr;
using sundials::MatrixPtr;
using sundials::VectorPtr;
using sundials::NonlinearSolverPtr;

void check(int flag, const char* what) {
  if (flag < 0) throw std::runtime_error{std::string{"JointServoBank: "} + what + " failed, flag " +
                                         std::to_string(flag)};
}

void validate(const JointServoParams& p) {
  if (!(p.inertia_kg_m2 > 0.0)) throw std::invalid_argument{"JointServoParams: inertia must be > 0"};
  if (!(p.kd_n_m_s_per_rad > 0.0)) throw std::invalid_argument{"JointServoParams: kd must be > 0"};
  if (!(p.kp_n_m_per_rad >= 0.0) || !(p.viscous_damping_n_m_s_per_rad >= 0.0))
    throw std::invalid_argument{"JointServoParams: kp and damping must be >= 0"};
  if (!(p.torque_limit_n_m > 0.0) || !(p.velocity_limit_rad_per_s > 0.0))
    throw std::invalid_argument{"JointServoParams: torque and velocity limits must be > 0"};
  if (!(p.lower_limit_rad < p.upper_limit_rad))
    throw std::invalid_argument{"JointServoParams: lower limit must be below upper limit"};
}

}  // namespace

struct JointServoBank::Impl {
  std::vector<JointServoParams> params;
  std::vector<JointCommand> commands;        // reached at the end of the current interval
  std::vector<JointCommand> previous;        // at its start (first-order hold)
  std::vector<double> external_torques;      // [N m], reached at the end of the interval
  std::vector<double> previous_torques;      // [N m], at its start (first-order hold)
  std::vector<double> motor_torques;         // [N m], at the end of the last interval
  ServoIntegratorConfig config{};
  double time{0.0};
  double interval_start{0.0};
  double interval_length{1.0};
  long steps_before_reinit{0};
  bool needs_reinit{true};
  // Declaration order: the context first, so that it is destroyed last.
  ContextPtr context;
  VectorPtr state;  // [q_0..q_(n-1), qd_0..qd_(n-1)]
  VectorPtr tolerances;
  MatrixPtr matrix;
  LinearSolverPtr solver;
  NonlinearSolverPtr nonlinear_solver;
  CvodePtr cvode;  // last: freed first, before the solvers it uses

  [[nodiscard]] std::size_t n() const { return params.size(); }

  // The servo law of one joint: returns tau_motor and whether each saturation is inactive (for the
  // Jacobian).
  struct Law {
    double torque{0.0};
    bool velocity_linear{true};
    bool torque_linear{true};
  };
  // The fraction of the interval elapsed at t, in [0, 1] (always 1 for a zero-order hold).
  [[nodiscard]] double ramp(double t) const {
    if (config.input_hold == InputHold::zero_order) return 1.0;
    return std::clamp((t - interval_start) / interval_length, 0.0, 1.0);
  }

  [[nodiscard]] Law law(std::size_t i, double q, double qd, double s) const {
    const JointServoParams& p{params[i]};
    const JointCommand& c{commands[i]};
    const JointCommand& c0{previous[i]};
    Law out{};
    double v_cmd{c0.velocity_rad_per_s + s * (c.velocity_rad_per_s - c0.velocity_rad_per_s)};
    if (c.mode == JointCommandMode::position) {
      const double q_cmd{c0.position_rad + s * (c.position_rad - c0.position_rad)};
      const double q_ref{std::clamp(q_cmd, p.lower_limit_rad, p.upper_limit_rad)};
      v_cmd += (p.kp_n_m_per_rad / p.kd_n_m_s_per_rad) * (q_ref - q);
    } else {
      out.velocity_linear = false;  // no dependence on q
    }
    const double vmax{p.velocity_limit_rad_per_s};
    if (v_cmd > vmax || v_cmd < -vmax) {
      v_cmd = std::clamp(v_cmd, -vmax, vmax);
      out.velocity_linear = false;
    }
    const double tau{p.kd_n_m_s_per_rad * (v_cmd - qd)};
    const double tmax{p.torque_limit_n_m};
    out.torque = std::clamp(tau, -tmax, tmax);
    out.torque_linear = (tau <= tmax && tau >= -tmax);
    return out;
  }

  [[nodiscard]] double stop_torque(std::size_t i, double q, double qd) const {
    const JointServoParams& p{params[i]};
    if (q > p.upper_limit_rad)
      return -p.stop_stiffness_n_m_per_rad * (q - p.upper_limit_rad) - p.stop_damping_n_m_s_per_rad * qd;
    if (q < p.lower_limit_rad)
      return -p.stop_stiffness_n_m_per_rad * (q - p.lower_limit_rad) - p.stop_damping_n_m_s_per_rad * qd;
    return 0.0;
  }

  static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user) {
    const auto* self{static_cast<const Impl*>(user)};
    const sunrealtype* x{N_VGetArrayPointer(y)};
    sunrealtype* dx{N_VGetArrayPointer(ydot)};
    const std::size_t n{self->n()};
    const double s{self->ramp(t)};
    for (std::size_t i{0}; i < n; ++i) {
      const double q{x[i]};
      const double qd{x[n + i]};
      const JointServoParams& p{self->params[i]};
      const double load{self->previous_torques[i] + s * (self->external_torques[i] - self->previous_torques[i])};
      const double tau{self->law(i, q, qd, s).torque + load + self->stop_torque(i, q, qd) -
                       p.viscous_damping_n_m_s_per_rad * qd};
      dx[i] = qd;
      dx[n + i] = tau / p.inertia_kg_m2;
    }
    return 0;
  }

  // The analytic Jacobian of rhs: block-diagonal per joint, piecewise constant. Saves CVODE the
  // 2n extra right-hand-side calls of a difference-quotient Jacobian.
  static int jacobian(sunrealtype t, N_Vector y, N_Vector /*fy*/, SUNMatrix jac, void* user,
                      N_Vector /*tmp1*/, N_Vector /*tmp2*/, N_Vector /*tmp3*/) {
    const auto* self{static_cast<const Impl*>(user)};
    const sunrealtype* x{N_VGetArrayPointer(y)};
    const std::size_t n{self->n()};
    SUNMatZero(jac);
    for (std::size_t i{0}; i < n; ++i) {
      const auto ii{static_cast<sunindextype>(i)};
      const auto ni{static_cast<sunindextype>(n + i)};
      const double q{x[i]};
      const double qd{x[n + i]};
      const JointServoParams& p{self->params[i]};
      const Law l{self->law(i, q, qd, self->ramp(t))};
      double dq{0.0};
      double dqd{-p.viscous_damping_n_m_s_per_rad};
      if (l.torque_linear) {
        dqd -= p.kd_n_m_s_per_rad;
        if (l.velocity_linear) dq -= p.kp_n_m_per_rad;
      }
      if (q > p.upper_limit_rad || q < p.lower_limit_rad) {
        dq -= p.stop_stiffness_n_m_per_rad;
        dqd -= p.stop_damping_n_m_s_per_rad;
      }
      SM_ELEMENT_D(jac, ii, ni) = 1.0;
      SM_ELEMENT_D(jac, ni, ii) = dq / p.inertia_kg_m2;
      SM_ELEMENT_D(jac, ni, ni) = dqd / p.inertia_kg_m2;
    }
    return 0;
  }

  void update_motor_torques() {
    const sunrealtype* x{N_VGetArrayPointer(state.get())};
    for (std::size_t i{0}; i < n(); ++i) motor_torques[i] = law(i, x[i], x[n() + i], 1.0).torque;
  }
};

JointServoBank::JointServoBank(std::span<const JointServoParams> joints,
                               const ServoIntegratorConfig& config)
    : impl_{std::make_unique<Impl>()} {
  if (joints.empty()) throw std::invalid_argument{"JointServoBank: no joints"};
  for (const JointServoParams& p : joints) validate(p);
  if (!(config.relative_tolerance > 0.0) || !(config.absolute_tolerance_rad > 0.0))
    throw std::invalid_argument{"ServoIntegratorConfig: tolerances must be > 0"};
  Impl& m{*impl_};
  m.params.assign(joints.begin(), joints.end());
  m.commands.assign(joints.size(), JointCommand{});
  m.previous.assign(joints.size(), JointCommand{});
  m.external_torques.assign(joints.size(), 0.0);
  m.previous_torques.assign(joints.size(), 0.0);
  m.motor_torques.assign(joints.size(), 0.0);
  m.config = config;
  const auto n{static_cast<sunindextype>(joints.size())};

  SUNContext ctx{nullptr};
  check(SUNContext_Create(nullptr, &ctx), "SUNContext_Create");
  m.context.reset(ctx);
  m.state.reset(N_VNew_Serial(2 * n, ctx));
  m.tolerances.reset(N_VNew_Serial(2 * n, ctx));
  if (!m.state || !m.tolerances) throw std::runtime_error{"JointServoBank: N_VNew_Serial failed"};
  sunrealtype* x{N_VGetArrayPointer(m.state.get())};
  sunrealtype* tol{N_VGetArrayPointer(m.tolerances.get())};
  for (std::size_t i{0}; i < joints.size(); ++i) {
    // Start at rest at the commanded default (0) clamped into the limits.
    x[i] = std::clamp(0.0, joints[i].lower_limit_rad, joints[i].upper_limit_rad);
    x[joints.size() + i] = 0.0;
    m.commands[i].position_rad = x[i];
    m.previous[i].position_rad = x[i];
    tol[i] = config.absolute_tolerance_rad;
    tol[joints.size() + i] = config.absolute_tolerance_rad;  // [rad/s]
  }
  const bool adams{config.method == ServoMethod::adams_fixed_point};
  m.cvode.reset(CVodeCreate(adams ? CV_ADAMS : CV_BDF, ctx));
  if (!m.cvode) throw std::runtime_error{"JointServoBank: CVodeCreate failed"};
  void* mem{m.cvode.get()};
  check(CVodeInit(mem, &Impl::rhs, 0.0, m.state.get()), "CVodeInit");
  check(CVodeSVtolerances(mem, config.relative_tolerance, m.tolerances.get()), "CVodeSVtolerances");
  check(CVodeSetUserData(mem, &m), "CVodeSetUserData");
  check(CVodeSetMaxNumSteps(mem, config.max_internal_steps), "CVodeSetMaxNumSteps");
  if (adams) {
    // No Anderson acceleration (0): plain fixed-point iteration converges fast at these steps.
    m.nonlinear_solver.reset(SUNNonlinSol_FixedPoint(m.state.get(), 0, ctx));
    if (!m.nonlinear_solver) throw std::runtime_error{"JointServoBank: SUNNonlinSol_FixedPoint failed"};
    check(CVodeSetNonlinearSolver(mem, m.nonlinear_solver.get()), "CVodeSetNonlinearSolver");
  } else {
    m.matrix.reset(SUNDenseMatrix(2 * n, 2 * n, ctx));
    if (!m.matrix) throw std::runtime_error{"JointServoBank: SUNDenseMatrix failed"};
    m.solver.reset(SUNLinSol_Dense(m.state.get(), m.matrix.get(), ctx));
    if (!m.solver) throw std::runtime_error{"JointServoBank: SUNLinSol_Dense failed"};
    check(CVodeSetLinearSolver(mem, m.solver.get(), m.matrix.get()), "CVodeSetLinearSolver");
    check(CVodeSetJacFn(mem, &Impl::jacobian), "CVodeSetJacFn");
  }
  m.needs_reinit = true;
}

JointServoBank::~JointServoBank() = default;
JointServoBank::JointServoBank(JointServoBank&&) noexcept = default;
JointServoBank& JointServoBank::operator=(JointServoBank&&) noexcept = default;

std::size_t JointServoBank::size() const noexcept { return impl_->n(); }

void JointServoBank::reset(std::span<const double> positions_rad,
                           std::span<const double> velocities_rad_per_s) {
  Impl& m{*impl_};
  if (positions_rad.size() != m.n() || velocities_rad_per_s.size() != m.n())
    throw std::invalid_argument{"JointServoBank::reset: span sizes must equal size()"};
  sunrealtype* x{N_VGetArrayPointer(m.state.get())};
  for (std::size_t i{0}; i < m.n(); ++i) {
    x[i] = positions_rad[i];
    x[m.n() + i] = velocities_rad_per_s[i];
    m.commands[i] = JointCommand{JointCommandMode::position, positions_rad[i], 0.0};
    m.previous[i] = m.commands[i];
    m.external_torques[i] = 0.0;
    m.previous_torques[i] = 0.0;
  }
  // The clock restarts too: the ramp's (t - t0) / dt must see the same numbers in a replay.
  m.time = 0.0;
  m.update_motor_torques();
  m.needs_reinit = true;
}

ServoStatus JointServoBank::advance(double dt_s, std::span<const JointCommand> commands,
                                    std::span<const double> external_torques_n_m) noexcept {
  Impl& m{*impl_};
  if (!(dt_s > 0.0) || commands.size() != m.n() || external_torques_n_m.size() != m.n())
    return ServoStatus::invalid_argument;
  const bool first_order{m.config.input_hold == InputHold::first_order};
  for (std::size_t i{0}; i < m.n(); ++i) {
    const JointCommand& c{commands[i]};
    const JointCommand& old{m.commands[i]};
    // Zero-order hold: each change is a discontinuity of the right-hand side, across which a
    // multistep method must restart rather than extrapolate its history. First-order hold: the
    // ramp starts where the last one ended, so the right-hand side stays continuous; only a
    // change of mode (position <-> velocity loop) is a jump.
    const bool changed{c.mode != old.mode || c.position_rad != old.position_rad ||
                       c.velocity_rad_per_s != old.velocity_rad_per_s ||
                       external_torques_n_m[i] != m.external_torques[i]};
    if (c.mode != old.mode || (!first_order && changed)) m.needs_reinit = true;
    m.previous[i] = (c.mode != old.mode) ? c : old;
    m.previous_torques[i] = m.external_torques[i];
    m.commands[i] = c;
    m.external_torques[i] = external_torques_n_m[i];
  }
  m.interval_start = m.time;
  m.interval_length = dt_s;
  void* mem{m.cvode.get()};
  if (m.needs_reinit) {
    long steps{0};
    CVodeGetNumSteps(mem, &steps);
    m.steps_before_reinit += steps;  // CVodeReInit zeroes CVODE's own counters
    if (CVodeReInit(mem, m.time, m.state.get()) < 0) return ServoStatus::integration_failed;
    m.needs_reinit = false;
  }
  const double t_end{m.time + dt_s};
  if (CVodeSetStopTime(mem, t_end) < 0) return ServoStatus::integration_failed;
  sunrealtype t_reached{m.time};
  const int flag{CVode(mem, t_end, m.state.get(), &t_reached, CV_NORMAL)};
  if (flag < 0) {
    m.needs_reinit = true;
    return ServoStatus::integration_failed;
  }
  // Keep our clock exact (t_end), not CVODE's rounded one, so that a run is reproducible from the
  // sequence of dt alone.
  m.time = t_end;
  m.update_motor_torques();
  return ServoStatus::ok;
}

double JointServoBank::time_s() const noexcept { return impl_->time; }

std::span<const double> JointServoBank::positions_rad() const noexcept {
  return {N_VGetArrayPointer(impl_->state.get()), impl_->n()};
}
std::span<const double> JointServoBank::velocities_rad_per_s() const noexcept {
  return {N_VGetArrayPointer(impl_->state.get()) + impl_->n(), impl_->n()};
}
std::span<const double> JointServoBank::motor_torques_n_m() const noexcept {
  return impl_->motor_torques;
}
long JointServoBank::internal_steps() const noexcept {
  long steps{0};
  CVodeGetNumSteps(impl_->cvode.get(), &steps);
  return impl_->steps_before_reinit + steps;
}

}  // namespace handrig::joint_servo
