# Holybro X500-class quadrotor (500 mm wheelbase, 2 kg) as PX4 simulates it in Gazebo (gz-sim): the
# closest public, documented airframe to the paper's 400 mm / 2 kg flight hardware.
# Sources: PX4/PX4-gazebo-models models/x500_base/model.sdf (mass, inertia, rotor poses, rotor inertia)
# and models/x500/model.sdf (motor plugin: motorConstant, momentConstant, time constants, maxRotVelocity),
# the same files as PX4-Autopilot Tools/simulation/gz/models/x500; PX4 airframe 4001_gz_x500
# (SIM_GZ_EC_MIN/MAX = 150/1000 rad/s); docs/environment.md §5.2-§5.3.
# Frames: body FLU (x nose, y left, z up), as Gazebo's link poses; SI units.
name: px4_x500
description: >-
  PX4 gz-sim x500 (Holybro X500 class): 2 kg, rotors on the diagonals at 0.246 m, first-order motors with
  12.5 ms rise / 25 ms fall time constants, an estimated 4 ms ESC delay, idle 150 rad/s, max 1000 rad/s
  (T/W about 1.7), linear rotor drag 0.12 1/s.
mass_kg: 2.0                  # x500_base/model.sdf base_link <mass> (the four 16 g rotor links are not added: +3 %, estimate)
gravity_m_s2: 9.80665         # standard gravity (gz-sim's default world uses 9.8)
inertia_kg_m2:                # x500_base/model.sdf base_link <inertia> (products of inertia 0)
  x: 0.02166666666666667      # ixx
  y: 0.02166666666666667      # iyy
  z: 0.04000000000000001      # izz
thrust_coefficient_N_per_rad2_s2: 8.54858e-06   # x500/model.sdf <motorConstant> (f = k ω²)
torque_coefficient_Nm_per_rad2_s2: 1.3677728e-07  # <momentConstant> 0.016 m × motorConstant (gz: τ = momentConstant · f)
rotor_inertia_kg_m2: 2.649858234714004e-05      # x500_base/model.sdf rotor_N link <izz> (propeller; motor bell not included)
# PX4 numbering (rotor_0..rotor_3 of the SDF = PX4 motors 1..4, quad X), positions from the rotor link poses.
rotors:
  - name: M1 front-right (rotor_0)
    position_m: [0.174, -0.174, 0.06]
    spin: ccw                 # <turningDirection>ccw</turningDirection>
  - name: M2 rear-left (rotor_1)
    position_m: [-0.174, 0.174, 0.06]
    spin: ccw
  - name: M3 front-left (rotor_2)
    position_m: [0.174, 0.174, 0.06]
    spin: cw
  - name: M4 rear-right (rotor_3)
    position_m: [-0.174, -0.174, 0.06]
    spin: cw
motor:
  time_constant_s: 0.0125       # <timeConstantUp>
  time_constant_fall_s: 0.025   # <timeConstantDown>
  delay_s: 0.004                # ESTIMATE: not in the gz model; 400 Hz actuator output + ESC processing ≈ 2.5 + 1.5 ms. Identify it (quadtune identify) for a real vehicle.
  speed_min_rad_s: 150          # airframe 4001_gz_x500: SIM_GZ_EC_MIN1..4 = 150 (armed idle)
  speed_max_rad_s: 1000         # <maxRotVelocity>1000.0; SIM_GZ_EC_MAX1..4 = 1000
# Linear rotor drag (docs/environment.md §5.2-§5.3): gz MulticopterMotorModel F_i = −|ω_i|·k_d·v_⊥ with
# <rotorDragCoefficient> k_d = 8.06428e-05 N/((rad/s)(m/s)); lumped d = 4·k_d·ω_hover/m at ω_hover = 757.35 rad/s.
aero:
  linear_drag_xy_1_s: 0.1222    # 4 × 8.06428e-05 × 757.35 / 2.0 = 0.12215 (gz rotor drag acts in the rotor plane only)
  linear_drag_z_1_s: 0          # gz rotor drag has no component along the rotor axis
  quadratic_drag_N_per_m2_s2: 0 # the gz model has no body drag
  centre_offset_m: 0
sources:
  drag: PX4/PX4-gazebo-models models/x500/model.sdf <rotorDragCoefficient>, lumped as in docs/environment.md §5.3
  body: PX4/PX4-gazebo-models models/x500_base/model.sdf (mass, inertia, rotor link poses and inertia)
  motors: PX4/PX4-gazebo-models models/x500/model.sdf (MulticopterMotorModel plugin parameters)
  limits: PX4-Autopilot ROMFS init.d-posix/airframes/4001_gz_x500 (SIM_GZ_EC_MIN/MAX)
  estimates: delay_s (4 ms) is an estimate; the mass leaves out the rotor links
