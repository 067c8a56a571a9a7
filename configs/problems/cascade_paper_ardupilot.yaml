# quadtune problem: cascade_paper (the cascade on the paper's airframe, ideal motors, paper Fig. 8 step and
# sine) in ArduPilot's thrust form, starting from configs/gains/cascade_paper_table1_ardupilot.yaml
# (velocity_pid.thrust_form ardupilot). The bounds keep every tuned value inside ArduPilot's documented
# ranges on this airframe (A = 522 rad/s^2 per unit roll/pitch output, 77 per unit yaw; see the header of
# a `quadtune export --format ardupilot` file), so the result exports without --clamp
# (tests/app/export_roundtrip_test.cpp checks the round trip on tuned gains).
name: cascade_paper_ardupilot
description: cascade PID on the paper airframe in ArduPilot's form, step and sine, ArduPilot's ranges
airframe: ../airframes/paper_table1.yaml
gains: ../gains/cascade_paper_table1_ardupilot.yaml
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
  - rate_pid.yaw.kp
tie:                                       # follower: leader (symmetric airframe: y = x, pitch = roll)
  position_p.y: position_p.x
  velocity_pid.y.kp: velocity_pid.x.kp
  velocity_pid.y.ki: velocity_pid.x.ki
  attitude_p.pitch: attitude_p.roll
  rate_pid.pitch.kp: rate_pid.roll.kp
  rate_pid.pitch.ki: rate_pid.roll.ki
bounds:    # ArduPilot's ranges (docs/firmware.md §2.2, app/export_ardupilot_form.cpp) in the simulator's units
  position_p.x: [0.5, 2]                   # PSC_POSXY_P 0.5..2
  position_p.z: [1, 3]                     # PSC_POSZ_P 1..3
  velocity_pid.x.kp: [0.5, 6]              # PSC_VELXY_P 0.1..6
  velocity_pid.x.ki: [0.02, 1]             # PSC_VELXY_I 0.02..1
  velocity_pid.z.kp: [1, 8]                # PSC_VELZ_P 1..8
  velocity_pid.z.ki: [0.02, 1]             # PSC_VELZ_I 0.02..1
  attitude_p.roll: [3, 12]                 # ATC_ANG_RLL_P, ATC_ANG_PIT_P 3..12
  attitude_p.yaw: [3, 12]                  # ATC_ANG_YAW_P 3..12
  rate_pid.roll.kp: [6, 80]                # ATC_RAT_RLL_P 0.01..0.5 x 522 (search range 2..80 inside above 5.2)
  rate_pid.roll.ki: [5.3, 50]              # ATC_RAT_RLL_I 0.01..2 x 522
  rate_pid.yaw.kp: [8, 80]                 # ATC_RAT_YAW_P 0.1..2.5 x 77
scenarios:
  - {name: step, weight: 1.0}
  - {name: sine, weight: 1.0, duration_s: 19.0}
spread:
  samples: 1
  distribution: uniform
  mass_fraction: 0.1
  inertia_fraction: 0.1
  seed: 1
limits:
  max_overshoot_percent: 30
  max_saturated_fraction: 0.05
optimizer:
  threads: 2
  global: {algorithm: GN_DIRECT_L, max_evaluations: 600, seed: 1}
  local: {algorithm: LN_BOBYQA, max_evaluations: 300}
