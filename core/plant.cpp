#include "core/plant.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace quadtune {

Eigen::Matrix3d RotationFromQuaternion(const Eigen::Vector4d& q) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  Eigen::Matrix3d R;
  R << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),  //
      2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),    //
      2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y);
  return R;
}

MotorTiming::MotorTiming(const MotorModel& motor, double step_s) : step_s_(step_s) {
  if (!(step_s > 0.0 && std::isfinite(step_s))) {
    throw std::invalid_argument("physics step: expected a positive step in seconds");
  }
  const double delay_in_steps = motor.delay_s / step_s;
  delay_steps_ = static_cast<int>(std::floor(delay_in_steps));
  delay_fraction_ = delay_in_steps - delay_steps_;
  // τ read from a file is rarely an exact multiple in binary: treat near-integers as integers.
  if (delay_fraction_ > 1.0 - 1e-9) {
    ++delay_steps_;
    delay_fraction_ = 0.0;
  } else if (delay_fraction_ < 1e-9) {
    delay_fraction_ = 0.0;
  }
  ideal_ = motor.time_constant_s <= 0.0;
  if (!ideal_) {
    const double constants[2] = {motor.time_constant_s, motor.FallTimeConstant()};
    const double h = step_s, fh = delay_fraction_ * step_s;
    for (int i = 0; i < 2; ++i) {
      const double T = constants[i];
      decay_[i] = {std::exp(-fh / T), std::exp(-0.5 * h / T), std::exp(-std::max(0.5 * h - fh, 0.0) / T),
                   std::exp(-(h - fh) / T)};
    }
  }
}

Plant::Plant(const Airframe& airframe, double step_s)
    : airframe_(airframe), mixer_(airframe), step_s_(step_s), motor_timing_(airframe.motor, step_s) {
  for (int r = 0; r < 3; ++r) {
    for (int i = 0; i < 4; ++i) torque_from_speed_squared_[r][i] = mixer_.matrix()(r + 1, i);
  }
  for (int i = 0; i < 4; ++i) spin_[i] = airframe.rotors[i].spin_direction;
  for (int i = 0; i < 3; ++i) {
    inertia_[i] = airframe.inertia_kg_m2[i];
    inverse_inertia_[i] = 1.0 / inertia_[i];
  }
  thrust_over_mass_ = airframe.thrust_coefficient_N_per_rad2_s2 / airframe.mass_kg;
  rotor_inertia_ = airframe.rotor_inertia_kg_m2;
  has_drag_ = airframe.aero.HasDrag();
  const AeroModel& aero = airframe.aero;
  drag_ = {.mass_kg = airframe.mass_kg, .linear_drag_xy_1_s = aero.linear_drag_xy_1_s,
           .linear_drag_z_1_s = aero.linear_drag_z_1_s, .quadratic_drag_N_per_m2_s2 = aero.quadratic_drag_N_per_m2_s2,
           .centre_offset_m = aero.centre_offset_m};
  inverse_four_hover_speed_ = 1.0 / (4.0 * airframe.HoverSpeed());
  ResetToHover(Eigen::Vector3d::Zero());
}

void Plant::Reset(const PlantState& state) {
  state_ = state;
  command_history_.Reset(motor_timing_.delay_steps(), state.rotor_speed_rad_s);
  steps_ = 0;
}

void Plant::ResetToHover(const Eigen::Vector3d& position_W_m) {
  PlantState hover;
  hover.position_W_m = position_W_m;
  hover.rotor_speed_rad_s.setConstant(airframe_.HoverSpeed());
  Reset(hover);
}

[[gnu::always_inline]] inline RotorForcing Plant::Forcing(const double (&speed_rad_s)[4]) const {
  return RotorForcingOf(speed_rad_s, spin_, torque_from_speed_squared_, external_torque_B_Nm_, thrust_over_mass_,
                        rotor_inertia_, inverse_four_hover_speed_);
}

// Inlined into Step(): called through memory, the stage arrays hit store-to-load forwarding stalls.
[[gnu::always_inline]] inline void Plant::Derivative(const double (&x)[13], const RotorForcing& f,
                                                     double (&dx)[13]) const {
  RigidBodyDerivative(x, f, external_acceleration_, airframe_.gravity_m_s2, inertia_, inverse_inertia_, dx);
  if (has_drag_) AddDrag(x, f, drag_, wind_velocity_W_m_s_, inverse_inertia_, dx);
}

void Plant::Step(const Eigen::Vector4d& speed_command_rad_s, const Disturbance& disturbance) {
  const MotorModel& motor = airframe_.motor;
  command_history_.Push(speed_command_rad_s.cwiseMax(motor.speed_min_rad_s).cwiseMin(motor.speed_max_rad_s));
  const double delay_fraction = motor_timing_.delay_fraction();
  const Eigen::Vector4d& newer = command_history_.Newer();
  const Eigen::Vector4d& older = delay_fraction > 0.0 ? command_history_.Older() : newer;
  for (int i = 0; i < 3; ++i) {
    wind_velocity_W_m_s_[i] = disturbance.wind_velocity_W_m_s[i];
    external_acceleration_[i] = disturbance.force_W_N[i] / airframe_.mass_kg;
    external_torque_B_Nm_[i] = disturbance.torque_B_Nm[i];
  }

  // Rotor speeds at the RK4 stage times t, t + h/2, t + h from the exact motor solution.
  double speed_start[4], speed_half[4], speed_end[4];
  for (int i = 0; i < 4; ++i) {
    motor_timing_.StageSpeeds(state_.rotor_speed_rad_s[i], older[i], newer[i], speed_start[i], speed_half[i],
                              speed_end[i]);
  }
  // Ideal motors with a whole-step delay hold one speed over the step: one forcing serves all stages.
  const bool constant_speed = motor_timing_.ideal() && delay_fraction == 0.0;
  const RotorForcing f_start = Forcing(speed_start);
  const RotorForcing f_half = constant_speed ? f_start : Forcing(speed_half);
  const RotorForcing f_end = constant_speed ? f_start : Forcing(speed_end);

  // Classical RK4 on the rigid-body state (p, v, q, ω).
  constexpr int n = 13;
  double x[n], k1[n], k2[n], k3[n], k4[n], stage[n];
  std::copy_n(state_.position_W_m.data(), 3, x);
  std::copy_n(state_.velocity_W_m_s.data(), 3, x + 3);
  std::copy_n(state_.attitude_WB.data(), 4, x + 6);
  std::copy_n(state_.rate_B_rad_s.data(), 3, x + 10);
  const double h = step_s_;
  Derivative(x, f_start, k1);
  for (int i = 0; i < n; ++i) stage[i] = x[i] + 0.5 * h * k1[i];
  Derivative(stage, f_half, k2);
  for (int i = 0; i < n; ++i) stage[i] = x[i] + 0.5 * h * k2[i];
  Derivative(stage, f_half, k3);
  for (int i = 0; i < n; ++i) stage[i] = x[i] + h * k3[i];
  Derivative(stage, f_end, k4);
  const double sixth = h / 6.0;
  for (int i = 0; i < n; ++i) x[i] += sixth * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);

  const double inverse_norm = 1.0 / std::sqrt(x[6] * x[6] + x[7] * x[7] + x[8] * x[8] + x[9] * x[9]);
  for (int i = 6; i < 10; ++i) x[i] *= inverse_norm;
  std::copy_n(x, 3, state_.position_W_m.data());
  std::copy_n(x + 3, 3, state_.velocity_W_m_s.data());
  std::copy_n(x + 6, 4, state_.attitude_WB.data());
  std::copy_n(x + 10, 3, state_.rate_B_rad_s.data());
  std::copy_n(speed_end, 4, state_.rotor_speed_rad_s.data());
  ++steps_;
}

}  // namespace quadtune
