// The cascade's inner loops in ArduPilot's form (velocity_pid.thrust_form ardupilot; docs/firmware.md §2):
// ArduPilot's angle loop (AC_AttitudeControl::attitude_controller_run_quat: thrust-vector and heading errors,
// the plain angle P that ATC_ACCEL_*_MAX = 0 selects), AC_PID rate loops as
// AC_AttitudeControl_Multi::rate_controller_run runs them (target filtered at FLTT, D on the filtered error,
// |I| <= ATC_RAT_*_IMAX, the integrator frozen on the motors' limit flags, no output clamp), then
// AP_MotorsMatrix::output_armed_stabilizing instead of the Mixer.
// One of the three forms CascadeController flies (core/cascade_paper_form.hpp, core/cascade_px4_form.hpp).
#pragma once

#include <Eigen/Core>

#include "core/airframe.hpp"
#include "core/ardupilot_form_controller.hpp"
#include "core/cascade_params.hpp"
#include "core/control_common.hpp"
#include "core/velocity_loop.hpp"

namespace quadtune {

class CascadeArduPilotForm {
 public:
  /// `airframe` must outlive this.
  CascadeArduPilotForm(const Airframe& airframe, const CascadeParams& params);
  void Reset();

  Eigen::Vector3d RateSetpoint(const PlantState& state, const EulerAngles& attitude, const ThrustAndTilt& tilt_sp,
                               double yaw_sp_rad, const LoopInjection& injection, const VelocityLoop& velocity_loop);
  /// The AC_PID rate loops, their integrators frozen on the limit flags of the last Command.
  Eigen::Vector3d AngularAcceleration(const Eigen::Vector3d& rate_sp_B_rad_s, const Eigen::Vector3d& rate_B_rad_s);
  /// Also tells `velocity_loop` whether the throttle is at a limit (its z integrators then only shrink).
  Eigen::Vector4d Command(double thrust_N, const Eigen::Vector3d& angular_acceleration_B_rad_s2,
                          const Eigen::Vector3d& rate_B_rad_s, VelocityLoop& velocity_loop);

 private:
  const Airframe& airframe_;
  CascadeParams params_;
  ArduPilotMotors motors_;
  AcPid rate_pid_[3];
  ArduPilotMotorLimits limits_{};  // the motors' limit flags of the last Command
};

}  // namespace quadtune
