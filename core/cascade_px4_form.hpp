// The cascade's inner loops in PX4's form (velocity_pid.thrust_form px4; docs/firmware.md §1): PX4's
// attitude controller on the thrust direction and the yaw setpoint (MC_YAW_WEIGHT, MC_*RATE_MAX), PX4's rate
// law (Px4RateLaw: D through the IMU_DGYRO_CUTOFF Butterworth, no output clamp), then the corrected Eq. 20
// torque and PX4's multirotor allocator (ControlAllocationSequentialDesaturation, MC_AIRMODE 0).
// One of the three forms CascadeController flies (core/cascade_paper_form.hpp, core/cascade_ardupilot_form.hpp).
#pragma once

#include <Eigen/Core>

#include "core/airframe.hpp"
#include "core/cascade_params.hpp"
#include "core/control_common.hpp"
#include "core/px4_form_controller.hpp"
#include "core/velocity_loop.hpp"

namespace quadtune {

class CascadePx4Form {
 public:
  /// `airframe` must outlive this. `px4` gives MC_YAW_WEIGHT and MC_*RATE_MAX (PX4's defaults unless set).
  CascadePx4Form(const Airframe& airframe, const CascadeParams& params, const Px4Parameters& px4 = {});
  void Reset();

  /// The attitude loop on the quaternion whose body z is the velocity loop's thrust direction at the yaw
  /// setpoint; an attitude override (LoopInjection) is the quaternion of its Euler angles.
  Eigen::Vector3d RateSetpoint(const PlantState& state, const EulerAngles& attitude, const ThrustAndTilt& tilt_sp,
                               double yaw_sp_rad, const LoopInjection& injection, const VelocityLoop& velocity_loop);
  Eigen::Vector3d AngularAcceleration(const Eigen::Vector3d& rate_sp_B_rad_s, const Eigen::Vector3d& rate_B_rad_s);
  Eigen::Vector4d Command(double thrust_N, const Eigen::Vector3d& angular_acceleration_B_rad_s2,
                          const Eigen::Vector3d& rate_B_rad_s, VelocityLoop& velocity_loop);

 private:
  const Airframe& airframe_;
  CascadeParams params_;
  double yaw_weight_;
  Eigen::Vector3d rate_max_rad_s_;
  Px4Allocation allocation_;
  Px4RateLaw rate_law_;
  Eigen::Vector4d command_ = Eigen::Vector4d::Zero();  // the last one: its net speed is the gyroscopic term's
};

}  // namespace quadtune
