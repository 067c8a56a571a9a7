#include "core/cascade_ardupilot_form.hpp"

#include <cmath>

namespace quadtune {

CascadeArduPilotForm::CascadeArduPilotForm(const Airframe& airframe, const CascadeParams& params)
    : airframe_(airframe), params_(params), motors_(airframe) {
  Reset();
}

void CascadeArduPilotForm::Reset() {
  // AC_PID in the simulator's units (the gains export divides by A): target filtered at the FLTT export
  // writes, D on the filtered error, |I| <= integrator_limit (ATC_RAT_*_IMAX), and no output clamp
  // (rate_limits.output_limit is not ArduPilot's): AP_MotorsMatrix fits it.
  const PidGains* gains[] = {&params_.rate_roll, &params_.rate_pitch, &params_.rate_yaw};
  const PidLimits& limits = params_.rate_limits;
  for (int i = 0; i < 3; ++i) {
    rate_pid_[i] = AcPid({.p = gains[i]->kp, .i = gains[i]->ki, .d = gains[i]->kd, .imax = limits.integrator_limit,
                          .target_filter_hz = kArduPilotRateTargetFilterHz[i],
                          .derivative_filter_hz = limits.derivative_cutoff_rad_s / (2.0 * M_PI)});
  }
  limits_ = {};
}

Eigen::Vector3d CascadeArduPilotForm::RateSetpoint(const PlantState& state, const EulerAngles&,
                                                   const ThrustAndTilt& tilt_sp, double yaw_sp_rad,
                                                   const LoopInjection&, const VelocityLoop&) {
  return ArduPilotAttitudeRateTarget(state.attitude_WB, state.rate_B_rad_s, tilt_sp.roll_sp_rad, tilt_sp.pitch_sp_rad,
                                     yaw_sp_rad, params_.attitude_p_1_s, Eigen::Vector3d::Zero(),
                                     1.0 / params_.loop_rates_hz.attitude_hz);
}

Eigen::Vector3d CascadeArduPilotForm::AngularAcceleration(const Eigen::Vector3d& rate_sp_B_rad_s,
                                                          const Eigen::Vector3d& rate_B_rad_s) {
  const double dt = 1.0 / params_.loop_rates_hz.rate_hz;
  const bool limited[3] = {limits_.roll, limits_.pitch, limits_.yaw};
  Eigen::Vector3d u;
  for (int i = 0; i < 3; ++i) u[i] = rate_pid_[i].Update(rate_sp_B_rad_s[i], rate_B_rad_s[i], dt, limited[i]);
  return u;
}

Eigen::Vector4d CascadeArduPilotForm::Command(double thrust_N, const Eigen::Vector3d& angular_acceleration_B_rad_s2,
                                              const Eigen::Vector3d&, VelocityLoop& velocity_loop) {
  // The rate loops' outputs are motor inputs (torque / torque per unit, the ArduPilot-form controller's
  // scaling), mixed with MOT_THST_HOVER = m g / the four rotors' full thrust.
  const Eigen::Vector3d rpy_in = angular_acceleration_B_rad_s2.cwiseProduct(airframe_.inertia_kg_m2)
                                     .cwiseQuotient(motors_.torque_per_unit_Nm());
  const double per_unit = motors_.thrust_per_unit_N();
  const Eigen::Vector4d speeds = motors_.SpeedsOfThrust(
      motors_.Mix(thrust_N / per_unit, rpy_in, airframe_.mass_kg * airframe_.gravity_m_s2 / per_unit, &limits_));
  velocity_loop.set_throttle_limited(limits_.throttle_lower || limits_.throttle_upper);
  return speeds;
}

}  // namespace quadtune
