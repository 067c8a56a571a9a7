// ArduPilot Copter's control laws (see the header for the source files), in the simulator's frames.
#include "core/ardupilot_form_controller.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "core/plant.hpp"
#include "core/px4_form_controller.hpp"

namespace quadtune {
namespace {

double LowPassAlpha(double dt_s, double cutoff_hz) {  // AP calc_lowpass_alpha_dt
  return cutoff_hz > 0.0 && dt_s > 0.0 ? dt_s / (dt_s + 1.0 / (2.0 * M_PI * cutoff_hz)) : 1.0;
}

// ZYX Euler angles (FLU) → quaternion (w, x, y, z), as Quaternion::from_euler.
Eigen::Vector4d QuatFromEuler(double roll, double pitch, double yaw) {
  const double cr = std::cos(roll / 2), sr = std::sin(roll / 2), cp = std::cos(pitch / 2), sp = std::sin(pitch / 2);
  const double cy = std::cos(yaw / 2), sy = std::sin(yaw / 2);
  return {cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
          cr * cp * sy - sr * sp * cy};
}

// Quaternion::to_axis_angle of the canonical form: the rotation vector [rad].
Eigen::Vector3d RotationVector(Eigen::Vector4d q) {
  if (q[0] < 0.0) q = -q;
  const double l = q.tail<3>().norm();
  if (l < 1e-12) return Eigen::Vector3d::Zero();
  return q.tail<3>() * (2.0 * std::atan2(l, q[0]) / l);
}

}  // namespace

double AcPid::Update(double target, double measurement, double dt, bool limit) {
  if (reset_) {
    reset_ = false;
    target_ = target;
    error_ = target_ - measurement;
    derivative_ = 0.0;
  } else {
    const double error_last = error_;
    target_ += LowPassAlpha(dt, g_.target_filter_hz) * (target - target_);
    error_ += LowPassAlpha(dt, g_.error_filter_hz) * ((target_ - measurement) - error_);
    if (dt > 0.0) derivative_ += LowPassAlpha(dt, g_.derivative_filter_hz) * ((error_ - error_last) / dt - derivative_);
  }
  if (g_.i != 0.0 && dt > 0.0) {
    // AC_PID::update_i: "Ensure that integrator can only be reduced if the output is saturated"
    if (!limit || (integrator_ > 0.0 && error_ < 0.0) || (integrator_ < 0.0 && error_ > 0.0)) {
      integrator_ = std::clamp(integrator_ + error_ * g_.i * dt, -g_.imax, g_.imax);
    }
  } else {
    integrator_ = 0.0;
  }
  return error_ * g_.p + integrator_ + derivative_ * g_.d;
}

AcPidGains ArduPilotAccelZGains(double hover, double g) {
  return {.p = hover, .i = 2.0 * hover, .ff = 10.0 * hover / g, .imax = 800.0, .error_filter_hz = 20.0};
}

double SqrtController(double error, double p, double second_order_limit, double dt) {
  double rate;
  if (second_order_limit <= 0.0) {
    rate = error * p;
  } else if (p == 0.0) {
    rate = error > 0.0 ? std::sqrt(2.0 * second_order_limit * error)
                       : (error < 0.0 ? -std::sqrt(2.0 * second_order_limit * -error) : 0.0);
  } else {
    const double linear_dist = second_order_limit / (p * p);
    if (error > linear_dist) {
      rate = std::sqrt(2.0 * second_order_limit * (error - linear_dist / 2.0));
    } else if (error < -linear_dist) {
      rate = -std::sqrt(2.0 * second_order_limit * (-error - linear_dist / 2.0));
    } else {
      rate = error * p;
    }
  }
  return dt > 0.0 ? std::clamp(rate, -std::abs(error) / dt, std::abs(error) / dt) : rate;
}

Eigen::Vector3d ArduPilotAttitudeError(const Eigen::Vector4d& q_WB, const Eigen::Vector4d& target_WB, double yaw_p,
                                       double* thrust_error_angle_rad) {
  // thrust_vector_rotation_angles: the thrust axis is body z (FLU; ArduPilot's [0, 0, -1] in FRD).
  const Eigen::Matrix3d body = RotationFromQuaternion(q_WB);
  const Eigen::Vector3d body_thrust_W = body.col(2);
  const Eigen::Vector3d target_thrust_W = RotationFromQuaternion(target_WB).col(2);
  Eigen::Vector3d axis_W = body_thrust_W.cross(target_thrust_W);
  const double thrust_error_angle = std::acos(std::clamp(body_thrust_W.dot(target_thrust_W), -1.0, 1.0));
  if (thrust_error_angle_rad != nullptr) *thrust_error_angle_rad = thrust_error_angle;
  const double length = axis_W.norm();
  axis_W = length < 1e-12 || thrust_error_angle == 0.0 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d(axis_W / length);
  // The correction is a rotation about the axis expressed in the body frame.
  const Eigen::Vector3d axis_B = body.transpose() * axis_W;
  const double half = thrust_error_angle / 2.0;
  const Eigen::Vector4d correction(std::cos(half), std::sin(half) * axis_B.x(), std::sin(half) * axis_B.y(),
                                   std::sin(half) * axis_B.z());
  Eigen::Vector3d error = RotationVector(correction);
  // "calculate the remaining rotation required after thrust vector is rotated transformed to the body frame"
  const Eigen::Vector4d heading = QuatMultiply(QuatConjugate(correction), QuatMultiply(QuatConjugate(q_WB), target_WB));
  error.z() = RotationVector(heading).z();
  // thrust_heading_rotation_angles: "Limit Yaw Error based on maximum acceleration"
  constexpr double kYawAccelMax = 120.0 * M_PI / 180.0;  // AC_ATTITUDE_ACCEL_Y_CONTROLLER_MAX_RADSS
  if (yaw_p != 0.0 && std::abs(error.z()) > kYawAccelMax / yaw_p) {
    error.z() = std::clamp(error.z(), -kYawAccelMax / yaw_p, kYawAccelMax / yaw_p);
  }
  return error;
}

Eigen::Vector3d ArduPilotAttitudeRateTarget(const Eigen::Vector4d& q_WB, const Eigen::Vector3d& gyro, double roll_sp,
                                            double pitch_sp, double yaw_sp, const Eigen::Vector3d& angle_p,
                                            const Eigen::Vector3d& accel_max, double dt) {
  double thrust_error_angle = 0.0;
  const Eigen::Vector3d error =
      ArduPilotAttitudeError(q_WB, QuatFromEuler(roll_sp, pitch_sp, yaw_sp), angle_p.z(), &thrust_error_angle);
  // update_ang_vel_target_from_att_error, AC_ATTITUDE_ACCEL_RP/Y_CONTROLLER_MIN/MAX_RADSS
  const double rp_min = 40.0 * M_PI / 180.0, rp_max = 720.0 * M_PI / 180.0;
  const double y_min = 10.0 * M_PI / 180.0, y_max = 120.0 * M_PI / 180.0;
  Eigen::Vector3d rate;
  for (int i = 0; i < 3; ++i) {
    if (accel_max[i] > 0.0) {
      const double limit = std::clamp(accel_max[i] / 2.0, i < 2 ? rp_min : y_min, i < 2 ? rp_max : y_max);
      rate[i] = SqrtController(error[i], angle_p[i], limit, dt);
    } else {
      rate[i] = angle_p[i] * error[i];
    }
  }
  // attitude_controller_run_quat: "Correct the thrust vector and smoothly add feedforward and yaw input"
  // (the feed-forward rate is zero with ATC_RATE_FF_ENAB = 0).
  constexpr double kThrustErrorAngle = 30.0 * M_PI / 180.0;  // AC_ATTITUDE_THRUST_ERROR_ANGLE
  if (thrust_error_angle > 2.0 * kThrustErrorAngle) {
    rate.z() = gyro.z();
  } else if (thrust_error_angle > kThrustErrorAngle) {
    const double feedforward_scalar = 1.0 - (thrust_error_angle - kThrustErrorAngle) / kThrustErrorAngle;
    rate.z() = gyro.z() * (1.0 - feedforward_scalar) + rate.z() * feedforward_scalar;
  }
  return rate;
}

ArduPilotMotors::ArduPilotMotors(const Airframe& airframe) : speed_max_(airframe.motor.speed_max_rad_s) {
  const double t_max = airframe.thrust_coefficient_N_per_rad2_s2 * speed_max_ * speed_max_;
  const double km = airframe.torque_coefficient_Nm_per_rad2_s2 / airframe.thrust_coefficient_N_per_rad2_s2;
  for (int i = 0; i < 4; ++i) {
    const Rotor& r = airframe.rotors[i];
    factors_.row(i) << r.position_B_m.y(), -r.position_B_m.x(), -static_cast<double>(r.spin_direction);
  }
  for (int c = 0; c < 3; ++c) {  // AP_MotorsMatrix::normalise_rpy_factors
    const double largest = factors_.col(c).cwiseAbs().maxCoeff();
    if (largest > 0.0) factors_.col(c) *= 0.5 / largest;
  }
  torque_per_unit_.setZero();
  for (int i = 0; i < 4; ++i) {
    const Rotor& r = airframe.rotors[i];
    torque_per_unit_.x() += t_max * r.position_B_m.y() * factors_(i, 0);
    torque_per_unit_.y() += -t_max * r.position_B_m.x() * factors_(i, 1);
    torque_per_unit_.z() += -t_max * km * r.spin_direction * factors_(i, 2);
  }
  thrust_per_unit_ = 4.0 * t_max;
}

Eigen::Vector4d ArduPilotMotors::RotorSpeeds(double throttle, const Eigen::Vector3d& rpy_in) const {
  const Eigen::Vector4d thrust = (factors_ * rpy_in).array() + throttle;
  Eigen::Vector4d speed;
  for (int i = 0; i < 4; ++i) speed[i] = speed_max_ * std::sqrt(std::clamp(thrust[i], 0.0, 1.0));
  return speed;
}

// AP_MotorsMatrix::output_armed_stabilizing (ArduPilot/ardupilot libraries/AP_Motors/AP_MotorsMatrix.cpp,
// Copter 4.x) for four enabled motors, compensation gain 1, _throttle_thrust_max 1, no thrust boost.
Eigen::Vector4d ArduPilotMotors::Mix(double throttle_in, const Eigen::Vector3d& rpy_in, double hover,
                                     ArduPilotMotorLimits* limits) const {
  ArduPilotMotorLimits flags;
  const double roll_thrust = rpy_in[0], pitch_thrust = rpy_in[1];
  double yaw_thrust = rpy_in[2];
  // AC_AttitudeControl_Multi::get_throttle_avg_max: MAX(throttle_in, throttle_in*(1-mix) + hover*mix)
  double throttle_avg_max = std::max(throttle_in, throttle_in * (1.0 - kThrottleMixMax) + hover * kThrottleMixMax);
  // "sanity check throttle is above zero and below current limited throttle"
  const double throttle_thrust = std::clamp(throttle_in, 0.0, 1.0);
  flags.throttle_lower = throttle_in <= 0.0;
  flags.throttle_upper = throttle_in >= 1.0;
  // "ensure that throttle_avg_max is between the input throttle and the maximum throttle"
  throttle_avg_max = std::clamp(throttle_avg_max, throttle_thrust, 1.0);
  // "throttle providing maximum roll, pitch and yaw range"
  double throttle_thrust_best_rpy = std::min(0.5, throttle_avg_max);
  Eigen::Vector4d out;
  for (int i = 0; i < 4; ++i) out[i] = roll_thrust * factors_(i, 0) + pitch_thrust * factors_(i, 1);
  // "check for roll and pitch saturation"
  const double rp_low = std::min(1.0, out.minCoeff()), rp_high = std::max(-1.0, out.maxCoeff());
  if (rp_high - rp_low > 1.0 || throttle_avg_max < -rp_low) flags.roll = flags.pitch = true;
  // "calculate amount of yaw we can fit into the throttle range"
  double yaw_allowed = 1.0;
  for (int i = 0; i < 4; ++i) {
    const double yaw_factor = factors_(i, 2);
    if (yaw_factor == 0.0) continue;
    const double unused_range =
        yaw_thrust * yaw_factor > 0.0
            ? std::abs(std::max(1.0 - (throttle_thrust_best_rpy + out[i]), 0.0) / yaw_factor)
            : std::abs(std::max(throttle_thrust_best_rpy + out[i], 0.0) / yaw_factor);
    yaw_allowed = std::min(yaw_allowed, unused_range);
  }
  // "Let yaw access minimum amount of head room"
  yaw_allowed = std::max(yaw_allowed, kYawHeadroom);
  if (std::abs(yaw_thrust) > yaw_allowed) {
    yaw_thrust = std::clamp(yaw_thrust, -yaw_allowed, yaw_allowed);
    flags.yaw = true;
  }
  // "add yaw control to thrust outputs"
  double rpy_low = 1.0, rpy_high = -1.0;
  for (int i = 0; i < 4; ++i) {
    out[i] += yaw_thrust * factors_(i, 2);
    rpy_low = std::min(rpy_low, out[i]);
    rpy_high = std::max(rpy_high, out[i]);
  }
  // "calculate any scaling needed to make the combined thrust outputs fit within the output range"
  double rpy_scale = 1.0;
  if (rpy_high - rpy_low > 1.0) rpy_scale = 1.0 / (rpy_high - rpy_low);
  if (throttle_avg_max + rpy_low < 0.0) rpy_scale = std::min(rpy_scale, -throttle_avg_max / rpy_low);
  // "calculate how close the motors can come to the desired throttle"
  rpy_high *= rpy_scale;
  rpy_low *= rpy_scale;
  throttle_thrust_best_rpy = -rpy_low;
  double thr_adj = throttle_thrust - throttle_thrust_best_rpy;
  if (rpy_scale < 1.0) {
    // "Full range is being used by roll, pitch, and yaw."
    flags.roll = flags.pitch = flags.yaw = true;
    if (thr_adj > 0.0) flags.throttle_upper = true;
    thr_adj = 0.0;
  } else if (thr_adj < 0.0) {
    thr_adj = 0.0;  // "Throttle can't be reduced to desired value"
  } else if (thr_adj > 1.0 - (throttle_thrust_best_rpy + rpy_high)) {
    thr_adj = 1.0 - (throttle_thrust_best_rpy + rpy_high);  // "Throttle can't be increased to desired value"
    flags.throttle_upper = true;
  }
  if (limits != nullptr) *limits = flags;
  // "add scaled roll, pitch, constrained yaw and throttle for each motor"
  return (rpy_scale * out).array() + (throttle_thrust_best_rpy + thr_adj);
}

Eigen::Vector4d ArduPilotMotors::SpeedsOfThrust(const Eigen::Vector4d& thrust) const {
  Eigen::Vector4d speed;
  for (int i = 0; i < 4; ++i) speed[i] = speed_max_ * std::sqrt(std::clamp(thrust[i], 0.0, 1.0));
  return speed;
}

ArduPilotFormController::ArduPilotFormController(const Airframe& airframe, const ArduPilotParameters& params,
                                                 const LoopRates& loop_rates_hz)
    : airframe_(airframe), p_(params), rates_(loop_rates_hz), schedule_(loop_rates_hz), motors_(airframe) {
  Reset();
}

void ArduPilotFormController::Reset() {
  vel_x_ = AcPid(p_.vel_xy);
  vel_y_ = AcPid(p_.vel_xy);
  vel_z_ = AcPid(p_.vel_z);
  accel_z_ = AcPid(p_.accel_z);
  rate_[0] = AcPid(p_.rate_roll);
  rate_[1] = AcPid(p_.rate_pitch);
  rate_[2] = AcPid(p_.rate_yaw);
  previous_velocity_.setZero();
  first_position_ = true;
  roll_sp_ = pitch_sp_ = 0.0;
  throttle_ = p_.hover_throttle;
  limits_ = {};
  rate_sp_.setZero();
  tick_ = 0;
  telemetry_ = {};
}

// AC_PosControl: update_xy_controller, update_z_controller, accel_to_lean_angles; angle boost.
void ArduPilotFormController::PositionControl(const PlantState& state, const Setpoint& setpoint,
                                              const EulerAngles& attitude, const Eigen::Vector3d& injection) {
  const double dt = 1.0 / rates_.position_hz;
  const double g = airframe_.gravity_m_s2;
  const Eigen::Vector3d& pos = state.position_W_m;
  const Eigen::Vector3d& v = state.velocity_W_m_s;
  // AC_PosControl::update_z_controller: the vertical PIDs see limit.throttle_lower || limit.throttle_upper.
  const bool throttle_limited = limits_.throttle_lower || limits_.throttle_upper;
  const Eigen::Vector3d v_sp(p_.pos_xy_p_1_s * (setpoint.position_W_m.x() - pos.x()),
                             p_.pos_xy_p_1_s * (setpoint.position_W_m.y() - pos.y()),
                             p_.pos_z_p_1_s * (setpoint.position_W_m.z() - pos.z()));
  Eigen::Vector3d accel(vel_x_.Update(v_sp.x(), v.x(), dt) + vel_x_.FeedForward(),
                        vel_y_.Update(v_sp.y(), v.y(), dt) + vel_y_.FeedForward(),
                        vel_z_.Update(v_sp.z(), v.z(), dt, throttle_limited) + vel_z_.FeedForward());
  telemetry_.velocity_sp_W_m_s = v_sp;
  telemetry_.acceleration_sp_W_m_s2 = accel;
  accel += injection;
  // Horizontal: limit to the lean-angle maximum, then lean angles from a/g.
  const double accel_xy_max = g * std::tan(p_.lean_angle_max_rad);
  const double accel_xy = accel.head<2>().norm();
  if (accel_xy > accel_xy_max) accel.head<2>() *= accel_xy_max / accel_xy;
  const double vertical = couple_vertical_ ? g + accel.z() : g;
  const double forward = accel.x() * attitude.cos_yaw + accel.y() * attitude.sin_yaw;
  const double right = accel.x() * attitude.sin_yaw - accel.y() * attitude.cos_yaw;
  pitch_sp_ = std::atan(forward / vertical);
  roll_sp_ = std::atan(right * std::cos(pitch_sp_) / vertical);
  // Vertical: acceleration PID on the measured acceleration (cm/s² in, d% out) + FF + hover throttle.
  if (first_position_) {
    previous_velocity_ = v;
    first_position_ = false;
  }
  const double accel_measured = (v.z() - previous_velocity_.z()) / dt;
  previous_velocity_ = v;
  const double output_d_percent = accel_z_.Update(100.0 * accel.z(), 100.0 * accel_measured, dt, throttle_limited) + accel_z_.FeedForward();
  const double throttle = p_.hover_throttle + 0.001 * output_d_percent;
  // AC_AttitudeControl_Multi::get_throttle_boosted
  const double cos_tilt = attitude.cos_roll * attitude.cos_pitch;
  const double inverted_factor = std::clamp(10.0 * cos_tilt, 0.0, 1.0);
  throttle_ = throttle * inverted_factor / std::clamp(cos_tilt, 0.1, 1.0);
  telemetry_.thrust_sp_N = throttle_ * motors_.thrust_per_unit_N();
}

// AC_AttitudeControl::input_euler_angle_roll_pitch_yaw → attitude_controller_run_quat without input shaping
// (ATC_RATE_FF_ENAB = 0).
void ArduPilotFormController::AttitudeControl(const PlantState& state, const Setpoint& setpoint,
                                              const LoopInjection& injection) {
  // Inner-loop step overrides (LoopInjection): the lean angles and heading flown, or the rate target
  // instead of the angle loop's output; the throttle stays as computed.
  telemetry_.attitude_sp_rad = injection.attitude_sp_rad ? *injection.attitude_sp_rad
                                                         : Eigen::Vector3d(roll_sp_, pitch_sp_, setpoint.yaw_rad);
  const Eigen::Vector3d& sp = telemetry_.attitude_sp_rad;
  rate_sp_ = ArduPilotAttitudeRateTarget(state.attitude_WB, state.rate_B_rad_s, sp[0], sp[1], sp[2], p_.angle_p_1_s,
                                         p_.accel_max_rad_s2, 1.0 / rates_.attitude_hz);
  if (injection.rate_sp_B_rad_s) rate_sp_ = *injection.rate_sp_B_rad_s;
  telemetry_.rate_sp_B_rad_s = rate_sp_;
}

Eigen::Vector4d ArduPilotFormController::Update(const PlantState& state, const Setpoint& setpoint,
                                                const LoopInjection& injection) {
  const EulerAngles attitude = EulerFromQuaternion(state.attitude_WB);
  if (schedule_.AttitudeDue(tick_)) {
    if (schedule_.PositionDue(tick_)) PositionControl(state, setpoint, attitude, injection.acceleration_W_m_s2);
    AttitudeControl(state, setpoint, injection);
  }
  const double dt = 1.0 / rates_.rate_hz;
  // AC_AttitudeControl_Multi::rate_controller_run: each rate PID sees its axis's motor limit flag.
  const bool axis_limited[3] = {limits_.roll, limits_.pitch, limits_.yaw};
  Eigen::Vector3d rpy_in;
  for (int i = 0; i < 3; ++i) {
    rpy_in[i] = rate_[i].Update(rate_sp_[i], state.rate_B_rad_s[i], dt, axis_limited[i]) + rate_[i].FeedForward();
  }
  const Eigen::Vector3d& units = motors_.torque_per_unit_Nm();
  const Eigen::Vector3d& J = airframe_.inertia_kg_m2;
  telemetry_.angular_acceleration_sp_B_rad_s2 = rpy_in.cwiseProduct(units).cwiseQuotient(J);
  rpy_in += injection.angular_acceleration_B_rad_s2.cwiseProduct(J).cwiseQuotient(units);
  ++tick_;
  return motors_.SpeedsOfThrust(motors_.Mix(throttle_, rpy_in, p_.hover_throttle, &limits_));
}

}  // namespace quadtune
