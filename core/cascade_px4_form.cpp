#include "core/cascade_px4_form.hpp"

#include <array>
#include <cmath>

namespace quadtune {

CascadePx4Form::CascadePx4Form(const Airframe& airframe, const CascadeParams& params, const Px4Parameters& px4)
    : airframe_(airframe), params_(params), yaw_weight_(px4.yaw_weight), rate_max_rad_s_(px4.rate_max_rad_s),
      allocation_(airframe) {
  Reset();
}

void CascadePx4Form::Reset() {
  // PX4's RateControl in the simulator's units (K = 1, FF = 0, INT_LIM = integrator_limit, D through the
  // 2nd-order Butterworth at derivative_cutoff, which export writes as IMU_DGYRO_CUTOFF), and no output
  // clamp: PX4 has none, its allocator saturates.
  const PidGains* gains[] = {&params_.rate_roll, &params_.rate_pitch, &params_.rate_yaw};
  const PidLimits& limits = params_.rate_limits;
  std::array<Px4RateAxis, 3> axes;
  for (int i = 0; i < 3; ++i) {
    axes[static_cast<std::size_t>(i)] = {.p = gains[i]->kp, .i = gains[i]->ki, .d = gains[i]->kd, .ff = 0.0,
                                         .k = 1.0, .integrator_limit = limits.integrator_limit};
  }
  rate_law_ = Px4RateLaw(axes, params_.loop_rates_hz.rate_hz, limits.derivative_cutoff_rad_s / (2.0 * M_PI));
  command_.setConstant(airframe_.HoverSpeed());
}

Eigen::Vector3d CascadePx4Form::RateSetpoint(const PlantState& state, const EulerAngles&, const ThrustAndTilt&,
                                             double yaw_sp_rad, const LoopInjection& injection,
                                             const VelocityLoop& velocity_loop) {
  const Eigen::Vector4d q_sp = injection.attitude_sp_rad
                                   ? AttitudeFromEuler(*injection.attitude_sp_rad)
                                   : AttitudeFromBodyZ(velocity_loop.px4_thrust_sp().normalized(), yaw_sp_rad);
  return Px4AttitudeRateSetpoint(state.attitude_WB, q_sp, params_.attitude_p_1_s, yaw_weight_, rate_max_rad_s_);
}

Eigen::Vector3d CascadePx4Form::AngularAcceleration(const Eigen::Vector3d& rate_sp_B_rad_s,
                                                    const Eigen::Vector3d& rate_B_rad_s) {
  return rate_law_.Update(rate_sp_B_rad_s, rate_B_rad_s);
}

Eigen::Vector4d CascadePx4Form::Command(double thrust_N, const Eigen::Vector3d& angular_acceleration_B_rad_s2,
                                        const Eigen::Vector3d& rate_B_rad_s, VelocityLoop&) {
  const Eigen::Vector3d torque = TorqueFromAngularAcceleration(angular_acceleration_B_rad_s2, rate_B_rad_s,
                                                               NetRotorSpeed(airframe_, command_), airframe_);
  command_ = allocation_.RotorSpeeds(allocation_.Allocate(torque.cwiseQuotient(allocation_.torque_per_unit_Nm()),
                                                          thrust_N / allocation_.thrust_per_unit_N()));
  return command_;
}

}  // namespace quadtune
