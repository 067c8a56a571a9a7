// The velocity loop shared by the cascade and DCLIPID controllers: PID per world axis on
// e = v_sp − v giving a desired acceleration, then collective thrust and roll/pitch setpoints
// (docs/controllers.md §2.3–§2.4) in one of three forms (VelocityLoopParams::thrust_form):
//
//   paper_eq20  ThrustAndTiltFromAcceleration (core/control_common): F = m (g + u_z) / max(cos φ cos θ, 0.5)
//               with the MEASURED roll and pitch (paper Eq. 20 u1); θ_sp, φ_sp tilt the thrust axis along
//               (u_x, u_y, g + u_z); roll and pitch limited each.
//   px4         PX4 PositionControl::_velocityControl and _accelerationControl with MPC_ACC_DECOUPLE = 0
//               (docs/firmware.md §1.5): body z along (u_x, u_y, g + u_z), its TOTAL tilt limited
//               (ControlMath::limitTilt), the collective projected on that DESIRED axis, F = m (g + u_z) /
//               cos(tilt_sp), at least MPC_THR_MIN; then PX4's thrust saturation (vertical first, keeping
//               MPC_THR_XY_MARG for the horizontal, |thrust| <= MPC_THR_MAX, PX4's defaults 0.12 / 1 / 0.3
//               of the four rotors' full thrust), and PX4's velocity integrator: forward Euler, |I_z| <= g,
//               z frozen at the thrust limits, xy tracking anti-reset-windup (VelocityLoop::Px4Update).
//               While the attitude lags a new tilt setpoint the thrust is cos(tilt)/cos(tilt_sp) times
//               paper_eq20's.
//   ardupilot   ArduPilot AC_PosControl (docs/firmware.md §2): the horizontal acceleration limited to
//               g tan(tilt limit), lean angles θ_sp = atan(a_fwd / g), φ_sp = atan(a_right cos θ_sp / g)
//               without the vertical acceleration (decoupled), and the throttle boosted by the MEASURED
//               tilt (AC_AttitudeControl_Multi::get_throttle_boosted): F = m (g + u_z) k / clamp(cos φ cos θ,
//               0.1, 1), k = clamp(10 cos φ cos θ, 0, 1). While climbing at u_z the horizontal acceleration
//               is (g + u_z)/g times paper_eq20's. In VelocityLoop::Update u_z first passes ArduPilot's
//               PSC_ACCZ loop on the measured vertical acceleration (AC_PosControl::update_z_controller),
//               and the velocity PIDs are AC_PIDs (D on the filtered error, as export writes them).
// All three give the same setpoints in hover and for slow manoeuvres; they differ in transients, so gains
// for a firmware should be tuned with its form.
#pragma once

#include <optional>
#include <string_view>

#include <Eigen/Core>

#include "core/airframe.hpp"
#include "core/ardupilot_form_controller.hpp"
#include "core/control_common.hpp"
#include "core/controller_params.hpp"
#include "core/pid.hpp"

namespace quadtune {

/// "paper_eq20", "px4", "ardupilot" (the gains-file spelling).
const char* ThrustFormName(ThrustForm form);
/// The form a gains file names; nullopt for any other text.
std::optional<ThrustForm> ThrustFormFromName(std::string_view name);
/// The names, for messages: "paper_eq20, px4 or ardupilot".
inline constexpr const char* kThrustFormNames = "paper_eq20, px4 or ardupilot";

/// Collective thrust [N] and roll/pitch setpoints [rad] for the acceleration setpoint u (world, without
/// gravity) in `form` (see the top of this file); `attitude` is the measured one (its yaw everywhere).
ThrustAndTilt ThrustAndTiltInForm(ThrustForm form, const Eigen::Vector3d& acceleration_sp_W_m_s2,
                                  const EulerAngles& attitude, const Airframe& airframe, double tilt_limit_rad);

class VelocityLoop {
 public:
  VelocityLoop() = default;
  VelocityLoop(const VelocityLoopParams& params, double dt_s);

  /// @return thrust [N] and roll/pitch setpoints [rad]; also keeps the acceleration setpoint.
  /// `injection_W_m_s2` is added to the PID output (the acceleration setpoint) before the extraction.
  ThrustAndTilt Update(const Eigen::Vector3d& velocity_sp_W_m_s, const Eigen::Vector3d& velocity_W_m_s,
                       const EulerAngles& attitude, const Airframe& airframe,
                       const Eigen::Vector3d& injection_W_m_s2);
  [[nodiscard]] const Eigen::Vector3d& acceleration_sp_W_m_s2() const { return acceleration_sp_; }
  /// thrust_form px4: the normalised thrust vector of the last update (PX4's _thr_sp, ENU), whose
  /// direction is the desired body z for PX4's attitude controller.
  [[nodiscard]] const Eigen::Vector3d& px4_thrust_sp() const { return px4_thrust_; }
  /// thrust_form ardupilot: the motors' limit.throttle_lower || limit.throttle_upper of the last output
  /// (AP_MotorsMatrix::output_armed_stabilizing); while set, the z velocity and PSC_ACCZ integrators only
  /// move towards zero, as AC_PosControl::update_z_controller passes it to AC_PID::update_i.
  void set_throttle_limited(bool limited) { ardupilot_throttle_limited_ = limited; }
  void Reset();

 private:
  ThrustAndTilt ArduPilotUpdate(const Eigen::Vector3d& velocity_sp_W_m_s, const Eigen::Vector3d& velocity_W_m_s,
                                const EulerAngles& attitude, const Airframe& airframe,
                                const Eigen::Vector3d& injection_W_m_s2);
  double ArduPilotAccelZ(double accel_target_z, double velocity_z, const Airframe& airframe);
  ThrustAndTilt Px4Update(const Eigen::Vector3d& velocity_sp_W_m_s, const Eigen::Vector3d& velocity_W_m_s,
                          const EulerAngles& attitude, const Airframe& airframe,
                          const Eigen::Vector3d& injection_W_m_s2);

  VelocityLoopParams params_{};
  double dt_s_ = 1e-3;
  Pid x_, y_, z_;
  // thrust_form px4: PX4's PositionControl velocity-loop memory (_vel_int, _vel_dot).
  Eigen::Vector3d px4_integral_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d px4_velocity_derivative_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d px4_previous_velocity_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d px4_thrust_ = Eigen::Vector3d::UnitZ();
  bool px4_first_ = true;
  // thrust_form ardupilot: AC_PosControl's velocity AC_PIDs (x, y, z) instead of x_, y_, z_.
  AcPid ardupilot_velocity_[3];
  bool ardupilot_throttle_limited_ = false;
  // thrust_form ardupilot: the PSC_ACCZ AC_PID on the measured vertical acceleration.
  AcPid ardupilot_accel_z_;
  double ardupilot_previous_vz_ = 0.0;
  bool ardupilot_accel_first_ = true;
  double tilt_limit_rad_ = 0.0;
  ThrustForm thrust_form_ = ThrustForm::kPaperEq20;
  Eigen::Vector3d acceleration_sp_ = Eigen::Vector3d::Zero();
};

}  // namespace quadtune
