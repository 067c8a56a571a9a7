// Pieces shared by the three controllers (docs/controllers.md §2.4–§2.6): attitude extraction, Euler kinematics,
// the corrected paper Eq. 20 (angular acceleration → torque) and the setpoint / state types.
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>

#include <Eigen/Core>

#include "core/airframe.hpp"
#include "core/controller_params.hpp"
#include "core/elementary_functions.hpp"
#include "core/mixer.hpp"
#include "core/plant.hpp"

namespace quadtune {

struct Setpoint {
  Eigen::Vector3d position_W_m = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
};

/// ZYX Euler angles (R_WB = Rz(ψ)·Ry(θ)·Rx(φ)) with their sines and cosines, read off the rotation
/// matrix so that the controllers need only three inverse trigonometric calls per update.
struct EulerAngles {
  double roll_rad = 0.0, pitch_rad = 0.0, yaw_rad = 0.0;
  double sin_roll = 0.0, cos_roll = 1.0, sin_pitch = 0.0, cos_pitch = 1.0, sin_yaw = 0.0, cos_yaw = 1.0;
};
EulerAngles EulerFromQuaternion(const Eigen::Vector4d& q_WB);

/// The elements of R_WB (paper Eq. 1) that determine the ZYX angles, and sin θ, cos θ from them
/// (shared by EulerFromQuaternion and its lane form in core/cascade_lanes).
struct EulerRotationElements {
  double r11, r21, r31, r32, r33, sin_pitch, cos_pitch;
};
inline EulerRotationElements EulerElementsFromQuaternion(double w, double x, double y, double z) {
  EulerRotationElements e;
  e.r11 = 1.0 - 2.0 * (y * y + z * z);
  e.r21 = 2.0 * (x * y + w * z);
  e.r31 = 2.0 * (x * z - w * y);
  e.r32 = 2.0 * (y * z + w * x);
  e.r33 = 1.0 - 2.0 * (x * x + y * y);
  e.sin_pitch = std::clamp(-e.r31, -1.0, 1.0);
  e.cos_pitch = std::sqrt(e.r32 * e.r32 + e.r33 * e.r33);
  return e;
}
/// Below this cos θ EulerFromQuaternion takes sin/cos of the angles instead of dividing by cos θ.
inline constexpr double kGimbalLockCosPitch = 1e-9;
/// sin φ, cos φ, sin ψ, cos ψ read off the elements (meaningful above kGimbalLockCosPitch).
struct EulerSinCos {
  double sin_roll, cos_roll, sin_yaw, cos_yaw;
};
inline EulerSinCos EulerSinCosFromElements(const EulerRotationElements& r) {
  const double inv = 1.0 / std::sqrt(r.r11 * r.r11 + r.r21 * r.r21);
  return {r.r32 / r.cos_pitch, r.r33 / r.cos_pitch, r.r21 * inv, r.r11 * inv};
}

/// Wraps an angle to (−π, π].
double WrapAngle(double angle_rad);

// ---- The laws of the paper form, one element at a time ----
// Each is written once here and used by the scalar controllers (below and core/*_controller.cpp) and, one lane
// at a time, by core/cascade_lanes.cpp, so that the two stay the same law bit for bit (the operations and their
// order are the law's; the lanes only loop over them).

/// Altitude-priority collective thrust [N], paper Eq. 20 u1 with a guard against cos φ cos θ → 0 (A15):
/// F = m (g + u_z) / max(cos φ cos θ, 0.5), limited to [0, F_max].
inline double AltitudePriorityThrustN(double mass_kg, double gravity_m_s2, double acceleration_z_sp_m_s2,
                                      double cos_roll, double cos_pitch, double max_thrust_N) {
  const double tilt_cosine = std::max(cos_roll * cos_pitch, 0.5);
  return std::clamp(mass_kg * (gravity_m_s2 + acceleration_z_sp_m_s2) / tilt_cosine, 0.0, max_thrust_N);
}

/// A world vector (x, y, z) in the yaw frame of heading ψ: forward along the heading, lateral to its right
/// (the roll setpoint's sign), vertical, and the length of (forward, vertical) that roll's atan2 divides by.
struct ThrustAxisInYawFrame {
  double forward, lateral, vertical, forward_vertical;
};
inline ThrustAxisInYawFrame ThrustAxisInYawFrameOf(double x, double y, double z, double sin_yaw, double cos_yaw) {
  ThrustAxisInYawFrame a;
  a.forward = x * cos_yaw + y * sin_yaw;
  a.lateral = x * sin_yaw - y * cos_yaw;
  a.vertical = z;
  a.forward_vertical = std::sqrt(a.forward * a.forward + a.vertical * a.vertical);
  return a;
}

/// Body rates (p, q, r) from Euler-angle rates (φ̇, θ̇, ψ̇) at roll φ and pitch θ (docs/model.md §1.1).
struct BodyRateElements {
  double p, q, r;
};
inline BodyRateElements BodyRatesFromEulerRateElements(double sin_roll, double cos_roll, double sin_pitch,
                                                       double cos_pitch, double roll_rate, double pitch_rate,
                                                       double yaw_rate) {
  return {roll_rate - sin_pitch * yaw_rate,                            //
          cos_roll * pitch_rate + sin_roll * cos_pitch * yaw_rate,     //
          -sin_roll * pitch_rate + cos_roll * cos_pitch * yaw_rate};
}

/// Corrected paper Eq. 20: the body torque [N m] that gives angular acceleration u under the rigid-body
/// dynamics J ẇ = τ − w × J w − w × (0, 0, h) (docs/model.md §1.5), h = J_r Ω_r the rotors' net angular
/// momentum; inertia J = diag(jx, jy, jz), body rates (p, q, r).
struct TorqueElements {
  double x, y, z;
};
inline TorqueElements TorqueFromAngularAccelerationElements(double jx, double jy, double jz, double p, double q,
                                                            double r, double ux, double uy, double uz, double h) {
  return {jx * ux - q * r * (jy - jz) + h * q,  //
          jy * uy - r * p * (jz - jx) - h * p,  //
          jz * uz - p * q * (jx - jy)};
}

/// Collective thrust and roll/pitch setpoints that realise a desired world acceleration (without
/// gravity) u = (u_x, u_y, u_z) at yaw ψ (docs/controllers.md §2.4, exact inversion of R = Rz·Ry·Rx).
struct ThrustAndTilt {
  double thrust_N = 0.0;
  double roll_sp_rad = 0.0;
  double pitch_sp_rad = 0.0;
};
ThrustAndTilt ThrustAndTiltFromAcceleration(const Eigen::Vector3d& acceleration_sp_W_m_s2,
                                            const EulerAngles& attitude, const Airframe& airframe,
                                            double tilt_limit_rad);

/// Roll and pitch setpoints [rad] (thrust_N left 0) of the attitude whose body z points along `axis_W`
/// (any length > 0) at the measured yaw: ZYX angles, pitch tilting the axis forward in the yaw frame, then
/// roll = asin(lateral/|axis|) = atan2(lateral, |(forward, vertical)|).
/// (Inline: it is on the paper form's hot path.)
inline ThrustAndTilt TiltOfThrustAxis(const Eigen::Vector3d& axis_W, const EulerAngles& attitude) {
  const ThrustAxisInYawFrame a = ThrustAxisInYawFrameOf(axis_W.x(), axis_W.y(), axis_W.z(), attitude.sin_yaw,
                                                        attitude.cos_yaw);
  ThrustAndTilt out;
  out.pitch_sp_rad = Atan2(a.forward, a.vertical);
  out.roll_sp_rad = Atan2(a.lateral, a.forward_vertical);
  return out;
}

/// Body rates (p, q, r) from Euler-angle rates (φ̇, θ̇, ψ̇) at the given attitude (docs/model.md §1.1).
Eigen::Vector3d BodyRatesFromEulerRates(const EulerAngles& attitude, const Eigen::Vector3d& euler_rates);

/// Corrected paper Eq. 20: torque that gives body angular acceleration u_B under the rigid-body
/// dynamics with the gyroscopic term (exact feedback linearisation of §1.5).
Eigen::Vector3d TorqueFromAngularAcceleration(const Eigen::Vector3d& angular_acceleration_sp_B,
                                              const Eigen::Vector3d& rate_B_rad_s,
                                              double net_rotor_speed_rad_s, const Airframe& airframe);

/// Net rotor speed Ω_r = Σ s_i Ω_i for the gyroscopic term.
double NetRotorSpeed(const Airframe& airframe, const Eigen::Vector4d& rotor_speed_rad_s);

}  // namespace quadtune

namespace quadtune {

/// Test signals for a controller's loops; zero and empty in normal runs (every controller's Update
/// defaults it to {}), and then the controllers compute exactly what they compute without it.
/// * Added to loop outputs, to measure loop margins with the loop broken at the plant input
///   (analysis/margins): L(jω) = −U_controller/U_plant at the break point.
/// * Setpoint overrides, to step an inner loop (cost/step_response): only the attitude or the rate
///   setpoint is replaced. The position and velocity loops keep running, so the thrust (and its tilt
///   compensation) is as computed and holds altitude; their tilt and yaw setpoints are then not flown.
///   Read on every attitude-loop update (one branch each), held in between as the loop's own output is.
///   If both are set, the rate override wins. The lane forms (core/cascade_lanes) do not take them.
struct LoopInjection {
  Eigen::Vector3d angular_acceleration_B_rad_s2 = Eigen::Vector3d::Zero();  ///< added to the rate-loop output
  Eigen::Vector3d acceleration_W_m_s2 = Eigen::Vector3d::Zero();            ///< added to the velocity/position-loop output
  /// Acro-like: replaces the attitude loop's output, the body-rate setpoint (p, q, r) [rad/s] that the
  /// rate loop flies. Not applicable to the conventional PID (no rate loop): it must stay empty there.
  std::optional<Eigen::Vector3d> rate_sp_B_rad_s;
  /// Angle-mode-like: replaces the (roll, pitch, yaw) setpoint [rad, ZYX Euler] that the attitude loop
  /// flies (the firmware forms turn it into their quaternion setpoint).
  std::optional<Eigen::Vector3d> attitude_sp_rad;
};

/// The tilt and yaw setpoints the attitude loop flies: the controller's own, or LoopInjection's attitude
/// override (inner-loop steps); the thrust stays the controller's.
inline void ApplyAttitudeOverride(const LoopInjection& injection, ThrustAndTilt& tilt_sp, double& yaw_sp) {
  if (!injection.attitude_sp_rad) return;
  tilt_sp.roll_sp_rad = (*injection.attitude_sp_rad)[0];
  tilt_sp.pitch_sp_rad = (*injection.attitude_sp_rad)[1];
  yaw_sp = (*injection.attitude_sp_rad)[2];
}

/// What a controller commanded internally at its last update (for logs and plots). The setpoints are
/// the controllers' own outputs, before any signal LoopInjection adds; a LoopInjection override shows
/// as the setpoint it replaces (the one flown).
struct ControllerTelemetry {
  Eigen::Vector3d velocity_sp_W_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration_sp_W_m_s2 = Eigen::Vector3d::Zero();  ///< velocity (pid: position) loop output
  Eigen::Vector3d attitude_sp_rad = Eigen::Vector3d::Zero();  ///< (roll, pitch, yaw) setpoint
  Eigen::Vector3d rate_sp_B_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_acceleration_sp_B_rad_s2 = Eigen::Vector3d::Zero();
  double thrust_sp_N = 0.0;
};

/// Runs the outer loops every n-th update of the innermost loop (zero-order hold in between).
class LoopDivider {
 public:
  LoopDivider() = default;
  /// Throws std::invalid_argument unless inner_hz / outer_hz is a whole number ≥ 1.
  LoopDivider(double outer_hz, double inner_hz, const char* what);
  /// True on the updates where the outer loop runs (the first one included).
  [[nodiscard]] bool Due(long inner_tick) const { return inner_tick % every_ == 0; }
  [[nodiscard]] int every() const { return every_; }

 private:
  int every_ = 1;
};

/// Whole-number ratio fast/slow; throws std::invalid_argument naming `what` otherwise.
int WholeRatio(double fast_hz, double slow_hz, const char* what);

/// When the position and attitude loops of a cascade run, counted in rate-loop updates.
class CascadeSchedule {
 public:
  CascadeSchedule() = default;
  /// Throws std::invalid_argument unless rate/attitude and attitude/position are whole numbers.
  explicit CascadeSchedule(const LoopRates& rates);
  [[nodiscard]] bool AttitudeDue(long rate_tick) const { return attitude_.Due(rate_tick); }
  /// Only meaningful on ticks where AttitudeDue() holds.
  [[nodiscard]] bool PositionDue(long rate_tick) const { return position_.Due(rate_tick / attitude_.every()); }

 private:
  LoopDivider position_, attitude_;
};

/// Attitude error (φ_sp − φ, θ_sp − θ, wrap(ψ_sp − ψ)) of docs/controllers.md §2.5.
Eigen::Vector3d AttitudeError(const ThrustAndTilt& tilt_sp, double yaw_sp_rad, const EulerAngles& attitude);

/// Thrust and desired body angular acceleration → rotor speed commands: the corrected paper Eq. 20,
/// then the mixer inverse. Remembers the last command for the gyroscopic term of Eq. 20.
class Actuation {
 public:
  explicit Actuation(const Airframe& airframe);
  Eigen::Vector4d Command(double thrust_N, const Eigen::Vector3d& angular_acceleration_sp_B,
                          const Eigen::Vector3d& rate_B_rad_s);
  void Reset();

 private:
  const Airframe& airframe_;
  Mixer mixer_;
  Eigen::Vector4d last_command_;
};

}  // namespace quadtune
