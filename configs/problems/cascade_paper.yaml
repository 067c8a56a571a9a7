# quadtune problem: the PX4-structured cascade PID on the paper's airframe (ideal motors), judged by the
# paper's Fig. 8 experiments; every loop gain tuned (the paper's Table 2 is missing, docs/ambiguities.md A28).
name: cascade_paper
description: cascade PID on the paper airframe, step and sine (paper Fig. 8), all loop gains
airframe: ../airframes/paper_table1.yaml
gains: ../gains/cascade_paper_table1.yaml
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
  - rate_pid.yaw.kp
tie:                                       # follower: leader (symmetric airframe: y = x, pitch = roll)
  position_p.y: position_p.x
  velocity_pid.y.kp: velocity_pid.x.kp
  velocity_pid.y.ki: velocity_pid.x.ki
  attitude_p.pitch: attitude_p.roll
  rate_pid.pitch.kp: rate_pid.roll.kp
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
  global: {algorithm: GN_DIRECT_L, max_evaluations: 800, seed: 1}
  local: {algorithm: LN_BOBYQA, max_evaluations: 400}
