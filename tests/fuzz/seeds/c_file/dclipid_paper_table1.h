/* dclipid_params.h: DCLIPID parameters for firmware/dclipid/dclipid.h (C99), written by quadtune 0.1.0 (quadtune export).
 * Gains: dclipid_paper_table1.yaml (dclipid, made for airframe 'paper_table1'); airframe: paper_table1.yaml ('paper_table1').
 * Parameters of the DCLIPID C99 reference implementation (firmware/dclipid/dclipid.{h,c}) for airframe 'paper_table1'.
 * No stock firmware runs DCLIPID: a firmware module includes this header in one translation unit,
 * keeps a dclipid_state_t, calls dclipid_reset(&state, &DCLIPID_PARAMS) when arming and
 * dclipid_step(&state, &DCLIPID_PARAMS, &input, rotor_speed_cmd) every 1 ms (the rate loop), and maps
 * the rotor speed commands [rad/s] to its ESC protocol with the motor's own throttle map.
 * The step is float32, as the simulator's C++ DclipidController in double: inputs are the estimator's
 * position, velocity (world ENU), attitude quaternion (w, x, y, z) body FLU -> world and body rates.
 * Rotor order and spins are the airframe file's; the mixer inverse below encodes them.
 */
#ifndef DCLIPID_PARAMS_H
#define DCLIPID_PARAMS_H

#include "dclipid.h"

static const dclipid_params_t DCLIPID_PARAMS = {
    .rate_dt_s = 0.001f, /* s: 1 / loop_rates_hz.rate */
    .position_dt_s = 0.001f, /* s: 1 / loop_rates_hz.position */
    .attitude_every = 1, /* loop_rates_hz.rate / loop_rates_hz.attitude */
    .position_every = 1, /* loop_rates_hz.attitude / loop_rates_hz.position */
    .mass_kg = 2.0f, /* kg: airframe mass_kg */
    .gravity_m_s2 = 9.8f, /* m/s^2: airframe gravity_m_s2 */
    .inertia_kg_m2 = {0.0108634f, 0.0108634f, 0.0124605f}, /* kg m^2: airframe inertia_kg_m2 (x, y, z) */
    .rotor_inertia_kg_m2 = 0.00006f, /* kg m^2: airframe rotor_inertia_kg_m2 */
    .spin = {-1.0f, -1.0f, 1.0f, 1.0f}, /* airframe rotors[].spin (+1 ccw) */
    .max_thrust_N = 80.128f, /* N: 4 c_T W_max^2 */
    .speed_squared_min = 0.0f, /* rad^2/s^2: motor.speed_min_rad_s^2 */
    .speed_squared_max = 640000.0f, /* rad^2/s^2: motor.speed_max_rad_s^2 */
    .hover_speed_rad_s = 395.6634f, /* rad/s: sqrt(m g / (4 c_T)) */
    .inverse_mixer = {{7987.22f, -56478.176f, 56478.176f, 333333.34f},
                      {7987.22f, 56478.176f, -56478.176f, 333333.34f},
                      {7987.22f, 56478.176f, 56478.176f, -333333.34f},
                      {7987.22f, -56478.176f, -56478.176f, -333333.34f}}, /* inverse of the mixer of the rotor positions, spins, c_T and c_Q */
    .position_gain_1_s = {5.0f, 5.0f, 5.0f}, /* 1/s: position_tanh.{x,y,z}.gain_1_s */
    .position_limit_m_s = {1.3f, 1.3f, 1.0f}, /* m/s: position_tanh.{x,y,z}.limit_m_s */
    .velocity_kp = {2.0f, 2.0f, 3.0f}, /* 1/s: velocity_pid.{x,y,z}.kp */
    .velocity_ki = {0.5f, 0.5f, 1.0f}, /* 1/s^2: velocity_pid.{x,y,z}.ki */
    .velocity_kd = {0.0f, 0.0f, 0.0f}, /* velocity_pid.{x,y,z}.kd */
    .velocity_derivative_cutoff_rad_s = 50.0f, /* rad/s: velocity_pid.derivative_cutoff_rad_s */
    .velocity_integrator_limit_m_s2 = 5.0f, /* m/s^2: velocity_pid.integrator_limit_m_s2 */
    .velocity_output_limit_m_s2 = 20.0f, /* m/s^2: velocity_pid.output_limit_m_s2 */
    .tilt_limit_rad = 0.61086524f, /* rad: velocity_pid.tilt_limit_deg in rad */
    .attitude_gain_1_s = {10.0f, 10.0f, 6.0f}, /* 1/s: attitude_tanh.{roll,pitch,yaw}.gain_1_s */
    .attitude_limit_rad_s = {4.0f, 4.0f, 3.0f}, /* rad/s: attitude_tanh.{roll,pitch,yaw}.limit_rad_s */
    .hsic_kp = {20.0f, 20.0f, 20.0f}, /* 1/s: hsic.{roll,pitch,yaw}.kp */
    .hsic_ki = {2.0f, 2.0f, 2.0f}, /* 1/s^2: hsic.{roll,pitch,yaw}.ki */
    .hsic_kd = {0.0f, 0.0f, 0.0f}, /* hsic.{roll,pitch,yaw}.kd */
    .hsic_k1 = 2.0f, /* hsic.k1 */
    .hsic_k2 = 0.5f, /* hsic.k2 */
    .hsic_error_small_rad_s = 0.5f, /* rad/s: hsic.error_small_rad_s (M_min) */
    .hsic_error_large_rad_s = 5.0f, /* rad/s: hsic.error_large_rad_s (M_max) */
    .hsic_output_limit_rad_s2 = 200.0f, /* rad/s^2: hsic.output_limit_rad_s2 */
    .hsic_preset = 0, /* hsic.preset canonical */
};

#endif /* DCLIPID_PARAMS_H */
