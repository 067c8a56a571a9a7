#include "core/cascade_controller.hpp"

#include <cmath>
#include <limits>

namespace quadtune {

CascadeController::CascadeController(const Airframe& airframe, const CascadeParams& params)
    : airframe_(airframe), params_((ValidateFields(params), params)), schedule_(params.loop_rates_hz),
      actuation_(airframe), px4_allocation_(airframe),
      ardupilot_motors_(airframe) {
  Reset();
}

void CascadeController::Reset() {
  const LoopRates& rates = params_.loop_rates_hz;
  const double dt_velocity = 1.0 / rates.position_hz;
  velocity_loop_ = VelocityLoop(params_.velocity, dt_velocity);
  const PidGains* gains[] = {&params_.rate_roll, &params_.rate_pitch, &params_.rate_yaw};
  const PidLimits& rate_limits = params_.rate_limits;
  for (int i = 0; i < 3; ++i) rate_pid_[i] = Pid(*gains[i], rate_limits, 1.0 / rates.rate_hz);
  // thrust_form ardupilot: AC_PID as AC_AttitudeControl_Multi::rate_controller_run runs it, in the
  // simulator's units (the gains export divides by A): target filtered at the FLTT export writes, D on the
  // filtered error, |I| <= integrator_limit (ATC_RAT_*_IMAX), the integrator frozen on the motors' limit
  // flags, and no output clamp (rate_limits.output_limit is not ArduPilot's): AP_MotorsMatrix fits it.
  for (int i = 0; i < 3; ++i) {
    ardupilot_rate_pid_[i] = AcPid({.p = gains[i]->kp, .i = gains[i]->ki, .d = gains[i]->kd,
                                    .imax = rate_limits.integrator_limit,
                                    .target_filter_hz = kArduPilotRateTargetFilterHz[i],
                                    .derivative_filter_hz = rate_limits.derivative_cutoff_rad_s / (2.0 * M_PI)});
  }
  ardupilot_limits_ = {};
  // thrust_form px4: PX4's RateControl in the simulator's units (K = 1, FF = 0, INT_LIM = integrator_limit,
  // D through the 2nd-order Butterworth at derivative_cutoff, which export writes as IMU_DGYRO_CUTOFF),
  // and no output clamp: PX4 has none, its allocator saturates.
  std::array<Px4RateAxis, 3> px4_axes;
  for (int i = 0; i < 3; ++i) {
    px4_axes[static_cast<std::size_t>(i)] = {.p = gains[i]->kp, .i = gains[i]->ki, .d = gains[i]->kd, .ff = 0.0,
                                             .k = 1.0, .integrator_limit = rate_limits.integrator_limit};
  }
  px4_rate_law_ = Px4RateLaw(px4_axes, rates.rate_hz, rate_limits.derivative_cutoff_rad_s / (2.0 * M_PI));
  tick_ = 0;
  thrust_and_tilt_ = {};
  actuation_.Reset();
  px4_command_.setConstant(airframe_.HoverSpeed());
  telemetry_ = {};
}

Eigen::Vector4d CascadeController::Update(const PlantState& state, const Setpoint& setpoint,
                                          const LoopInjection& injection) {
  const EulerAngles attitude = EulerFromQuaternion(state.attitude_WB);
  if (schedule_.AttitudeDue(tick_)) {
    if (schedule_.PositionDue(tick_)) {
      // Position P → velocity setpoint (§2.2), velocity PID → thrust and tilt (§2.3–§2.4).
      telemetry_.velocity_sp_W_m_s =
          params_.position_p_1_s.cwiseProduct(setpoint.position_W_m - state.position_W_m);
      thrust_and_tilt_ =
          velocity_loop_.Update(telemetry_.velocity_sp_W_m_s, state.velocity_W_m_s, attitude, airframe_,
                                               injection.acceleration_W_m_s2);
      telemetry_.acceleration_sp_W_m_s2 = velocity_loop_.acceleration_sp_W_m_s2();
    }
    // An attitude override (LoopInjection, inner-loop steps) replaces the tilt and yaw flown; the thrust stays.
    ThrustAndTilt tilt_sp = thrust_and_tilt_;
    double yaw_sp = setpoint.yaw_rad;
    ApplyAttitudeOverride(injection, tilt_sp, yaw_sp);
    telemetry_.attitude_sp_rad = {tilt_sp.roll_sp_rad, tilt_sp.pitch_sp_rad, yaw_sp};
    if (params_.velocity.thrust_form == ThrustForm::kPx4) {
      // PX4's attitude controller on the thrust direction and the yaw setpoint (core/px4_form_controller),
      // with PX4's defaults MC_YAW_WEIGHT 0.4 and MC_*RATE_MAX 220/220/200 deg/s; an attitude override is
      // the quaternion of its Euler angles (AttitudeFromEuler).
      const Px4Parameters px4_defaults;
      const Eigen::Vector4d q_sp = injection.attitude_sp_rad
                                       ? AttitudeFromEuler(*injection.attitude_sp_rad)
                                       : AttitudeFromBodyZ(velocity_loop_.px4_thrust_sp().normalized(), yaw_sp);
      telemetry_.rate_sp_B_rad_s = Px4AttitudeRateSetpoint(state.attitude_WB, q_sp, params_.attitude_p_1_s,
                                                           px4_defaults.yaw_weight, px4_defaults.rate_max_rad_s);
    } else if (params_.velocity.thrust_form == ThrustForm::kArduPilot) {
      // ArduPilot's angle loop (core/ardupilot_form_controller ArduPilotAttitudeRateTarget:
      // AC_AttitudeControl::attitude_controller_run_quat, thrust vector and heading errors, the plain angle P
      // that ATC_ACCEL_*_MAX = 0 selects, as export writes) instead of Euler errors.
      telemetry_.rate_sp_B_rad_s = ArduPilotAttitudeRateTarget(
          state.attitude_WB, state.rate_B_rad_s, tilt_sp.roll_sp_rad, tilt_sp.pitch_sp_rad, yaw_sp,
          params_.attitude_p_1_s, Eigen::Vector3d::Zero(), 1.0 / params_.loop_rates_hz.attitude_hz);
    } else {
      // Attitude P on Euler errors → Euler-rate setpoint → body-rate setpoint (§2.5).
      const Eigen::Vector3d attitude_error = AttitudeError(tilt_sp, yaw_sp, attitude);
      telemetry_.rate_sp_B_rad_s =
          BodyRatesFromEulerRates(attitude, params_.attitude_p_1_s.cwiseProduct(attitude_error));
    }
    // A rate override (acro-like inner-loop steps) replaces the attitude loop's output.
    if (injection.rate_sp_B_rad_s) telemetry_.rate_sp_B_rad_s = *injection.rate_sp_B_rad_s;
  }
  // Body-rate PID → angular acceleration → torque (§2.6) → allocation.
  Eigen::Vector3d& u = telemetry_.angular_acceleration_sp_B_rad_s2;
  if (params_.velocity.thrust_form == ThrustForm::kArduPilot) {
    const double dt = 1.0 / params_.loop_rates_hz.rate_hz;
    const bool limited[3] = {ardupilot_limits_.roll, ardupilot_limits_.pitch, ardupilot_limits_.yaw};
    for (int i = 0; i < 3; ++i) {
      u[i] = ardupilot_rate_pid_[i].Update(telemetry_.rate_sp_B_rad_s[i], state.rate_B_rad_s[i], dt, limited[i]);
    }
  } else if (params_.velocity.thrust_form == ThrustForm::kPx4) {
    u = px4_rate_law_.Update(telemetry_.rate_sp_B_rad_s, state.rate_B_rad_s);
  } else {
    for (int i = 0; i < 3; ++i) u[i] = rate_pid_[i].Update(telemetry_.rate_sp_B_rad_s[i], state.rate_B_rad_s[i]);
  }
  telemetry_.thrust_sp_N = thrust_and_tilt_.thrust_N;
  ++tick_;
  if (params_.velocity.thrust_form == ThrustForm::kPx4) {
    // Corrected Eq. 20 torque, then PX4's multirotor allocator (core/px4_form_controller Px4Allocation:
    // ControlAllocationSequentialDesaturation, MC_AIRMODE 0) instead of the Mixer's desaturation.
    const Eigen::Vector3d torque = TorqueFromAngularAcceleration(
        u + injection.angular_acceleration_B_rad_s2, state.rate_B_rad_s, NetRotorSpeed(airframe_, px4_command_),
        airframe_);
    px4_command_ = px4_allocation_.RotorSpeeds(px4_allocation_.Allocate(
        torque.cwiseQuotient(px4_allocation_.torque_per_unit_Nm()),
        thrust_and_tilt_.thrust_N / px4_allocation_.thrust_per_unit_N()));
    return px4_command_;
  }
  if (params_.velocity.thrust_form == ThrustForm::kArduPilot) {
    // ArduPilot's rate-loop outputs are motor inputs (torque / torque per unit, the ArduPilot-form
    // controller's scaling), mixed by AP_MotorsMatrix::output_armed_stabilizing (ArduPilotMotors::Mix)
    // with MOT_THST_HOVER = m g / the four rotors' full thrust, instead of the Mixer's desaturation.
    const Eigen::Vector3d rpy_in = (u + injection.angular_acceleration_B_rad_s2)
                                       .cwiseProduct(airframe_.inertia_kg_m2)
                                       .cwiseQuotient(ardupilot_motors_.torque_per_unit_Nm());
    const double per_unit = ardupilot_motors_.thrust_per_unit_N();
    const Eigen::Vector4d speeds = ardupilot_motors_.SpeedsOfThrust(
        ardupilot_motors_.Mix(thrust_and_tilt_.thrust_N / per_unit, rpy_in,
                              airframe_.mass_kg * airframe_.gravity_m_s2 / per_unit, &ardupilot_limits_));
    velocity_loop_.set_throttle_limited(ardupilot_limits_.throttle_lower || ardupilot_limits_.throttle_upper);
    return speeds;
  }
  return actuation_.Command(thrust_and_tilt_.thrust_N, u + injection.angular_acceleration_B_rad_s2,
                            state.rate_B_rad_s);
}

}  // namespace quadtune
