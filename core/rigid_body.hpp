// The rigid-body quadrotor's laws for one vehicle (docs/model.md §1.3–§1.6), written once: Plant
// (core/plant.cpp) applies them to its vehicle and PlantLanes (core/plant_lanes.cpp) to each lane in turn,
// so that the two are the same law bit for bit. The state is x = (p_W, v_W, q_WB, w_B), 13 doubles; each
// function does its operations in one fixed order (no Eigen expression whose evaluation order could differ).
#pragma once

#include <cmath>

namespace quadtune {

/// What the rotors do to the rigid body at one instant.
struct RotorForcing {
  double specific_thrust_m_s2;  // c_T ΣΩ² / m
  double torque_B_Nm[3];        // the mixer's torque rows on Ω², plus any external torque
  double rotor_momentum;        // J_r·Ω_r [kg·m²/s], Ω_r = Σ s_i Ω_i
  double rotor_drag_scale;      // ΣΩ/(4 Ω_hover), for the linear rotor drag
};

/// The forcing of rotor speeds Ω_i [rad/s] (paper Eqs. 1–3): thrust along body z and the torques of the
/// mixer's rows (docs/model.md §1.4), the rotors' net angular momentum for the gyroscopic term (§1.5).
[[gnu::always_inline]] inline RotorForcing RotorForcingOf(const double (&speed_rad_s)[4], const double (&spin)[4],
                                                          const double (&torque_from_speed_squared)[3][4],
                                                          const double (&external_torque_B_Nm)[3],
                                                          double thrust_over_mass, double rotor_inertia_kg_m2,
                                                          double inverse_four_hover_speed) {
  double speed_squared[4];
  double sum_squared = 0.0, net_speed = 0.0, sum_speed = 0.0;
  for (int i = 0; i < 4; ++i) {
    speed_squared[i] = speed_rad_s[i] * speed_rad_s[i];
    sum_squared += speed_squared[i];
    net_speed += spin[i] * speed_rad_s[i];
    sum_speed += speed_rad_s[i];
  }
  RotorForcing f;
  f.specific_thrust_m_s2 = thrust_over_mass * sum_squared;
  for (int k = 0; k < 3; ++k) {
    const double(&row)[4] = torque_from_speed_squared[k];
    f.torque_B_Nm[k] = row[0] * speed_squared[0] + row[1] * speed_squared[1] + row[2] * speed_squared[2] +
                       row[3] * speed_squared[3] + external_torque_B_Nm[k];
  }
  f.rotor_momentum = rotor_inertia_kg_m2 * net_speed;
  f.rotor_drag_scale = sum_speed * inverse_four_hover_speed;
  return f;
}

/// dx = f(x) of the 13 rigid-body states without drag (docs/model.md §1.3, §1.5): gravity, thrust along the
/// third column of R_WB(q) and an external acceleration; q̇ = ½ q ⊗ (0, w); J ẇ = τ − w × (J w) − w × (0, 0, h).
[[gnu::always_inline]] inline void RigidBodyDerivative(const double (&x)[13], const RotorForcing& f,
                                                       const double (&external_acceleration_W_m_s2)[3],
                                                       double gravity_m_s2, const double (&inertia_kg_m2)[3],
                                                       const double (&inverse_inertia)[3], double (&dx)[13]) {
  const double qw = x[6], qx = x[7], qy = x[8], qz = x[9];
  const double p = x[10], q = x[11], r = x[12];
  const double a = f.specific_thrust_m_s2;
  dx[0] = x[3];
  dx[1] = x[4];
  dx[2] = x[5];
  dx[3] = a * 2.0 * (qx * qz + qw * qy) + external_acceleration_W_m_s2[0];
  dx[4] = a * 2.0 * (qy * qz - qw * qx) + external_acceleration_W_m_s2[1];
  dx[5] = a * (1.0 - 2.0 * (qx * qx + qy * qy)) + external_acceleration_W_m_s2[2] - gravity_m_s2;
  dx[6] = 0.5 * (-qx * p - qy * q - qz * r);
  dx[7] = 0.5 * (qw * p + qy * r - qz * q);
  dx[8] = 0.5 * (qw * q - qx * r + qz * p);
  dx[9] = 0.5 * (qw * r + qx * q - qy * p);
  const double jp = inertia_kg_m2[0] * p, jq = inertia_kg_m2[1] * q, jr = inertia_kg_m2[2] * r;
  const double h = f.rotor_momentum;
  dx[10] = inverse_inertia[0] * (f.torque_B_Nm[0] - (q * jr - r * jq) - h * q);
  dx[11] = inverse_inertia[1] * (f.torque_B_Nm[1] - (r * jp - p * jr) + h * p);
  dx[12] = inverse_inertia[2] * (f.torque_B_Nm[2] - (p * jq - q * jp));
}

/// The airframe's drag (docs/model.md §1.6, AeroModel) on the air velocity v − wind: the linear rotor drag
/// scaled by the rotor speeds and the quadratic body drag, in body axes, acting at (0, 0, d); added to the
/// translational and the roll/pitch derivatives.
struct DragConstants {
  double mass_kg, linear_drag_xy_1_s, linear_drag_z_1_s, quadratic_drag_N_per_m2_s2, centre_offset_m;
};
[[gnu::always_inline]] inline void AddDrag(const double (&x)[13], const RotorForcing& f, const DragConstants& c,
                                           const double (&wind_velocity_W_m_s)[3], const double (&inverse_inertia)[3],
                                           double (&dx)[13]) {
  // R_WB as RotationFromQuaternion (core/plant.cpp) builds it.
  const double w = x[6], qx = x[7], qy = x[8], qz = x[9];
  const double R[3][3] = {{1.0 - 2.0 * (qy * qy + qz * qz), 2.0 * (qx * qy - w * qz), 2.0 * (qx * qz + w * qy)},
                          {2.0 * (qx * qy + w * qz), 1.0 - 2.0 * (qx * qx + qz * qz), 2.0 * (qy * qz - w * qx)},
                          {2.0 * (qx * qz - w * qy), 2.0 * (qy * qz + w * qx), 1.0 - 2.0 * (qx * qx + qy * qy)}};
  double air_W[3], air_B[3], force_B[3], force_W[3];
  for (int i = 0; i < 3; ++i) air_W[i] = x[3 + i] - wind_velocity_W_m_s[i];
  for (int i = 0; i < 3; ++i) air_B[i] = R[0][i] * air_W[0] + R[1][i] * air_W[1] + R[2][i] * air_W[2];
  const double m = c.mass_kg;
  const double scale = -m * f.rotor_drag_scale;
  force_B[0] = scale * c.linear_drag_xy_1_s * air_B[0];
  force_B[1] = scale * c.linear_drag_xy_1_s * air_B[1];
  force_B[2] = scale * c.linear_drag_z_1_s * air_B[2];
  const double air_speed = std::sqrt(air_W[0] * air_W[0] + air_W[1] * air_W[1] + air_W[2] * air_W[2]);
  const double quadratic = c.quadratic_drag_N_per_m2_s2 * air_speed;
  for (int i = 0; i < 3; ++i) force_B[i] -= quadratic * air_B[i];
  // R·F_B with rows 0 and 1 summed ((a0 + a1) + a2) and row 2 as a0 + (a1 + a2): the order Eigen's 3×3
  // product took when this was an Eigen expression, kept so that results stay what they were.
  for (int i = 0; i < 2; ++i) force_W[i] = R[i][0] * force_B[0] + R[i][1] * force_B[1] + R[i][2] * force_B[2];
  force_W[2] = R[2][0] * force_B[0] + (R[2][1] * force_B[1] + R[2][2] * force_B[2]);
  for (int i = 0; i < 3; ++i) dx[3 + i] += force_W[i] / m;
  // Torque of the drag acting at (0, 0, d) in body axes: (0, 0, d) × F_B.
  const double d = c.centre_offset_m;
  dx[10] += inverse_inertia[0] * (-d * force_B[1]);
  dx[11] += inverse_inertia[1] * (d * force_B[0]);
}

}  // namespace quadtune
