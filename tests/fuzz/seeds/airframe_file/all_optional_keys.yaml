name: fuzz_quad
description: every optional key once
mass_kg: 1.2
gravity_m_s2: 9.81
inertia_kg_m2: {x: 0.01, y: 0.011, z: 0.02}
inertia_ci95_kg_m2: {x: [0.009, 0.011], y: [0.01, 0.012], z: [0.019, 0.021]}
thrust_coefficient_N_per_rad2_s2: 1.0e-5
thrust_coefficient_ci95_N_per_rad2_s2: [0.9e-5, 1.1e-5]
torque_coefficient_Nm_per_rad2_s2: 1.5e-7
torque_coefficient_ci95_Nm_per_rad2_s2: [1.4e-7, 1.6e-7]
rotor_inertia_kg_m2: 1.0e-5
rotors:
  - {name: front_right, position_m: [0.12, -0.12, 0], spin: ccw}
  - {name: rear_left, position_m: [-0.12, 0.12, 0], spin: ccw}
  - {name: front_left, position_m: [0.12, 0.12, 0], spin: cw}
  - {name: rear_right, position_m: [-0.12, -0.12, 0], spin: cw}
motor:
  time_constant_s: 0.03
  time_constant_fall_s: 0.04
  delay_s: 0.005
  speed_min_rad_s: 100
  speed_max_rad_s: 2000
  throttle_slope_rad_s: 1900
  throttle_offset_rad_s: 100
  time_constant_ci95_s: [0.025, 0.035]
  delay_ci95_s: [0.004, 0.006]
aero: {linear_drag_xy_1_s: 0.1, linear_drag_z_1_s: 0.2, quadratic_drag_N_per_m2_s2: 0.01, centre_offset_m: 0.01}
sources: {mass_kg: scale}
