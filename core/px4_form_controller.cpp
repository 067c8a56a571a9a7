// PX4's multicopter control laws (see the header for the source files), ported to the simulator's
// frames. Comments name the PX4 function each block mirrors.
#include "core/px4_form_controller.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "core/plant.hpp"

namespace quadtune {
namespace {

double AlphaForCutoff(double dt_s, double cutoff_hz) {  // PX4 AlphaFilter / first-order low-pass
  return cutoff_hz > 0.0 ? dt_s / (dt_s + 1.0 / (2.0 * M_PI * cutoff_hz)) : 1.0;
}

// matrix::Quaternion(src, dst): the shortest rotation taking src to dst.
Eigen::Vector4d QuatFromTwoVectors(const Eigen::Vector3d& src, const Eigen::Vector3d& dst) {
  Eigen::Vector3d cr = src.cross(dst);
  const double dt = src.dot(dst);
  Eigen::Vector4d q;
  if (cr.norm() < 1e-5 && dt < 0.0) {  // opposite vectors: rotate by π about any perpendicular axis
    const Eigen::Vector3d a = src.cwiseAbs();
    Eigen::Vector3d axis = a.x() < a.y() ? (a.x() < a.z() ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitZ())
                                         : (a.y() < a.z() ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ());
    cr = src.cross(axis);
    q << 0.0, cr;
  } else {
    q << dt, cr;
    q[0] += q.norm();
  }
  return q.normalized();
}

Eigen::Vector4d Canonical(const Eigen::Vector4d& q) { return q[0] < 0.0 ? Eigen::Vector4d(-q) : q; }

}  // namespace

Eigen::Vector4d QuatMultiply(const Eigen::Vector4d& a, const Eigen::Vector4d& b) {
  return {a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],  //
          a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],  //
          a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],  //
          a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
}

Eigen::Vector4d QuatConjugate(const Eigen::Vector4d& q) { return {q[0], -q[1], -q[2], -q[3]}; }

Eigen::Vector4d AttitudeFromBodyZ(const Eigen::Vector3d& body_z, double yaw_rad) {
  const Eigen::Vector3d y_c(-std::sin(yaw_rad), std::cos(yaw_rad), 0.0);
  Eigen::Vector3d body_x = y_c.cross(body_z);
  if (body_z.z() < 0.0) body_x = -body_x;  // keep the nose forward when inverted
  if (std::abs(body_z.z()) < 1e-6) body_x = Eigen::Vector3d::UnitZ();
  body_x.normalize();
  const Eigen::Vector3d body_y = body_z.cross(body_x);
  Eigen::Matrix3d R;
  R.col(0) = body_x;
  R.col(1) = body_y;
  R.col(2) = body_z;
  const Eigen::Quaterniond q(R);
  return Canonical(Eigen::Vector4d(q.w(), q.x(), q.y(), q.z()));
}

Eigen::Vector4d AttitudeFromEuler(const Eigen::Vector3d& euler) {
  const double sr = std::sin(euler[0]), cr = std::cos(euler[0]), sp = std::sin(euler[1]), cp = std::cos(euler[1]);
  const double sy = std::sin(euler[2]), cy = std::cos(euler[2]);
  // Third column of R = Rz(ψ)·Ry(θ)·Rx(φ).
  const Eigen::Vector3d body_z(cr * sp * cy + sr * sy, cr * sp * sy - sr * cy, cr * cp);
  return AttitudeFromBodyZ(body_z, euler[2]);
}

// ---- control allocation (ControlAllocationPseudoInverse::normalizeControlAllocationMatrix) ----

Px4Allocation::Px4Allocation(const Airframe& airframe) {
  const double cT = airframe.thrust_coefficient_N_per_rad2_s2;
  speed_max_ = airframe.motor.speed_max_rad_s;
  max_rotor_thrust_ = cT * speed_max_ * speed_max_;
  const double km = airframe.torque_coefficient_Nm_per_rad2_s2 / cT;  // CA_ROTORn_KM magnitude
  Eigen::Matrix4d effectiveness;  // per unit normalised motor thrust; rows τx, τy, τz (FLU), F
  for (int i = 0; i < 4; ++i) {
    const Rotor& r = airframe.rotors[i];
    effectiveness(0, i) = max_rotor_thrust_ * r.position_B_m.y();
    effectiveness(1, i) = -max_rotor_thrust_ * r.position_B_m.x();
    effectiveness(2, i) = -max_rotor_thrust_ * r.spin_direction * km;
    effectiveness(3, i) = max_rotor_thrust_;
  }
  const Eigen::Matrix4d pinv = effectiveness.completeOrthogonalDecomposition().pseudoInverse();
  const double n = 4.0;
  const double roll_pitch_scale =
      std::sqrt(std::max(pinv.col(0).squaredNorm(), pinv.col(1).squaredNorm()) / (n / 2.0));
  const double yaw_scale = (-pinv.col(2)).maxCoeff();  // the largest element of the FRD yaw column
  double thrust_sum = 0.0;
  int thrust_nonzero = 0;
  for (int i = 0; i < 4; ++i) {
    thrust_sum += std::abs(pinv(i, 3));
    if (std::abs(pinv(i, 3)) > 1.1920929e-7) ++thrust_nonzero;
  }
  const double thrust_scale = thrust_sum / thrust_nonzero;
  mix_.col(0) = pinv.col(0) / roll_pitch_scale;
  mix_.col(1) = pinv.col(1) / roll_pitch_scale;
  mix_.col(2) = pinv.col(2) / yaw_scale;
  mix_.col(3) = pinv.col(3) / thrust_scale;
  // effectiveness · pinv = I, so the physical effect of one normalised unit is 1 / scale.
  torque_per_unit_ = {1.0 / roll_pitch_scale, 1.0 / roll_pitch_scale, 1.0 / yaw_scale};
  thrust_per_unit_ = 1.0 / thrust_scale;
}

Eigen::Vector4d Px4Allocation::Mix(const Eigen::Vector3d& torque_norm, double collective) const {
  Eigen::Vector4d c;
  c << torque_norm, collective;
  return mix_ * c;
}

namespace {

// ControlAllocationSequentialDesaturation::computeDesaturationGain: the gain along `vector` that
// reduces the saturation of `u` in [lo, hi] as much as possible (k_min + k_max); actuators with a
// weak effectiveness (|vector_i| < 0.2) are not used.
double DesaturationGain(const Eigen::Vector4d& vector, const Eigen::Vector4d& u, double lo, double hi) {
  double k_min = 0.0, k_max = 0.0;
  for (int i = 0; i < 4; ++i) {
    if (std::abs(vector[i]) < 0.2) continue;
    if (u[i] < lo) {
      const double k = (lo - u[i]) / vector[i];
      k_min = std::min(k_min, k);
      k_max = std::max(k_max, k);
    }
    if (u[i] > hi) {
      const double k = (hi - u[i]) / vector[i];
      k_min = std::min(k_min, k);
      k_max = std::max(k_max, k);
    }
  }
  return k_min + k_max;
}

// ControlAllocationSequentialDesaturation::desaturateActuators. PX4's `increase_only` on its NED thrust
// column (negative entries) keeps only gains that lower the thrust; the ENU collective column here is
// positive, so `reduce_only` refuses a positive gain.
void Desaturate(Eigen::Vector4d& u, const Eigen::Vector4d& vector, double lo, double hi, bool reduce_only = false) {
  double gain = DesaturationGain(vector, u, lo, hi);
  if (reduce_only && gain > 0.0) return;
  u += gain * vector;
  gain = 0.5 * DesaturationGain(vector, u, lo, hi);
  u += gain * vector;
}

}  // namespace

Eigen::Vector4d Px4Allocation::Allocate(const Eigen::Vector3d& torque_norm, double collective) const {
  // ControlAllocationSequentialDesaturation::mixAirmodeDisabled (MC_AIRMODE = 0, PX4's default), then
  // mixYaw, then clipActuatorSetpoint; motors in [0, 1].
  constexpr double lo = 0.0, hi = 1.0;
  const Eigen::Vector4d roll = mix_.col(0), pitch = mix_.col(1), yaw = mix_.col(2), thrust = mix_.col(3);
  Eigen::Vector4d u = roll * torque_norm.x() + pitch * torque_norm.y() + thrust * collective;
  Desaturate(u, thrust, lo, hi, true);  // only reduce thrust
  Desaturate(u, roll, lo, hi);          // reduce roll/pitch acceleration if needed to unsaturate
  Desaturate(u, pitch, lo, hi);
  // mixYaw: add yaw, desaturate with yaw allowing 15 % over the maximum, then reduce thrust only.
  u += yaw * torque_norm.z();
  Desaturate(u, yaw, lo, hi + 0.15 * (hi - lo));
  Desaturate(u, thrust, lo, hi, true);
  for (int i = 0; i < 4; ++i) u[i] = std::clamp(u[i], lo, hi);
  return u;
}

Eigen::Vector4d Px4Allocation::RotorSpeeds(const Eigen::Vector4d& u) const {
  Eigen::Vector4d speed;
  for (int i = 0; i < 4; ++i) speed[i] = speed_max_ * std::sqrt(std::clamp(u[i], 0.0, 1.0));
  return speed;
}

// ---- the controller ----

Px4FormController::Px4FormController(const Airframe& airframe, const Px4Parameters& params,
                                     const LoopRates& loop_rates_hz)
    : airframe_(airframe), p_(params), rates_(loop_rates_hz), schedule_(loop_rates_hz), allocation_(airframe) {
  Reset();
}

void Px4FormController::Reset() {
  velocity_integral_.setZero();
  velocity_derivative_.setZero();
  previous_velocity_.setZero();
  first_position_ = true;
  attitude_sp_ = Eigen::Vector4d(1, 0, 0, 0);
  collective_ = p_.hover_thrust;
  rate_sp_.setZero();
  rate_law_ = Px4RateLaw({p_.roll_rate, p_.pitch_rate, p_.yaw_rate}, rates_.rate_hz, p_.angular_accel_cutoff_hz);
  yaw_torque_filtered_ = 0.0;
  tick_ = 0;
  telemetry_ = {};
}

// PositionControl::_positionControl, _velocityControl, _accelerationControl (in ENU: z up).
void Px4FormController::PositionControl(const PlantState& state, const Setpoint& setpoint,
                                        const Eigen::Vector3d& injection) {
  const double dt = 1.0 / rates_.position_hz;
  const double g = airframe_.gravity_m_s2;
  const Eigen::Vector3d& v = state.velocity_W_m_s;
  Eigen::Vector3d v_sp = (setpoint.position_W_m - state.position_W_m)
                             .cwiseProduct(Eigen::Vector3d(p_.xy_p_1_s, p_.xy_p_1_s, p_.z_p_1_s));
  const double xy_norm = v_sp.head<2>().norm();
  if (xy_norm > p_.xy_vel_max_m_s) v_sp.head<2>() *= p_.xy_vel_max_m_s / xy_norm;
  v_sp.z() = std::clamp(v_sp.z(), -p_.z_vel_max_down_m_s, p_.z_vel_max_up_m_s);

  // Velocity derivative for the D term (MPC_VELD_LP low-pass of the differenced velocity).
  if (first_position_) {
    previous_velocity_ = v;
    first_position_ = false;
  }
  const double alpha = AlphaForCutoff(dt, p_.velocity_derivative_cutoff_hz);
  velocity_derivative_ += alpha * ((v - previous_velocity_) / dt - velocity_derivative_);
  previous_velocity_ = v;

  velocity_integral_.z() = std::clamp(velocity_integral_.z(), -g, g);
  const Eigen::Vector3d gain_p(p_.xy_vel_p, p_.xy_vel_p, p_.z_vel_p);
  const Eigen::Vector3d gain_i(p_.xy_vel_i, p_.xy_vel_i, p_.z_vel_i);
  const Eigen::Vector3d gain_d(p_.xy_vel_d, p_.xy_vel_d, p_.z_vel_d);
  Eigen::Vector3d v_error = v_sp - v;
  const Eigen::Vector3d acc_sp =
      v_error.cwiseProduct(gain_p) + velocity_integral_ - velocity_derivative_.cwiseProduct(gain_d) + injection;

  // _accelerationControl: body z along the specific force, collective scaled by the hover thrust.
  const double z_specific_force = p_.decouple_acceleration ? g : g + acc_sp.z();
  Eigen::Vector3d body_z = Eigen::Vector3d(acc_sp.x(), acc_sp.y(), z_specific_force).normalized();
  const double tilt = std::acos(std::clamp(body_z.z(), -1.0, 1.0));  // ControlMath::limitTilt
  if (tilt > p_.tilt_max_rad) {
    const Eigen::Vector3d horizontal = Eigen::Vector3d(body_z.x(), body_z.y(), 0.0).normalized();
    body_z = std::cos(p_.tilt_max_rad) * Eigen::Vector3d::UnitZ() + std::sin(p_.tilt_max_rad) * horizontal;
  }
  const double thrust_up = (acc_sp.z() + g) * (p_.hover_thrust / g);
  const double collective = std::max(thrust_up / body_z.z(), p_.thrust_min);
  Eigen::Vector3d thrust_sp = body_z * collective;

  // Anti-windup in z, vertical priority with a horizontal margin, tracking anti-windup in xy.
  if ((thrust_sp.z() <= p_.thrust_min && v_error.z() <= 0.0) || (thrust_sp.z() >= p_.thrust_max && v_error.z() >= 0.0)) {
    v_error.z() = 0.0;
  }
  const double xy_thrust = thrust_sp.head<2>().norm();
  const double margin = std::min(xy_thrust, p_.thrust_xy_margin);
  thrust_sp.z() = std::min(thrust_sp.z(), std::sqrt(p_.thrust_max * p_.thrust_max - margin * margin));
  const double xy_max_squared = p_.thrust_max * p_.thrust_max - thrust_sp.z() * thrust_sp.z();
  const double xy_max = xy_max_squared > 0.0 ? std::sqrt(xy_max_squared) : 0.0;
  if (xy_thrust > xy_max) thrust_sp.head<2>() *= xy_max / xy_thrust;
  const Eigen::Vector2d produced = thrust_sp.head<2>() * (g / p_.hover_thrust);
  const Eigen::Vector2d acc_xy = acc_sp.head<2>();
  const Eigen::Vector2d limited = acc_xy.squaredNorm() > produced.squaredNorm() ? produced : acc_xy;
  v_error.head<2>() -= (2.0 / p_.xy_vel_p) * (acc_xy - limited);
  velocity_integral_ += v_error.cwiseProduct(gain_i) * dt;

  // thrustToAttitude
  collective_ = thrust_sp.norm();
  if (measured_tilt_thrust_) {
    collective_ = thrust_sp.z() / std::max(RotationFromQuaternion(state.attitude_WB)(2, 2), 0.5);
  }
  attitude_sp_ = AttitudeFromBodyZ(thrust_sp.normalized(), setpoint.yaw_rad);
  telemetry_.velocity_sp_W_m_s = v_sp;
  telemetry_.acceleration_sp_W_m_s2 = acc_sp - injection;
  telemetry_.thrust_sp_N = collective_ * allocation_.thrust_per_unit_N();
  const EulerAngles e = EulerFromQuaternion(attitude_sp_);
  telemetry_.attitude_sp_rad = {e.roll_rad, e.pitch_rad, e.yaw_rad};
}

// AttitudeControl::update: quaternion P on the reduced (tilt-first) error, yaw weighted.
Eigen::Vector3d Px4AttitudeRateSetpoint(const Eigen::Vector4d& q, const Eigen::Vector4d& attitude_sp,
                                        const Eigen::Vector3d& attitude_p_1_s, double yaw_weight,
                                        const Eigen::Vector3d& rate_max_rad_s) {
  Eigen::Vector4d qd = attitude_sp;
  Eigen::Vector3d gain = attitude_p_1_s;
  const double yaw_w = std::clamp(yaw_weight, 0.0, 1.0);
  if (yaw_w > 1e-4) gain.z() /= yaw_w;
  const Eigen::Vector3d e_z = RotationFromQuaternion(q).col(2);
  const Eigen::Vector3d e_z_d = RotationFromQuaternion(qd).col(2);
  Eigen::Vector4d qd_red = QuatFromTwoVectors(e_z, e_z_d);
  if (std::abs(qd_red[1]) > 1.0 - 1e-5 || std::abs(qd_red[2]) > 1.0 - 1e-5) {
    qd_red = qd;
  } else {
    qd_red = QuatMultiply(qd_red, q);
  }
  Eigen::Vector4d q_mix = Canonical(QuatMultiply(QuatConjugate(qd_red), qd));
  q_mix[0] = std::clamp(q_mix[0], -1.0, 1.0);
  q_mix[3] = std::clamp(q_mix[3], -1.0, 1.0);
  qd = QuatMultiply(qd_red, Eigen::Vector4d(std::cos(yaw_w * std::acos(q_mix[0])), 0.0, 0.0,
                                            std::sin(yaw_w * std::asin(q_mix[3]))));
  const Eigen::Vector4d qe = Canonical(QuatMultiply(QuatConjugate(q), qd));
  const Eigen::Vector3d eq = 2.0 * qe.tail<3>();
  Eigen::Vector3d rate_sp;
  for (int i = 0; i < 3; ++i) rate_sp[i] = std::clamp(eq[i] * gain[i], -rate_max_rad_s[i], rate_max_rad_s[i]);
  return rate_sp;
}

void Px4FormController::AttitudeControl(const PlantState& state, const LoopInjection& injection) {
  // Inner-loop step overrides (LoopInjection): the Euler attitude setpoint as PX4's quaternion setpoint,
  // or the rate setpoint instead of the attitude controller's output; the collective stays as computed.
  if (injection.attitude_sp_rad) {
    rate_sp_ = Px4AttitudeRateSetpoint(state.attitude_WB, AttitudeFromEuler(*injection.attitude_sp_rad),
                                       p_.attitude_p_1_s, p_.yaw_weight, p_.rate_max_rad_s);
    telemetry_.attitude_sp_rad = *injection.attitude_sp_rad;
  } else {
    rate_sp_ = Px4AttitudeRateSetpoint(state.attitude_WB, attitude_sp_, p_.attitude_p_1_s, p_.yaw_weight,
                                       p_.rate_max_rad_s);
  }
  if (injection.rate_sp_B_rad_s) rate_sp_ = *injection.rate_sp_B_rad_s;
  telemetry_.rate_sp_B_rad_s = rate_sp_;
}

Px4RateLaw::Px4RateLaw(const std::array<Px4RateAxis, 3>& axes, double rate_hz, double accel_cutoff_hz)
    : axes_(axes), dt_s_(1.0 / rate_hz), rate_hz_(rate_hz), accel_cutoff_hz_(accel_cutoff_hz) {
  Reset();
}

void Px4RateLaw::Reset() {
  integral_.setZero();
  previous_rate_.setZero();
  first_ = true;
  for (auto& f : accel_filter_) f = LowPass2(rate_hz_, accel_cutoff_hz_);
}

// RateControl::update and updateIntegral (MulticopterRateControl folds K into P, I and D).
Eigen::Vector3d Px4RateLaw::Update(const Eigen::Vector3d& rate_sp, const Eigen::Vector3d& rate) {
  const double dt = dt_s_;
  if (first_) {
    previous_rate_ = rate;
    first_ = false;
  }
  Eigen::Vector3d angular_accel;
  for (int i = 0; i < 3; ++i) angular_accel[i] = accel_filter_[i].Apply((rate[i] - previous_rate_[i]) / dt);
  previous_rate_ = rate;
  Eigen::Vector3d torque;
  for (int i = 0; i < 3; ++i) {
    const Px4RateAxis& a = axes_[static_cast<std::size_t>(i)];
    const double error = rate_sp[i] - rate[i];
    torque[i] = a.k * a.p * error + integral_[i] - a.k * a.d * angular_accel[i] + a.ff * rate_sp[i];
    double i_factor = error / (400.0 * M_PI / 180.0);
    i_factor = std::max(0.0, 1.0 - i_factor * i_factor);
    const double integral = integral_[i] + i_factor * a.k * a.i * error * dt;
    if (std::isfinite(integral)) integral_[i] = std::clamp(integral, -a.integrator_limit, a.integrator_limit);
  }
  return torque;
}

Eigen::Vector3d Px4FormController::RateControl(const PlantState& state) {
  const double dt = 1.0 / rates_.rate_hz;
  Eigen::Vector3d torque = rate_law_.Update(rate_sp_, state.rate_B_rad_s);
  if (p_.yaw_torque_cutoff_hz > 0.0) {  // MC_YAW_TQ_CUTOFF
    yaw_torque_filtered_ += AlphaForCutoff(dt, p_.yaw_torque_cutoff_hz) * (torque.z() - yaw_torque_filtered_);
    torque.z() = yaw_torque_filtered_;
  }
  return torque;
}

Eigen::Vector4d Px4FormController::Update(const PlantState& state, const Setpoint& setpoint,
                                          const LoopInjection& injection) {
  if (schedule_.AttitudeDue(tick_)) {
    if (schedule_.PositionDue(tick_)) PositionControl(state, setpoint, injection.acceleration_W_m_s2);
    AttitudeControl(state, injection);
  }
  const Eigen::Vector3d& units = allocation_.torque_per_unit_Nm();
  const Eigen::Vector3d& J = airframe_.inertia_kg_m2;
  Eigen::Vector3d torque = RateControl(state);
  telemetry_.angular_acceleration_sp_B_rad_s2 = torque.cwiseProduct(units).cwiseQuotient(J);
  torque += injection.angular_acceleration_B_rad_s2.cwiseProduct(J).cwiseQuotient(units);
  ++tick_;
  return allocation_.RotorSpeeds(allocation_.Allocate(torque, collective_));
}

}  // namespace quadtune
