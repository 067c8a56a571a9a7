# quadtune dispersions: what `quadtune validate --dispersions` draws each case from (the same keys as a
# problem file's validation: section; docs/validation.md §1.2). For the paper's 2 kg, 0.2 m-arm X
# (configs/airframes/paper_table1.yaml, ideal motors) as a built vehicle may differ from its model.
# uniform: {min, max}; normal: {sigma, mean (default: the nominal value), min/max (truncation)}.
validation:
  mass_factor: {distribution: normal, sigma: 0.05, min: 0.85, max: 1.15}     # battery and payload
  inertia_factor: {distribution: normal, sigma: 0.08, min: 0.75, max: 1.25}
  thrust_coefficient_factor: {distribution: uniform, min: 0.9, max: 1.1}    # propeller batch, air density
  motor_time_constant_s: {distribution: uniform, min: 0.0, max: 0.03}       # ESC/motor lag the model omits
  motor_delay_s: {distribution: uniform, min: 0.0, max: 0.004}
  cog_x_m: {distribution: normal, sigma: 0.005, min: -0.02, max: 0.02}      # battery placement [m]
  cog_y_m: {distribution: normal, sigma: 0.005, min: -0.02, max: 0.02}
  battery_sag: {distribution: uniform, min: 0.0, max: 0.15}                 # 4.2 → 3.6 V per cell
  gyro_noise_rad_s: {distribution: uniform, min: 0.0, max: 0.02}            # added to each scenario's
  latency_s: {distribution: uniform, min: 0.0, max: 0.003}
  correlations:
    mass_factor: {inertia_factor: 0.7}   # a heavier battery also adds inertia
