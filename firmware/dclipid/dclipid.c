/* dclipid.c: the DCLIPID controller step in C99 float32 (see dclipid.h). Each block names the C++
 * function of quadtune's core/ it mirrors, operation for operation. */
#include "dclipid.h"

#include <math.h> /* tanhf, sqrtf only */

#define DCLIPID_PI 3.14159265358979323846f
#define DCLIPID_HALF_PI 1.57079632679489661923f

static float abs_f(float x) { return x < 0.0f ? -x : x; }
static float min_f(float a, float b) { return a < b ? a : b; }
static float max_f(float a, float b) { return a > b ? a : b; }
static float clamp_f(float x, float lo, float hi) { return x < lo ? lo : (x > hi ? hi : x); }

/* atan(t) for t in [0, 1]: two half-angle reductions, then the Taylor series to t^11. */
static float atan_unit(float t) {
  const float r1 = t / (1.0f + sqrtf(1.0f + t * t));    /* <= tan(pi/8) */
  const float r2 = r1 / (1.0f + sqrtf(1.0f + r1 * r1)); /* <= tan(pi/16) */
  const float z = r2 * r2;
  const float series =
      1.0f - z * (1.0f / 3.0f - z * (1.0f / 5.0f - z * (1.0f / 7.0f - z * (1.0f / 9.0f - z * (1.0f / 11.0f)))));
  return 4.0f * r2 * series;
}

float dclipid_atan2f(float y, float x) {
  const float ax = abs_f(x), ay = abs_f(y);
  float a;
  if (ax == 0.0f && ay == 0.0f) return 0.0f;
  a = ay <= ax ? atan_unit(ay / ax) : DCLIPID_HALF_PI - atan_unit(ax / ay);
  if (x < 0.0f) a = DCLIPID_PI - a;
  return y < 0.0f ? -a : a;
}

float dclipid_asinf(float s) {
  /* cos = sqrt((1 - s)(1 + s)): 1 - s is exact for |s| >= 0.5, so no cancellation near +-1 */
  const float c = clamp_f(s, -1.0f, 1.0f);
  return dclipid_atan2f(c, sqrtf(max_f(0.0f, (1.0f - c) * (1.0f + c))));
}

/* EulerFromQuaternion (core/control_common.cpp) */
typedef struct euler {
  float roll, pitch, yaw;
  float sin_roll, cos_roll, sin_pitch, cos_pitch, sin_yaw, cos_yaw;
} euler_t;

static euler_t euler_from_quaternion(const float q[4]) {
  const float w = q[0], x = q[1], y = q[2], z = q[3];
  const float r11 = 1.0f - 2.0f * (y * y + z * z), r21 = 2.0f * (x * y + w * z);
  const float r31 = 2.0f * (x * z - w * y), r32 = 2.0f * (y * z + w * x), r33 = 1.0f - 2.0f * (x * x + y * y);
  euler_t e;
  e.sin_pitch = clamp_f(-r31, -1.0f, 1.0f);
  e.cos_pitch = sqrtf(r32 * r32 + r33 * r33);
  e.roll = dclipid_atan2f(r32, r33);
  e.pitch = dclipid_atan2f(e.sin_pitch, e.cos_pitch);
  e.yaw = dclipid_atan2f(r21, r11);
  if (e.cos_pitch > 1e-9f) {
    const float inv = 1.0f / sqrtf(r11 * r11 + r21 * r21);
    e.sin_roll = r32 / e.cos_pitch;
    e.cos_roll = r33 / e.cos_pitch;
    e.sin_yaw = r21 * inv;
    e.cos_yaw = r11 * inv;
  } else { /* gimbal lock (never reached under a tilt limit below 90 deg): roll and yaw are not separable */
    e.sin_roll = 0.0f;
    e.cos_roll = 1.0f;
    e.sin_yaw = 0.0f;
    e.cos_yaw = 1.0f;
  }
  return e;
}

static float wrap_angle(float a) { /* WrapAngle: to (-pi, pi] */
  while (a > DCLIPID_PI) a -= 2.0f * DCLIPID_PI;
  while (a <= -DCLIPID_PI) a += 2.0f * DCLIPID_PI;
  return a;
}

static float tanh_law(float error, float gain, float limit) { return limit * tanhf(gain * error / limit); }

/* Pid::Update (core/pid.cpp): derivative on the measurement, clamped integrator and output. */
static float pid_update(dclipid_pid_state_t *s, float kp, float ki, float kd, float setpoint, float measurement,
                        const dclipid_params_t *p, float alpha) {
  const float dt = p->position_dt_s;
  const float inverse_dt = 1.0f / dt;
  const float limit = p->velocity_integrator_limit_m_s2;
  float error, raw_rate, u;
  if (s->first) {
    s->previous_measurement = measurement;
    s->first = 0;
  }
  error = setpoint - measurement;
  s->integral = clamp_f(s->integral + ki * error * dt, -limit, limit);
  raw_rate = (measurement - s->previous_measurement) * inverse_dt;
  s->derivative += alpha * (raw_rate - s->derivative);
  s->previous_measurement = measurement;
  u = kp * error + s->integral - kd * s->derivative;
  return clamp_f(u, -p->velocity_output_limit_m_s2, p->velocity_output_limit_m_s2);
}

/* ThrustAndTiltFromAcceleration (core/control_common.cpp): exact inversion of R = Rz Ry Rx. */
static void thrust_and_tilt(dclipid_state_t *s, const dclipid_params_t *p, const float u[3], const euler_t *e) {
  const float tilt_cosine = max_f(e->cos_roll * e->cos_pitch, 0.5f);
  const float sy = e->sin_yaw, cy = e->cos_yaw;
  const float vertical = u[2] + p->gravity_m_s2;
  const float norm = sqrtf(u[0] * u[0] + u[1] * u[1] + vertical * vertical);
  const float pitch = dclipid_atan2f(u[0] * cy + u[1] * sy, vertical);
  const float roll = norm > 0.0f ? dclipid_asinf(clamp_f((u[0] * sy - u[1] * cy) / norm, -1.0f, 1.0f)) : 0.0f;
  s->thrust_N = clamp_f(p->mass_kg * (p->gravity_m_s2 + u[2]) / tilt_cosine, 0.0f, p->max_thrust_N);
  s->pitch_sp_rad = clamp_f(pitch, -p->tilt_limit_rad, p->tilt_limit_rad);
  s->roll_sp_rad = clamp_f(roll, -p->tilt_limit_rad, p->tilt_limit_rad);
}

/* HsicStep (core/hsic.hpp) in float: characteristic state, then the incremental mode. Written here once more
 * because this file is the standalone C99 module firmware builds without quadtune; tests/firmware/
 * dclipid_c_test.cpp pins it to HsicStep state by state. */
float dclipid_hsic_update(dclipid_hsic_state_t *s, const dclipid_params_t *p, int axis, float e) {
  const float kp = p->hsic_kp[axis], ki = p->hsic_ki[axis], kd = p->hsic_kd[axis];
  const float dt = p->rate_dt_s;
  const float de = e - s->e1;
  const float d2e = e - 2.0f * s->e1 + s->e2;
  const float magnitude = abs_f(e);
  const int at_extremum = de * s->de1 < 0.0f;
  const int large = magnitude >= p->hsic_error_large_rad_s;
  const int canonical = p->hsic_preset != DCLIPID_PRESET_PAPER_LITERAL;
  const float pid_increment = kp * de + ki * dt * e + (kd / dt) * d2e;
  float du;
  int state;
  if (at_extremum) s->extremum = s->e1;
  if (magnitude <= p->hsic_error_small_rad_s) {
    state = 1;
  } else if (e * de > 0.0f || de == 0.0f) {
    state = large ? 2 : 3;
  } else if (large) {
    state = at_extremum ? 4 : 5;
  } else {
    state = at_extremum ? 6 : 7;
  }
  switch (state) {
    case 1: du = kp * de + ki * dt * e; break;                            /* gamma2: incremental PI */
    case 2: du = p->hsic_k1 * pid_increment; break;                      /* gamma6 */
    case 3: du = pid_increment; break;                                   /* gamma5 */
    case 4: du = canonical ? p->hsic_k1 * kp * s->extremum : 0.0f; break; /* gamma3 | gamma1 */
    case 5: du = canonical ? 0.0f : p->hsic_k1 * kp * s->extremum; break; /* gamma1 | gamma3 */
    case 6: du = p->hsic_k2 * kp * s->extremum; break;                   /* gamma4 */
    default: du = 0.0f; break;                                           /* gamma1: hold */
  }
  s->u = clamp_f(s->u + du, -p->hsic_output_limit_rad_s2, p->hsic_output_limit_rad_s2);
  s->e2 = s->e1;
  s->e1 = e;
  s->de1 = de;
  s->state = state;
  return s->u;
}

void dclipid_reset(dclipid_state_t *s, const dclipid_params_t *p) {
  const float dn = p->position_dt_s * p->velocity_derivative_cutoff_rad_s;
  int i;
  s->tick = 0;
  s->velocity_derivative_alpha = dn / (1.0f + dn);
  for (i = 0; i < 3; ++i) {
    s->velocity[i].integral = 0.0f;
    s->velocity[i].derivative = 0.0f;
    s->velocity[i].previous_measurement = 0.0f;
    s->velocity[i].first = 1;
    s->hsic[i].u = 0.0f;
    s->hsic[i].e1 = 0.0f;
    s->hsic[i].e2 = 0.0f;
    s->hsic[i].de1 = 0.0f;
    s->hsic[i].extremum = 0.0f;
    s->hsic[i].state = 1;
    s->velocity_sp_W_m_s[i] = 0.0f;
    s->acceleration_sp_W_m_s2[i] = 0.0f;
    s->rate_sp_B_rad_s[i] = 0.0f;
    s->angular_acceleration_sp_B_rad_s2[i] = 0.0f;
  }
  s->thrust_N = 0.0f;
  s->roll_sp_rad = 0.0f;
  s->pitch_sp_rad = 0.0f;
  for (i = 0; i < 4; ++i) s->last_command_rad_s[i] = p->hover_speed_rad_s;
}

void dclipid_step(dclipid_state_t *s, const dclipid_params_t *p, const dclipid_input_t *in, float out[4]) {
  const euler_t e = euler_from_quaternion(in->attitude_WB);
  const float *J = p->inertia_kg_m2;
  const float *w = in->rate_B_rad_s;
  float wrench[4], h, net = 0.0f;
  int i, j;
  /* DclipidController::Update: the outer loops on their schedule, then HSIC every step. */
  if (s->tick % p->attitude_every == 0) {
    if ((s->tick / p->attitude_every) % p->position_every == 0) {
      for (i = 0; i < 3; ++i) {
        s->velocity_sp_W_m_s[i] = tanh_law(in->position_sp_W_m[i] - in->position_W_m[i], p->position_gain_1_s[i],
                                           p->position_limit_m_s[i]);
      }
      for (i = 0; i < 3; ++i) {
        s->acceleration_sp_W_m_s2[i] =
            pid_update(&s->velocity[i], p->velocity_kp[i], p->velocity_ki[i], p->velocity_kd[i],
                       s->velocity_sp_W_m_s[i], in->velocity_W_m_s[i], p, s->velocity_derivative_alpha);
      }
      thrust_and_tilt(s, p, s->acceleration_sp_W_m_s2, &e);
    }
    {
      const float error[3] = {s->roll_sp_rad - e.roll, s->pitch_sp_rad - e.pitch, wrap_angle(in->yaw_sp_rad - e.yaw)};
      float d[3];
      for (i = 0; i < 3; ++i) d[i] = tanh_law(error[i], p->attitude_gain_1_s[i], p->attitude_limit_rad_s[i]);
      /* BodyRatesFromEulerRates */
      s->rate_sp_B_rad_s[0] = d[0] - e.sin_pitch * d[2];
      s->rate_sp_B_rad_s[1] = e.cos_roll * d[1] + e.sin_roll * e.cos_pitch * d[2];
      s->rate_sp_B_rad_s[2] = -e.sin_roll * d[1] + e.cos_roll * e.cos_pitch * d[2];
    }
  }
  for (i = 0; i < 3; ++i) {
    s->angular_acceleration_sp_B_rad_s2[i] = dclipid_hsic_update(&s->hsic[i], p, i, s->rate_sp_B_rad_s[i] - w[i]);
  }
  ++s->tick;
  /* Actuation::Command: corrected Eq. 20 with the gyroscopic term of the last command, mixer inverse. */
  for (i = 0; i < 4; ++i) net += p->spin[i] * s->last_command_rad_s[i];
  h = p->rotor_inertia_kg_m2 * net;
  {
    const float *u = s->angular_acceleration_sp_B_rad_s2;
    wrench[0] = s->thrust_N;
    wrench[1] = J[0] * u[0] - w[1] * w[2] * (J[1] - J[2]) + h * w[1];
    wrench[2] = J[1] * u[1] - w[2] * w[0] * (J[2] - J[0]) - h * w[0];
    wrench[3] = J[2] * u[2] - w[0] * w[1] * (J[0] - J[1]);
  }
  for (i = 0; i < 4; ++i) {
    float squared = 0.0f;
    for (j = 0; j < 4; ++j) squared += p->inverse_mixer[i][j] * wrench[j];
    out[i] = sqrtf(min_f(max_f(squared, p->speed_squared_min), p->speed_squared_max));
    s->last_command_rad_s[i] = out[i];
  }
}
