# Bitcraze Crazyflie 2.x nano quadrotor (27 g, 92 mm motor-to-motor diagonal).
# Sources: J. Förster, "System Identification of the Crazyflie 2.0 Nano Quadrocopter", ETH Zürich
# semester thesis, 2015 (mass, inertia, torque/thrust ratio; as used by the Bitcraze firmware's
# physical constants); RotorPy rotorpy/vehicles/crazyflie_params.py (thrust coefficient, speed limits,
# motor time constant, citing Förster 2015 and Eschmann et al. 2024); gym-pybullet-drones cf2x.urdf
# (27 g, cross-check); Bitcraze crazyflie-firmware power_distribution_quadrotor.c (motor layout and spin).
# docs/environment.md §5.2-§5.3. Frames: body FLU (x nose, y left, z up), as the Crazyflie's own; SI units.
name: crazyflie2
description: >-
  Crazyflie 2.x: 27 g, brushed 7x16 mm motors with 45 mm props on 46 mm arms, slow first-order motors
  (72 ms), rotor speeds 0..2500 rad/s (T/W about 2.2), linear rotor drag 0.26 / 0.19 1/s. Inertia from
  Förster's identification.
mass_kg: 0.027                # Förster 2015 (27 g with battery); cf2x.urdf <mass value="0.027"> (RotorPy uses 0.03 with a marker deck)
gravity_m_s2: 9.81            # crazyflie-firmware GRAVITY (9.81)
inertia_kg_m2:                # Förster 2015 identified inertia matrix, its diagonal (products of inertia ≤ 1.8e-6 dropped)
  x: 1.657171e-05
  y: 1.6655602e-05
  z: 2.9261652e-05             # (RotorPy's 1.43e-5/1.43e-5/2.89e-5 violates Jx + Jy ≥ Jz and is not used)
thrust_coefficient_N_per_rad2_s2: 2.3e-08       # RotorPy crazyflie_params k_eta (14.5 g thrust at 2500 rad/s, Bitcraze thrust tests)
torque_coefficient_Nm_per_rad2_s2: 1.37184696e-10  # Förster 2015 torque/thrust ratio 0.005964552 m (firmware thrustToTorque) × c_T; RotorPy's k_m 7.8e-10 is 5.7x larger (ESTIMATE either way)
rotor_inertia_kg_m2: 5e-08    # ESTIMATE: 45 mm prop (~0.25 g, m·d²/12 ≈ 4e-8) + coreless motor rotor (~7e-9)
# Crazyflie numbering; arm 0.046 m (firmware armLength, 92 mm diagonal) → L = 0.046·sin 45° = 0.03252691193458118 m.
# power_distribution_quadrotor.c: m1 = T − roll − pitch − yaw, m2 = T − roll + pitch + yaw,
# m3 = T + roll + pitch − yaw, m4 = T + roll − pitch + yaw  →  M1 front-right, M2 rear-right, M3 rear-left,
# M4 front-left; M1 and M3 spin CCW, M2 and M4 CW (seen from above).
rotors:
  - name: M1 front-right
    position_m: [0.03252691193458118, -0.03252691193458118, 0]
    spin: ccw
  - name: M2 rear-right
    position_m: [-0.03252691193458118, -0.03252691193458118, 0]
    spin: cw
  - name: M3 rear-left
    position_m: [-0.03252691193458118, 0.03252691193458118, 0]
    spin: ccw
  - name: M4 front-left
    position_m: [0.03252691193458118, 0.03252691193458118, 0]
    spin: cw
motor:
  time_constant_s: 0.072        # RotorPy crazyflie_params tau_m (Eschmann et al. 2024, docs/environment.md §5.3)
  delay_s: 0.002                # ESTIMATE: 1 kHz stabilizer loop + gyro filtering; not identified
  speed_min_rad_s: 0            # RotorPy rotor_speed_min (brushed motors can stop)
  speed_max_rad_s: 2500         # RotorPy rotor_speed_max
# Linear rotor drag (docs/environment.md §5.3): RotorPy H = −ω_i·diag(k_d, k_d, k_z)·v with k_d = 10.2506e-07 and
# k_z = 7.553e-07 N/((rad/s)(m/s)) (Förster 2015); lumped d = 4·k·ω_hover/m at ω_hover = 1696.77 rad/s.
aero:
  linear_drag_xy_1_s: 0.2577    # 4 × 1.02506e-6 × 1696.77 / 0.027 (docs/environment.md §5.3 lists 0.24 at RotorPy's 30 g)
  linear_drag_z_1_s: 0.1899     # 4 × 7.553e-7 × 1696.77 / 0.027
  quadratic_drag_N_per_m2_s2: 0 # RotorPy crazyflie_params c_Dx = c_Dy = c_Dz = 0
  centre_offset_m: 0
sources:
  drag: RotorPy crazyflie_params k_d, k_z (Förster 2015), lumped as in docs/environment.md §5.3
  identification: Förster 2015, ETH Zürich semester thesis "System Identification of the Crazyflie 2.0 Nano Quadrocopter"
  rotorpy: spencerfolk/rotorpy rotorpy/vehicles/crazyflie_params.py (k_eta, tau_m, rotor speed limits)
  layout: bitcraze/crazyflie-firmware src/modules/src/power_distribution_quadrotor.c (motor order, spin, arm length)
  estimates: rotor_inertia_kg_m2, delay_s and (within a factor of ~6) torque_coefficient are estimates
