# quadtune problem: the default of `quadtune tune` and `quadtune compare`.
# DCLIPID on the paper's airframe (docs/model.md §1.2, ideal motors), judged by the paper's Fig. 8
# experiments. "Shared gains" tuning (docs/controllers.md §3.4 (a)): the velocity PID and the HSIC PID gains
# stay at the cascade baseline's values; the tanh outer laws and the HSIC rule parameters are tuned.
# One extra airframe with mass and inertia drawn ±10 % keeps the gains from over-fitting the model
# (and gives the two threads equal work).
name: dclipid_paper
description: DCLIPID on the paper airframe, step and sine (paper Fig. 8), shared baseline PID gains
airframe: ../airframes/paper_table1.yaml   # paths are relative to this file
gains: ../gains/dclipid_paper_table1.yaml  # the start; fields not tuned keep these values
tune:
  - position_tanh.x.gain_1_s
  - position_tanh.x.limit_m_s
  - position_tanh.z.gain_1_s
  - position_tanh.z.limit_m_s
  - attitude_tanh.roll.gain_1_s
  - attitude_tanh.roll.limit_rad_s
  - attitude_tanh.yaw.gain_1_s
  - attitude_tanh.yaw.limit_rad_s
  - hsic.k1
  - hsic.k2
  - hsic.error_small_rad_s
  - hsic.error_large_rad_s
tie:                                       # follower: leader (symmetric airframe: y = x, pitch = roll)
  position_tanh.y.gain_1_s: position_tanh.x.gain_1_s
  position_tanh.y.limit_m_s: position_tanh.x.limit_m_s
  attitude_tanh.pitch.gain_1_s: attitude_tanh.roll.gain_1_s
  attitude_tanh.pitch.limit_rad_s: attitude_tanh.roll.limit_rad_s
bounds: {}                                 # name: [lower, upper] overrides the parameter space
scenarios:
  - {name: step, weight: 1.0}              # 1 m on x, y, z at once, 10 s: Σ ITAE
  - {name: sine, weight: 1.0, duration_s: 19.0}  # 0.1·sin(t), two whole periods measured: 10·Σ max|e|
spread:
  samples: 1
  distribution: uniform                    # uniform | normal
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
