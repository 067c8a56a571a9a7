#include "core/pid_controller.hpp"

#include <cassert>

namespace quadtune {

PidController::PidController(const Airframe& airframe, const PidControllerParams& params)
    : airframe_(airframe),
      params_((ValidateFields(params), params)),
      position_divider_(params.loop_rates_hz.position_hz, params.loop_rates_hz.attitude_hz, "loop_rates_hz.position"),
      actuation_(airframe) {
  Reset();
}

void PidController::Reset() {
  const PidGains* position[] = {&params_.position_x, &params_.position_y, &params_.position_z};
  const PidGains* attitude[] = {&params_.attitude_roll, &params_.attitude_pitch, &params_.attitude_yaw};
  for (int i = 0; i < 3; ++i) {
    position_pid_[i] = Pid(*position[i], params_.position_limits, 1.0 / params_.loop_rates_hz.position_hz);
    attitude_pid_[i] = Pid(*attitude[i], params_.attitude_limits, 1.0 / params_.loop_rates_hz.attitude_hz);
  }
  tick_ = 0;
  thrust_and_tilt_ = {};
  actuation_.Reset();
  telemetry_ = {};
}

Eigen::Vector4d PidController::Update(const PlantState& state, const Setpoint& setpoint,
                                          const LoopInjection& injection) {
  const EulerAngles attitude = EulerFromQuaternion(state.attitude_WB);
  if (position_divider_.Due(tick_)) {
    Eigen::Vector3d acceleration_sp;
    for (int i = 0; i < 3; ++i) {
      acceleration_sp[i] = position_pid_[i].Update(setpoint.position_W_m[i], state.position_W_m[i]);
    }
    thrust_and_tilt_ = ThrustAndTiltFromAcceleration(acceleration_sp + injection.acceleration_W_m_s2, attitude,
                                                     airframe_, params_.tilt_limit_rad);
    telemetry_.acceleration_sp_W_m_s2 = acceleration_sp;
  }
  // Angle PID on Euler angles; its output is taken as the body angular acceleration (small angles).
  // An attitude override (LoopInjection, inner-loop steps) replaces the angles flown; the thrust stays.
  // There is no rate loop, so there is no rate override to honour (LoopInjection::rate_sp_B_rad_s).
  assert(!injection.rate_sp_B_rad_s && "pid has no rate loop: a rate override does not apply");
  telemetry_.attitude_sp_rad = injection.attitude_sp_rad
                                   ? *injection.attitude_sp_rad
                                   : Eigen::Vector3d(thrust_and_tilt_.roll_sp_rad, thrust_and_tilt_.pitch_sp_rad,
                                                     setpoint.yaw_rad);
  const double yaw_sp = telemetry_.attitude_sp_rad[2];
  const double measured[] = {attitude.roll_rad, attitude.pitch_rad, yaw_sp - WrapAngle(yaw_sp - attitude.yaw_rad)};
  Eigen::Vector3d& u = telemetry_.angular_acceleration_sp_B_rad_s2;
  for (int i = 0; i < 3; ++i) u[i] = attitude_pid_[i].Update(telemetry_.attitude_sp_rad[i], measured[i]);
  telemetry_.thrust_sp_N = thrust_and_tilt_.thrust_N;
  ++tick_;
  return actuation_.Command(thrust_and_tilt_.thrust_N, u + injection.angular_acceleration_B_rad_s2,
                            state.rate_B_rad_s);
}

}  // namespace quadtune
