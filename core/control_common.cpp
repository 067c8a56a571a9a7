#include "core/control_common.hpp"

#include <algorithm>
#include <cmath>

#include "core/elementary_functions.hpp"

namespace quadtune {

EulerAngles EulerFromQuaternion(const Eigen::Vector4d& q) {
  const EulerRotationElements r = EulerElementsFromQuaternion(q[0], q[1], q[2], q[3]);
  EulerAngles e;
  e.sin_pitch = r.sin_pitch;
  e.cos_pitch = r.cos_pitch;
  e.roll_rad = Atan2(r.r32, r.r33);
  e.pitch_rad = Atan2(e.sin_pitch, e.cos_pitch);  // = asin(sin θ) on a unit quaternion
  e.yaw_rad = Atan2(r.r21, r.r11);
  if (e.cos_pitch > kGimbalLockCosPitch) {
    const EulerSinCos sc = EulerSinCosFromElements(r);
    e.sin_roll = sc.sin_roll;
    e.cos_roll = sc.cos_roll;
    e.sin_yaw = sc.sin_yaw;
    e.cos_yaw = sc.cos_yaw;
  } else {  // gimbal lock: fall back to the angles themselves
    e.sin_roll = std::sin(e.roll_rad);
    e.cos_roll = std::cos(e.roll_rad);
    e.sin_yaw = std::sin(e.yaw_rad);
    e.cos_yaw = std::cos(e.yaw_rad);
  }
  return e;
}

double WrapAngle(double angle_rad) {
  if (angle_rad > -M_PI && angle_rad <= M_PI) return angle_rad;
  const double wrapped = std::remainder(angle_rad, 2.0 * M_PI);
  return wrapped <= -M_PI ? wrapped + 2.0 * M_PI : wrapped;
}

ThrustAndTilt ThrustAndTiltFromAcceleration(const Eigen::Vector3d& u, const EulerAngles& attitude,
                                            const Airframe& airframe, double tilt_limit_rad) {
  const double g = airframe.gravity_m_s2;
  ThrustAndTilt out;
  out.thrust_N = AltitudePriorityThrustN(airframe.mass_kg, g, u.z(), attitude.cos_roll, attitude.cos_pitch,
                                         airframe.MaxTotalThrust_N());
  const ThrustAndTilt tilt = TiltOfThrustAxis({u.x(), u.y(), u.z() + g}, attitude);
  out.pitch_sp_rad = std::clamp(tilt.pitch_sp_rad, -tilt_limit_rad, tilt_limit_rad);
  out.roll_sp_rad = std::clamp(tilt.roll_sp_rad, -tilt_limit_rad, tilt_limit_rad);
  return out;
}

Eigen::Vector3d BodyRatesFromEulerRates(const EulerAngles& a, const Eigen::Vector3d& d) {
  const BodyRateElements w =
      BodyRatesFromEulerRateElements(a.sin_roll, a.cos_roll, a.sin_pitch, a.cos_pitch, d.x(), d.y(), d.z());
  return {w.p, w.q, w.r};
}

Eigen::Vector3d TorqueFromAngularAcceleration(const Eigen::Vector3d& u, const Eigen::Vector3d& w,
                                              double net_rotor_speed_rad_s, const Airframe& airframe) {
  const Eigen::Vector3d& J = airframe.inertia_kg_m2;
  const double h = airframe.rotor_inertia_kg_m2 * net_rotor_speed_rad_s;  // J_r·Ω_r
  const TorqueElements torque =
      TorqueFromAngularAccelerationElements(J.x(), J.y(), J.z(), w.x(), w.y(), w.z(), u.x(), u.y(), u.z(), h);
  return {torque.x, torque.y, torque.z};
}

double NetRotorSpeed(const Airframe& airframe, const Eigen::Vector4d& rotor_speed_rad_s) {
  double sum = 0.0;
  for (int i = 0; i < 4; ++i) sum += airframe.rotors[i].spin_direction * rotor_speed_rad_s[i];
  return sum;
}

}  // namespace quadtune

#include <stdexcept>
#include <string>

namespace quadtune {

int WholeRatio(double fast_hz, double slow_hz, const char* what) {
  const double ratio = fast_hz / slow_hz;
  const double rounded = std::round(ratio);
  if (!(slow_hz > 0.0) || rounded < 1.0 || std::abs(ratio - rounded) > 1e-9 * rounded) {
    throw std::invalid_argument(std::string(what) + ": expected " + std::to_string(fast_hz) +
                                " Hz to be a whole multiple of " + std::to_string(slow_hz) + " Hz");
  }
  return static_cast<int>(rounded);
}

LoopDivider::LoopDivider(double outer_hz, double inner_hz, const char* what)
    : every_(WholeRatio(inner_hz, outer_hz, what)) {}

}  // namespace quadtune

namespace quadtune {

CascadeSchedule::CascadeSchedule(const LoopRates& rates)
    : position_(rates.position_hz, rates.attitude_hz, "loop_rates_hz.position"),
      attitude_(rates.attitude_hz, rates.rate_hz, "loop_rates_hz.attitude") {}

Eigen::Vector3d AttitudeError(const ThrustAndTilt& tilt_sp, double yaw_sp_rad, const EulerAngles& attitude) {
  return {tilt_sp.roll_sp_rad - attitude.roll_rad, tilt_sp.pitch_sp_rad - attitude.pitch_rad,
          WrapAngle(yaw_sp_rad - attitude.yaw_rad)};
}

Actuation::Actuation(const Airframe& airframe) : airframe_(airframe), mixer_(airframe) { Reset(); }

void Actuation::Reset() { last_command_.setConstant(airframe_.HoverSpeed()); }

Eigen::Vector4d Actuation::Command(double thrust_N, const Eigen::Vector3d& angular_acceleration_sp_B,
                                   const Eigen::Vector3d& rate_B_rad_s) {
  const Eigen::Vector3d torque = TorqueFromAngularAcceleration(
      angular_acceleration_sp_B, rate_B_rad_s, NetRotorSpeed(airframe_, last_command_), airframe_);
  last_command_ = mixer_.Allocate({thrust_N, torque});
  return last_command_;
}

}  // namespace quadtune
