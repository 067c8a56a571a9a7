# The airframe of the paper (Zhang et al. 2024, "Intelligent PID Control Method for Quadrotor UAV with Serial
# Humanoid Intelligence", CSSE 48(6)), Table 1 as resolved in docs/model.md §1.2 and §1.4, with the optional
# motor of docs/model.md §1.2: first-order lag T_m = 0.02 s (RflySim/CopterSim default) and a 4 ms delay.
# This is exactly the airframe of the golden trajectory (docs/golden.md §2), so
#   quadtune simulate --airframe configs/airframes/paper_table1_lag.yaml --commands open_loop_maneuvers.csv
# replays it.
# Frames: body FLU (x nose, y left, z up); world ENU. SI units throughout.
name: paper_table1_lag
description: >-
  Paper Table 1 airframe (docs/model.md §1.2) with motor lag: 2 kg, square X with 0.2 m arms, Bouabdallah
  OS4 rotor constants, first-order motors T_m = 0.02 s with a 4 ms delay, rotor speeds 0..800 rad/s. The
  airframe of the golden trajectory (docs/golden.md §2).
mass_kg: 2.00                # Table 1 "m = 2.00" (unit missing in the table)
gravity_m_s2: 9.80           # Table 1 "g = 9.80"
inertia_kg_m2:               # Table 1 J = diag(Jx, Jy, Jz)
  x: 0.0108634
  y: 0.0108634
  z: 0.0124605
thrust_coefficient_N_per_rad2_s2: 3.13e-5   # Table 1 "α = 3.13×10⁵": exponent sign typo; = OS4 thrust factor b (docs/model.md §1.2)
torque_coefficient_Nm_per_rad2_s2: 7.5e-7   # Table 1 "β": = OS4 drag factor d (docs/model.md §1.2)
rotor_inertia_kg_m2: 6.0e-5                 # Table 1 "1.00 kg·m²" is impossible; OS4 rotor inertia J_r (docs/model.md §1.2)
# Square X, arm l = 0.2 m (400 mm wheelbase, paper Table 3): L = l·sin(π/4) = 0.1414213562373095 m
# (paper Eq. 8). Positions and spins exactly as docs/model.md §1.4, the only layout for which the
# paper's mixer rows (Eqs. 8-9, yaw row c_Q(+1,+1,-1,-1)) hold in FLU.
rotors:
  - name: M1 rear-right
    position_m: [-0.1414213562373095, -0.1414213562373095, 0]
    spin: cw
  - name: M2 front-left
    position_m: [0.1414213562373095, 0.1414213562373095, 0]
    spin: cw
  - name: M3 rear-left
    position_m: [-0.1414213562373095, 0.1414213562373095, 0]
    spin: ccw
  - name: M4 front-right
    position_m: [0.1414213562373095, -0.1414213562373095, 0]
    spin: ccw
motor:
  time_constant_s: 0.02    # docs/model.md §1.2 option T_m = 0.02 s (RflySim/CopterSim default); docs/golden.md §2
  delay_s: 0.004           # docs/model.md §1.2 option τ in 0..0.01 s; docs/golden.md §2 uses 4 ms (4 samples)
  speed_min_rad_s: 0       # docs/model.md §1.2 [SPEC]
  speed_max_rad_s: 800     # docs/model.md §1.2 [SPEC]: T/W ≈ 4.1, saturation rarely binds
sources:
  golden: docs/golden.md §2 (the same airframe and motor; the data is in ../shared/data/golden beside the checkout)
  document: docs/model.md §1.2 (Table 1 resolved) and §1.4 (rotor layout)
  paper: Zhang, Bai, Liang, Qin, Zhao (2024), CSSE 48(6):1557-1579, doi:10.32604/csse.2024.054237, Table 1
