/* dclipid.h: reference C99 implementation of the DCLIPID quadrotor controller step (Zhang et al. 2024,
 * "Intelligent PID Control Method for Quadrotor UAV with Serial Humanoid Intelligence", as resolved in
 * quadtune's docs/controllers.md §2.1–§3.5), for a firmware module to compile.
 *
 *   position V·tanh(K·e/V) → velocity PID → thrust and (roll, pitch) setpoints → attitude W·tanh(K·e/W)
 *   → Euler→body rates → HSIC-PID per body axis → corrected Eq. 20 → mixer inverse → rotor speeds.
 *
 * It computes, in float32, what quadtune's C++ DclipidController computes in double: same operations, same
 * order, same loop schedule. No allocation, no global state, no libm beyond tanhf and sqrtf. The inverse
 * trigonometric functions the Euler angles and the attitude extraction need are computed here:
 *   dclipid_atan2f: two half-angle reductions atan t = 2·atan(t / (1 + sqrt(1 + t²))) bring |t| ≤ 1 to
 *     ≤ tan(π/16), then the alternating Taylor series to t¹¹ (truncation < 0.1989¹³/13 = 6e-11 rad); the
 *     result is within a few float ulps of atan2 (measured: ≤ 4.8e-7 rad on a grid over all quadrants,
 *     tests/firmware/dclipid_c_test.cpp);
 *   dclipid_asinf(s) = atan2(s, sqrt(1 − s²)).
 * Units SI, frames as quadtune's: world ENU (z up), body FLU (x nose, y left, z up), attitude the unit
 * quaternion (w, x, y, z) body→world, ZYX Euler angles. Parameters: a header written by
 * `quadtune export --format c` (see dclipid_params.h).
 */
#ifndef DCLIPID_H
#define DCLIPID_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define DCLIPID_PRESET_CANONICAL 0     /* λ4 → extremum kick, λ5 → hold (default) */
#define DCLIPID_PRESET_PAPER_LITERAL 1 /* λ4 → hold, λ5 → extremum kick, as printed in the paper */

/* Everything the controller needs, airframe included (written by quadtune export --format c). */
typedef struct dclipid_params {
  /* Loop schedule: the rate (HSIC) loop runs every step, the attitude loop every attitude_every-th step,
   * the position/velocity loop every position_every-th attitude step. */
  float rate_dt_s;
  float position_dt_s;
  int32_t attitude_every;
  int32_t position_every;
  /* Airframe */
  float mass_kg;
  float gravity_m_s2;
  float inertia_kg_m2[3];       /* Jx, Jy, Jz */
  float rotor_inertia_kg_m2;    /* J_r of one rotor */
  float spin[4];                /* +1: rotor spins about +z_B (CCW seen from above), -1: CW */
  float max_thrust_N;           /* 4 c_T W_max^2 */
  float speed_squared_min;      /* W_min^2 [rad^2/s^2] */
  float speed_squared_max;      /* W_max^2 */
  float hover_speed_rad_s;      /* sqrt(m g / (4 c_T)) */
  float inverse_mixer[4][4];    /* W_i^2 = sum_j inverse_mixer[i][j] * (F, tau_x, tau_y, tau_z)_j */
  /* Position tanh law v_sp = V tanh(K e / V) */
  float position_gain_1_s[3];
  float position_limit_m_s[3];
  /* Velocity PID (derivative on the measurement, first-order low-pass N) */
  float velocity_kp[3];
  float velocity_ki[3];
  float velocity_kd[3];
  float velocity_derivative_cutoff_rad_s;
  float velocity_integrator_limit_m_s2;
  float velocity_output_limit_m_s2;
  float tilt_limit_rad;
  /* Attitude tanh law */
  float attitude_gain_1_s[3];
  float attitude_limit_rad_s[3];
  /* HSIC-PID (paper Eqs. 16-18), one instance per body axis */
  float hsic_kp[3];
  float hsic_ki[3];
  float hsic_kd[3];
  float hsic_k1;
  float hsic_k2;
  float hsic_error_small_rad_s; /* M_min */
  float hsic_error_large_rad_s; /* M_max */
  float hsic_output_limit_rad_s2;
  int32_t hsic_preset;          /* DCLIPID_PRESET_* */
} dclipid_params_t;

/* What the firmware's estimator provides each rate-loop step, and the setpoint. */
typedef struct dclipid_input {
  float position_W_m[3];
  float velocity_W_m_s[3];
  float attitude_WB[4]; /* unit quaternion (w, x, y, z) */
  float rate_B_rad_s[3];
  float position_sp_W_m[3];
  float yaw_sp_rad;
} dclipid_input_t;

typedef struct dclipid_pid_state {
  float integral;
  float derivative;
  float previous_measurement;
  int32_t first;
} dclipid_pid_state_t;

typedef struct dclipid_hsic_state {
  float u;        /* last output [rad/s^2] */
  float e1, e2;   /* e(t-1), e(t-2) */
  float de1;      /* de(t-1) */
  float extremum; /* e_m */
  int32_t state;  /* last characteristic state lambda, 1..7 */
} dclipid_hsic_state_t;

/* The controller's memory; all fields readable for logging. */
typedef struct dclipid_state {
  int32_t tick;
  float velocity_derivative_alpha; /* dt N / (1 + dt N) */
  dclipid_pid_state_t velocity[3];
  dclipid_hsic_state_t hsic[3];
  float velocity_sp_W_m_s[3];
  float acceleration_sp_W_m_s2[3];
  float thrust_N;
  float roll_sp_rad;
  float pitch_sp_rad;
  float rate_sp_B_rad_s[3];
  float angular_acceleration_sp_B_rad_s2[3];
  float last_command_rad_s[4];
} dclipid_state_t;

/* Sets the state for a start in hover (call before the first step and after disarming). */
void dclipid_reset(dclipid_state_t *state, const dclipid_params_t *params);

/* One rate-loop step: the rotor speed commands [rad/s] for the four rotors of the params' mixer. */
void dclipid_step(dclipid_state_t *state, const dclipid_params_t *params, const dclipid_input_t *input,
                  float rotor_speed_cmd_rad_s[4]);

/* One step of one axis's HSIC rate rule (part of dclipid_step; public for tests and logging): the rate error e
 * [rad/s] in, the angular-acceleration setpoint [rad/s^2] out; sets state->state to lambda 1..7. */
float dclipid_hsic_update(dclipid_hsic_state_t *state, const dclipid_params_t *params, int axis, float e);

/* The float inverse trigonometric functions the controller uses (see the top of this file). */
float dclipid_atan2f(float y, float x);
float dclipid_asinf(float s);

#ifdef __cplusplus
}
#endif

#endif /* DCLIPID_H */
