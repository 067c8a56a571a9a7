// The cascade's inner loops in the paper form (velocity_pid.thrust_form paper_eq20; docs/controllers.md
// §2.5–§2.7): attitude P on Euler-angle errors → Euler-rate setpoint → body-rate setpoint, the body-rate PID
// (derivative on the measurement), then the corrected Eq. 20 torque and the Mixer's allocation.
// One of the three forms CascadeController flies (core/cascade_px4_form.hpp, core/cascade_ardupilot_form.hpp).
#pragma once

#include <Eigen/Core>

#include "core/airframe.hpp"
#include "core/cascade_params.hpp"
#include "core/control_common.hpp"
#include "core/pid.hpp"
#include "core/velocity_loop.hpp"

namespace quadtune {

class CascadePaperForm {
 public:
  /// `airframe` must outlive this.
  CascadePaperForm(const Airframe& airframe, const CascadeParams& params);
  void Reset();

  /// The attitude loop: body-rate setpoint [rad/s] for the tilt and yaw setpoints at the measured attitude.
  Eigen::Vector3d RateSetpoint(const PlantState& state, const EulerAngles& attitude, const ThrustAndTilt& tilt_sp,
                               double yaw_sp_rad, const LoopInjection& injection, const VelocityLoop& velocity_loop);
  /// The rate loop: angular-acceleration setpoint [rad/s²].
  Eigen::Vector3d AngularAcceleration(const Eigen::Vector3d& rate_sp_B_rad_s, const Eigen::Vector3d& rate_B_rad_s);
  /// Rotor speed commands [rad/s] for the collective thrust and the angular acceleration.
  Eigen::Vector4d Command(double thrust_N, const Eigen::Vector3d& angular_acceleration_B_rad_s2,
                          const Eigen::Vector3d& rate_B_rad_s, VelocityLoop& velocity_loop);

 private:
  CascadeParams params_;
  Actuation actuation_;
  Pid rate_pid_[3];
};

}  // namespace quadtune
