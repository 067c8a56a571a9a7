# quadtune problem: the realistic airframe — a Holybro X500-class PX4 quad (configs/airframes/px4_x500.yaml,
# real motor lag and rotor drag) with PX4-like loop rates from its gains file — on the step and the sine.
# The gains file flies PX4's thrust form (velocity_pid.thrust_form: px4), and the bounds keep every tuned
# value inside PX4's documented parameter ranges on this airframe, so `quadtune export --format px4`
# takes the result without --clamp and PX4 flies it as simulated (tests/app/export_roundtrip_test.cpp).
name: cascade_px4_x500
description: cascade PID on the X500-class PX4 airframe, step and sine
airframe: ../airframes/px4_x500.yaml
gains: ../gains/cascade_px4_x500.yaml
tune:
  - position_p.x
  - position_p.z
  - velocity_pid.x.kp
  - velocity_pid.x.ki
  - velocity_pid.z.kp
  - velocity_pid.z.ki
  - attitude_p.roll
  - attitude_p.yaw
  - rate_pid.roll.kp
  - rate_pid.roll.ki
  - rate_pid.roll.kd
  - rate_pid.yaw.kp
tie:                                       # follower: leader (symmetric airframe: y = x, pitch = roll)
  position_p.y: position_p.x
  velocity_pid.y.kp: velocity_pid.x.kp
  velocity_pid.y.ki: velocity_pid.x.ki
  attitude_p.pitch: attitude_p.roll
  rate_pid.pitch.kp: rate_pid.roll.kp
  rate_pid.pitch.ki: rate_pid.roll.ki
  rate_pid.pitch.kd: rate_pid.roll.kd
bounds:    # PX4's ranges (docs/firmware.md §1.2) in the simulator's units; the default search ranges of
           # velocity_pid.x.ki (0..10, PX4 0..60) and rate_pid.roll.kp/ki/kd (2..80, 0..50, 0..0.5; PX4
           # 0.01..0.5, >= 0, 0..0.01 x 194 rad/s^2 per unit roll torque) are inside PX4's already
  position_p.x: [0.2, 2]                   # MPC_XY_P 0..2
  position_p.z: [0.2, 1.5]                 # MPC_Z_P 0.1..1.5
  velocity_pid.x.kp: [1.2, 5]              # MPC_XY_VEL_P_ACC 1.2..5
  velocity_pid.z.kp: [2, 15]               # MPC_Z_VEL_P_ACC 2..15
  velocity_pid.z.ki: [0.2, 3]              # MPC_Z_VEL_I_ACC 0.2..3
  attitude_p.roll: [1, 12]                 # MC_ROLL_P, MC_PITCH_P 0..12
  attitude_p.yaw: [1, 5]                   # MC_YAW_P 0..5
  rate_pid.yaw.kp: [2, 8.2]                # MC_YAWRATE_P ..0.6 x 13.7 rad/s^2 per unit yaw torque
scenarios:
  - {name: step, weight: 1.0}
  - {name: sine, weight: 1.0, duration_s: 19.0}
spread:
  samples: 1
  distribution: uniform
  mass_fraction: 0.1
  inertia_fraction: 0.1
  motor_time_constant_fraction: 0.2
  seed: 1
limits:
  max_overshoot_percent: 20
  max_saturated_fraction: 0.05
optimizer:
  threads: 2
  global: {algorithm: GN_DIRECT_L, max_evaluations: 600, seed: 1}
  local: {algorithm: LN_BOBYQA, max_evaluations: 300}
