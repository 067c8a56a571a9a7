#include "core/velocity_loop.hpp"

#include <algorithm>
#include <cmath>

#include "core/px4_form_controller.hpp"

namespace quadtune {
namespace {

// PX4's defaults of MPC_THR_MIN, MPC_THR_MAX, MPC_THR_XY_MARG (Px4Parameters, as `quadtune export
// --format px4` writes them).
const Px4Parameters kPx4Defaults{};
const double kPx4ThrustMin = kPx4Defaults.thrust_min;
const double kPx4ThrustMax = kPx4Defaults.thrust_max;
const double kPx4ThrustXyMargin = kPx4Defaults.thrust_xy_margin;

// PX4 PositionControl::_accelerationControl (MPC_ACC_DECOUPLE = 0), ControlMath::limitTilt and the
// thrust saturation of PositionControl::_velocityControl, in ENU (z up). Returns the normalised thrust
// vector (one unit of collective = the four rotors' full thrust, so MPC_THR_HOVER = m g / that).
// PX4/PX4-Autopilot src/modules/mc_pos_control/PositionControl/PositionControl.cpp (docs/firmware.md §1.5):
//   body_z = normalize(-acc_sp.xy, g [+ -acc_sp.z]); limitTilt(body_z, e_z, MPC_TILTMAX_AIR)
//   thrust_ned_z = acc_sp.z * (hover / g) - hover; collective = min(thrust_ned_z / body_z.z, -MPC_THR_MIN)
//   _thr_sp = body_z * collective
//   (_velocityControl) allocated_xy = min(|thr_xy|, MPC_THR_XY_MARG);
//   thr_z = max(thr_z, -sqrt(MPC_THR_MAX^2 - allocated_xy^2)); |thr_xy| <= sqrt(MPC_THR_MAX^2 - thr_z^2)
Eigen::Vector3d Px4AccelerationControl(const Eigen::Vector3d& u, const Airframe& airframe, double tilt_limit_rad) {
  const double g = airframe.gravity_m_s2;
  const double vertical = g + u.z();
  Eigen::Vector3d body_z(u.x(), u.y(), vertical);
  const double norm = body_z.norm();
  body_z = norm > 1e-9 ? Eigen::Vector3d(body_z / norm) : Eigen::Vector3d::UnitZ();
  const double cos_tilt = std::clamp(body_z.z(), -1.0, 1.0);
  if (std::acos(cos_tilt) > tilt_limit_rad) {
    Eigen::Vector3d rejection(body_z.x(), body_z.y(), 0.0);
    if (rejection.squaredNorm() < 1e-12) rejection = Eigen::Vector3d::UnitX();
    body_z = std::cos(tilt_limit_rad) * Eigen::Vector3d::UnitZ() + std::sin(tilt_limit_rad) * rejection.normalized();
  }
  const double hover = airframe.mass_kg * g / airframe.MaxTotalThrust_N();
  const double collective = std::max(vertical * (hover / g) / body_z.z(), kPx4ThrustMin);
  return body_z * collective;
}

Eigen::Vector3d Px4SaturateThrust(Eigen::Vector3d thrust) {
  // Vertical thrust first, keeping MPC_THR_XY_MARG for the horizontal, then the horizontal in what is left.
  const double xy = thrust.head<2>().norm();
  const double allocated_xy = std::min(xy, kPx4ThrustXyMargin);
  thrust.z() = std::min(thrust.z(), std::sqrt(kPx4ThrustMax * kPx4ThrustMax - allocated_xy * allocated_xy));
  const double xy_max_squared = kPx4ThrustMax * kPx4ThrustMax - thrust.z() * thrust.z();
  const double xy_max = xy_max_squared > 0.0 ? std::sqrt(xy_max_squared) : 0.0;
  if (xy > xy_max) thrust.head<2>() *= xy_max / xy;
  return thrust;
}

Eigen::Vector3d Px4NormalisedThrust(const Eigen::Vector3d& u, const Airframe& airframe, double tilt_limit_rad) {
  return Px4SaturateThrust(Px4AccelerationControl(u, airframe, tilt_limit_rad));
}

// The collective [N] and roll/pitch setpoints of a normalised PX4 thrust vector (PositionControl
// thrustToAttitude / ControlMath::bodyzToAttitude) at the measured yaw.
ThrustAndTilt Px4ThrustAndTiltFromThrust(const Eigen::Vector3d& thrust, const EulerAngles& attitude,
                                         const Airframe& airframe) {
  const double collective = thrust.norm();
  const Eigen::Vector3d body_z = collective > 1e-12 ? Eigen::Vector3d(thrust / collective) : Eigen::Vector3d::UnitZ();
  ThrustAndTilt out = TiltOfThrustAxis(body_z, attitude);
  out.thrust_N = collective * airframe.MaxTotalThrust_N();
  return out;
}

ThrustAndTilt Px4ThrustAndTilt(const Eigen::Vector3d& u, const EulerAngles& attitude, const Airframe& airframe,
                               double tilt_limit_rad) {
  return Px4ThrustAndTiltFromThrust(Px4NormalisedThrust(u, airframe, tilt_limit_rad), attitude, airframe);
}

// ArduPilot AC_PosControl::accel_to_lean_angles (after the ANGLE_MAX acceleration limit) and
// AC_AttitudeControl_Multi::get_throttle_boosted, in ENU.
ThrustAndTilt ArduPilotThrustAndTilt(const Eigen::Vector3d& u, const EulerAngles& attitude,
                                     const Airframe& airframe, double tilt_limit_rad) {
  const double g = airframe.gravity_m_s2;
  Eigen::Vector2d horizontal = u.head<2>();
  const double horizontal_max = g * std::tan(tilt_limit_rad);
  if (horizontal.norm() > horizontal_max) horizontal *= horizontal_max / horizontal.norm();
  const double sy = attitude.sin_yaw, cy = attitude.cos_yaw;
  const double forward = horizontal.x() * cy + horizontal.y() * sy;
  const double right = horizontal.x() * sy - horizontal.y() * cy;
  ThrustAndTilt out;
  out.pitch_sp_rad = std::atan(forward / g);
  out.roll_sp_rad = std::atan(right * std::cos(out.pitch_sp_rad) / g);
  const double cos_tilt = attitude.cos_roll * attitude.cos_pitch;
  const double inverted_factor = std::clamp(10.0 * cos_tilt, 0.0, 1.0);
  out.thrust_N = std::clamp(airframe.mass_kg * (g + u.z()) * inverted_factor / std::clamp(cos_tilt, 0.1, 1.0), 0.0,
                            airframe.MaxTotalThrust_N());
  return out;
}

}  // namespace

const char* ThrustFormName(ThrustForm form) {
  switch (form) {
    case ThrustForm::kPx4:
      return "px4";
    case ThrustForm::kArduPilot:
      return "ardupilot";
    case ThrustForm::kPaperEq20:
      break;
  }
  return "paper_eq20";
}

std::optional<ThrustForm> ThrustFormFromName(std::string_view name) {
  for (ThrustForm form : {ThrustForm::kPaperEq20, ThrustForm::kPx4, ThrustForm::kArduPilot}) {
    if (name == ThrustFormName(form)) return form;
  }
  return std::nullopt;
}

ThrustAndTilt ThrustAndTiltInForm(ThrustForm form, const Eigen::Vector3d& u, const EulerAngles& attitude,
                                  const Airframe& airframe, double tilt_limit_rad) {
  switch (form) {
    case ThrustForm::kPx4:
      return Px4ThrustAndTilt(u, attitude, airframe, tilt_limit_rad);
    case ThrustForm::kArduPilot:
      return ArduPilotThrustAndTilt(u, attitude, airframe, tilt_limit_rad);
    case ThrustForm::kPaperEq20:
      break;
  }
  return ThrustAndTiltFromAcceleration(u, attitude, airframe, tilt_limit_rad);
}

VelocityLoop::VelocityLoop(const VelocityLoopParams& params, double dt_s)
    : params_(params),
      dt_s_(dt_s),
      x_(params.x, params.limits, dt_s),
      y_(params.y, params.limits, dt_s),
      z_(params.z, params.limits, dt_s),
      tilt_limit_rad_(params.tilt_limit_rad),
      thrust_form_(params.thrust_form) {
  // thrust_form ardupilot: PSC_VELXY/VELZ as export writes them (IMAX = integrator_limit, FLTE off, FLTD =
  // derivative_cutoff / 2 pi). AC_PID limits only its integrator: the acceleration target is not clamped
  // (AC_PosControl::update_xy_controller / update_z_controller), so velocity_pid.output_limit does not apply.
  const PidGains* axes[] = {&params.x, &params.y, &params.z};
  for (int i = 0; i < 3; ++i) {
    ardupilot_velocity_[i] = AcPid({.p = axes[i]->kp, .i = axes[i]->ki, .d = axes[i]->kd,
                                    .imax = params.limits.integrator_limit,
                                    .derivative_filter_hz = params.limits.derivative_cutoff_rad_s / (2.0 * M_PI)});
  }
}

ThrustAndTilt VelocityLoop::Update(const Eigen::Vector3d& v_sp, const Eigen::Vector3d& v,
                                   const EulerAngles& attitude, const Airframe& airframe,
                                   const Eigen::Vector3d& injection) {
  if (thrust_form_ == ThrustForm::kPx4) return Px4Update(v_sp, v, attitude, airframe, injection);
  if (thrust_form_ == ThrustForm::kArduPilot) return ArduPilotUpdate(v_sp, v, attitude, airframe, injection);
  acceleration_sp_ = {x_.Update(v_sp.x(), v.x()), y_.Update(v_sp.y(), v.y()), z_.Update(v_sp.z(), v.z())};
  return ThrustAndTiltFromAcceleration(acceleration_sp_ + injection, attitude, airframe, tilt_limit_rad_);
}

// thrust_form ardupilot: AC_PosControl's velocity AC_PIDs (update_xy_controller / update_z_controller), D on
// the filtered error, the z integrator frozen on the motors' throttle limit (AC_PID::update_i); then PSC_ACCZ.
ThrustAndTilt VelocityLoop::ArduPilotUpdate(const Eigen::Vector3d& v_sp, const Eigen::Vector3d& v,
                                            const EulerAngles& attitude, const Airframe& airframe,
                                            const Eigen::Vector3d& injection) {
  acceleration_sp_ = {ardupilot_velocity_[0].Update(v_sp.x(), v.x(), dt_s_),
                      ardupilot_velocity_[1].Update(v_sp.y(), v.y(), dt_s_),
                      ardupilot_velocity_[2].Update(v_sp.z(), v.z(), dt_s_, ardupilot_throttle_limited_)};
  Eigen::Vector3d u = acceleration_sp_ + injection;
  u.z() = ArduPilotAccelZ(u.z(), v.z(), airframe);
  return ArduPilotThrustAndTilt(u, attitude, airframe, tilt_limit_rad_);
}

// PX4 PositionControl::_velocityControl (PX4/PX4-Autopilot src/modules/mc_pos_control/PositionControl/
// PositionControl.cpp, docs/firmware.md §1.5), in ENU. Unlike the Pid of the other forms:
//  * the integrator is updated AFTER the output (forward Euler: acc_sp uses the previous _vel_int);
//  * |_vel_int.z| <= g, and no other clamp (velocity_pid.integrator_limit and output_limit are not PX4's
//    and are not applied in this form);
//  * anti-windup: z frozen while the thrust is at MPC_THR_MIN / MPC_THR_MAX in the error's direction;
//    xy tracking anti-reset-windup (Rundqwist 1990) with gain 2 / MPC_XY_VEL_P_ACC on the part of the
//    horizontal acceleration the saturated thrust cannot produce:
//      vel_error.xy -= (2 / P_xy) * (acc_sp.xy - acc_limited.xy); _vel_int += vel_error ∘ I * dt
//  * D on the velocity derivative (the simulator's measured velocity differenced, low-passed at
//    derivative_cutoff_rad_s like MPC_VELD_LP).
ThrustAndTilt VelocityLoop::Px4Update(const Eigen::Vector3d& v_sp, const Eigen::Vector3d& v,
                                      const EulerAngles& attitude, const Airframe& airframe,
                                      const Eigen::Vector3d& injection) {
  const double g = airframe.gravity_m_s2;
  if (px4_first_) {
    px4_previous_velocity_ = v;
    px4_first_ = false;
  }
  const double dn = dt_s_ * params_.limits.derivative_cutoff_rad_s;
  px4_velocity_derivative_ += dn / (1.0 + dn) * ((v - px4_previous_velocity_) / dt_s_ - px4_velocity_derivative_);
  px4_previous_velocity_ = v;
  px4_integral_.z() = std::clamp(px4_integral_.z(), -g, g);
  const Eigen::Vector3d gain_p(params_.x.kp, params_.y.kp, params_.z.kp);
  const Eigen::Vector3d gain_i(params_.x.ki, params_.y.ki, params_.z.ki);
  const Eigen::Vector3d gain_d(params_.x.kd, params_.y.kd, params_.z.kd);
  Eigen::Vector3d v_error = v_sp - v;
  acceleration_sp_ = v_error.cwiseProduct(gain_p) + px4_integral_ - px4_velocity_derivative_.cwiseProduct(gain_d);
  const Eigen::Vector3d u = acceleration_sp_ + injection;
  // Anti-windup in z, on the thrust before the vertical-priority limit, as PX4 checks it.
  const Eigen::Vector3d unsaturated = Px4AccelerationControl(u, airframe, tilt_limit_rad_);
  const Eigen::Vector3d thrust = Px4SaturateThrust(unsaturated);
  if ((unsaturated.z() <= kPx4ThrustMin && v_error.z() <= 0.0) ||
      (unsaturated.z() >= kPx4ThrustMax && v_error.z() >= 0.0)) {
    v_error.z() = 0.0;
  }
  const double hover = airframe.mass_kg * g / airframe.MaxTotalThrust_N();
  const Eigen::Vector2d produced = thrust.head<2>() * (g / hover);
  const Eigen::Vector2d acc_xy = u.head<2>();
  const Eigen::Vector2d limited = acc_xy.squaredNorm() > produced.squaredNorm() ? produced : acc_xy;
  if (gain_p.x() > 0.0) v_error.head<2>() -= (2.0 / gain_p.x()) * (acc_xy - limited);
  px4_integral_ += v_error.cwiseProduct(gain_i) * dt_s_;
  px4_thrust_ = thrust;
  return Px4ThrustAndTiltFromThrust(thrust, attitude, airframe);
}

// thrust_form ardupilot, vertical: AC_PosControl::update_z_controller runs PSC_ACCZ on the acceleration target
// against the measured one (here the velocity differenced at this loop's rate, as the ArduPilot-form controller
// does), throttle = 0.001 (PID + FF target) + MOT_THST_HOVER, with the gains export writes
// (ArduPilotAccelZGains) and the integrator frozen on the motors' throttle limit. Returned as the vertical
// acceleration whose thrust m (g + u_z) is that throttle, for ArduPilotThrustAndTilt's boost.
double VelocityLoop::ArduPilotAccelZ(double accel_target_z, double velocity_z, const Airframe& airframe) {
  const double g = airframe.gravity_m_s2, hover = airframe.mass_kg * g / airframe.MaxTotalThrust_N();
  if (ardupilot_accel_first_) {
    ardupilot_accel_first_ = false;
    ardupilot_previous_vz_ = velocity_z;
    ardupilot_accel_z_ = AcPid(ArduPilotAccelZGains(hover, g));
  }
  const double measured = (velocity_z - ardupilot_previous_vz_) / dt_s_;
  ardupilot_previous_vz_ = velocity_z;
  const double output_d_percent = ardupilot_accel_z_.Update(100.0 * accel_target_z, 100.0 * measured, dt_s_,
                                                            ardupilot_throttle_limited_) +
                                  ardupilot_accel_z_.FeedForward();
  const double throttle = hover + 0.001 * output_d_percent;
  return g * (throttle / hover - 1.0);
}

void VelocityLoop::Reset() {
  for (int i = 0; i < 3; ++i) ardupilot_velocity_[i].Reset();
  ardupilot_throttle_limited_ = false;
  ardupilot_accel_first_ = true;
  x_.Reset();
  y_.Reset();
  z_.Reset();
  px4_integral_.setZero();
  px4_velocity_derivative_.setZero();
  px4_previous_velocity_.setZero();
  px4_thrust_ = Eigen::Vector3d::UnitZ();
  px4_first_ = true;
}

}  // namespace quadtune
