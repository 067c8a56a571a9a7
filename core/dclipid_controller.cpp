#include "core/dclipid_controller.hpp"

#include <cmath>
#include <stdexcept>

#include "core/elementary_functions.hpp"

namespace quadtune {

void DclipidParams::Validate() const {
  ValidateFields(*this);
  if (!(error_small_rad_s < error_large_rad_s)) {
    throw std::invalid_argument("hsic.error_large_rad_s: expected a value above hsic.error_small_rad_s (" +
                                std::to_string(error_small_rad_s) + "), found " +
                                std::to_string(error_large_rad_s));
  }
}

HsicParams DclipidParams::Hsic(int axis) const {
  const PidGains& g = axis == 0 ? rate_roll : axis == 1 ? rate_pitch : rate_yaw;
  return {.kp = g.kp, .ki = g.ki, .kd = g.kd, .k1 = k1, .k2 = k2, .error_small_rad_s = error_small_rad_s,
          .error_large_rad_s = error_large_rad_s, .output_limit_rad_s2 = output_limit_rad_s2, .preset = preset};
}

Eigen::Vector3d TanhLaw(const Eigen::Vector3d& error, const Eigen::Vector3d& gain,
                        const Eigen::Vector3d& limit) {
  Eigen::Vector3d y;
  for (int i = 0; i < 3; ++i) y[i] = limit[i] * Tanh(gain[i] * error[i] / limit[i]);
  return y;
}

DclipidController::DclipidController(const Airframe& airframe, const DclipidParams& params)
    : airframe_(airframe), params_((params.Validate(), params)), schedule_(params.loop_rates_hz),
      actuation_(airframe) {
  Reset();
}

void DclipidController::Reset() {
  const LoopRates& rates = params_.loop_rates_hz;
  velocity_loop_ = VelocityLoop(params_.velocity, 1.0 / rates.position_hz);
  for (int i = 0; i < 3; ++i) hsic_[i] = quadtune::Hsic(params_.Hsic(i), 1.0 / rates.rate_hz);
  tick_ = 0;
  thrust_and_tilt_ = {};
  actuation_.Reset();
  telemetry_ = {};
}

Eigen::Vector4d DclipidController::Update(const PlantState& state, const Setpoint& setpoint,
                                          const LoopInjection& injection) {
  const EulerAngles attitude = EulerFromQuaternion(state.attitude_WB);
  if (schedule_.AttitudeDue(tick_)) {
    if (schedule_.PositionDue(tick_)) {
      telemetry_.velocity_sp_W_m_s = TanhLaw(setpoint.position_W_m - state.position_W_m,
                                             params_.position_gain_1_s, params_.position_speed_limit_m_s);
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
    const Eigen::Vector3d attitude_error = AttitudeError(tilt_sp, yaw_sp, attitude);
    const Eigen::Vector3d euler_rate_sp =
        TanhLaw(attitude_error, params_.attitude_gain_1_s, params_.attitude_rate_limit_rad_s);
    telemetry_.rate_sp_B_rad_s = BodyRatesFromEulerRates(attitude, euler_rate_sp);
    // A rate override (acro-like inner-loop steps) replaces the attitude loop's output.
    if (injection.rate_sp_B_rad_s) telemetry_.rate_sp_B_rad_s = *injection.rate_sp_B_rad_s;
  }
  Eigen::Vector3d& u = telemetry_.angular_acceleration_sp_B_rad_s2;
  for (int i = 0; i < 3; ++i) u[i] = hsic_[i].Update(telemetry_.rate_sp_B_rad_s[i] - state.rate_B_rad_s[i]);
  telemetry_.thrust_sp_N = thrust_and_tilt_.thrust_N;
  ++tick_;
  return actuation_.Command(thrust_and_tilt_.thrust_N, u + injection.angular_acceleration_B_rad_s2,
                            state.rate_B_rad_s);
}

}  // namespace quadtune
