#include "core/cascade_controller.hpp"

namespace quadtune {

CascadeController::InnerLoops CascadeController::InnerLoopsOfForm(const Airframe& airframe,
                                                                  const CascadeParams& params) {
  switch (params.velocity.thrust_form) {
    case ThrustForm::kPx4: return CascadePx4Form(airframe, params);
    case ThrustForm::kArduPilot: return CascadeArduPilotForm(airframe, params);
    case ThrustForm::kPaperEq20: break;
  }
  return CascadePaperForm(airframe, params);
}

CascadeController::CascadeController(const Airframe& airframe, const CascadeParams& params)
    : airframe_(airframe), params_((ValidateFields(params), params)), schedule_(params.loop_rates_hz),
      inner_loops_(InnerLoopsOfForm(airframe, params)) {
  Reset();
}

void CascadeController::Reset() {
  velocity_loop_ = VelocityLoop(params_.velocity, 1.0 / params_.loop_rates_hz.position_hz);
  std::visit([](auto& form) { form.Reset(); }, inner_loops_);
  tick_ = 0;
  thrust_and_tilt_ = {};
  telemetry_ = {};
}

Eigen::Vector4d CascadeController::Update(const PlantState& state, const Setpoint& setpoint,
                                          const LoopInjection& injection) {
  return std::visit(
      [&](auto& form) -> Eigen::Vector4d {
        const EulerAngles attitude = EulerFromQuaternion(state.attitude_WB);
        if (schedule_.AttitudeDue(tick_)) {
          if (schedule_.PositionDue(tick_)) {
            // Position P → velocity setpoint (§2.2), velocity PID → thrust and tilt (§2.3–§2.4).
            telemetry_.velocity_sp_W_m_s =
                params_.position_p_1_s.cwiseProduct(setpoint.position_W_m - state.position_W_m);
            thrust_and_tilt_ = velocity_loop_.Update(telemetry_.velocity_sp_W_m_s, state.velocity_W_m_s, attitude,
                                                     airframe_, injection.acceleration_W_m_s2);
            telemetry_.acceleration_sp_W_m_s2 = velocity_loop_.acceleration_sp_W_m_s2();
          }
          // An attitude override (LoopInjection, inner-loop steps) replaces the tilt and yaw flown; the thrust
          // stays.
          ThrustAndTilt tilt_sp = thrust_and_tilt_;
          double yaw_sp = setpoint.yaw_rad;
          ApplyAttitudeOverride(injection, tilt_sp, yaw_sp);
          telemetry_.attitude_sp_rad = {tilt_sp.roll_sp_rad, tilt_sp.pitch_sp_rad, yaw_sp};
          telemetry_.rate_sp_B_rad_s = form.RateSetpoint(state, attitude, tilt_sp, yaw_sp, injection, velocity_loop_);
          // A rate override (acro-like inner-loop steps) replaces the attitude loop's output.
          if (injection.rate_sp_B_rad_s) telemetry_.rate_sp_B_rad_s = *injection.rate_sp_B_rad_s;
        }
        // Body-rate loop → angular acceleration → torque (§2.6) → allocation, in the form's own laws.
        telemetry_.angular_acceleration_sp_B_rad_s2 = form.AngularAcceleration(telemetry_.rate_sp_B_rad_s,
                                                                               state.rate_B_rad_s);
        telemetry_.thrust_sp_N = thrust_and_tilt_.thrust_N;
        ++tick_;
        return form.Command(thrust_and_tilt_.thrust_N,
                            telemetry_.angular_acceleration_sp_B_rad_s2 + injection.angular_acceleration_B_rad_s2,
                            state.rate_B_rad_s, velocity_loop_);
      },
      inner_loops_);
}

}  // namespace quadtune
