#include "core/cascade_paper_form.hpp"

namespace quadtune {

CascadePaperForm::CascadePaperForm(const Airframe& airframe, const CascadeParams& params)
    : params_(params), actuation_(airframe) {
  Reset();
}

void CascadePaperForm::Reset() {
  const PidGains* gains[] = {&params_.rate_roll, &params_.rate_pitch, &params_.rate_yaw};
  for (int i = 0; i < 3; ++i) rate_pid_[i] = Pid(*gains[i], params_.rate_limits, 1.0 / params_.loop_rates_hz.rate_hz);
  actuation_.Reset();
}

Eigen::Vector3d CascadePaperForm::RateSetpoint(const PlantState&, const EulerAngles& attitude,
                                               const ThrustAndTilt& tilt_sp, double yaw_sp_rad, const LoopInjection&,
                                               const VelocityLoop&) {
  // Attitude P on Euler errors → Euler-rate setpoint → body-rate setpoint (§2.5).
  const Eigen::Vector3d attitude_error = AttitudeError(tilt_sp, yaw_sp_rad, attitude);
  return BodyRatesFromEulerRates(attitude, params_.attitude_p_1_s.cwiseProduct(attitude_error));
}

Eigen::Vector3d CascadePaperForm::AngularAcceleration(const Eigen::Vector3d& rate_sp_B_rad_s,
                                                      const Eigen::Vector3d& rate_B_rad_s) {
  Eigen::Vector3d u;
  for (int i = 0; i < 3; ++i) u[i] = rate_pid_[i].Update(rate_sp_B_rad_s[i], rate_B_rad_s[i]);
  return u;
}

Eigen::Vector4d CascadePaperForm::Command(double thrust_N, const Eigen::Vector3d& angular_acceleration_B_rad_s2,
                                          const Eigen::Vector3d& rate_B_rad_s, VelocityLoop&) {
  // Corrected Eq. 20 torque with the last command's gyroscopic term, then the Mixer's desaturation (§2.6–§2.7).
  return actuation_.Command(thrust_N, angular_acceleration_B_rad_s2, rate_B_rad_s);
}

}  // namespace quadtune
