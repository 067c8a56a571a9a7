# quadtune gains (SI units; degrees where a key ends in _deg). Written by quadtune.

controller: cascade
airframe: px4_x500
description: >-
  Cascade PID for the PX4 gz x500. Loop rates as on a Pixhawk: position 50 Hz, attitude 250 Hz, rate
  500 Hz (IMU_GYRO_RATEMAX 400 Hz rounded to a divisor of the 1 kHz physics). Position and velocity
  gains are the PX4 defaults (MPC_XY_P 0.95, MPC_Z_P 1.0, MPC_XY_VEL_P/I/D_ACC 1.8/0.4/0.2,
  MPC_Z_VEL_P/I_ACC 4/2), attitude P the PX4 v1.13 defaults (MC_ROLL_P/MC_PITCH_P 6.5, MC_YAW_P 2.8).
  Rate gains are PX4's MC_ROLLRATE_P/I/D 0.15/0.2/0.003 converted from normalised torque to angular
  acceleration with this airframe's torque per unit command, 2 d T_max / J = 2 x 0.246 m x 8.55 N /
  0.0217 kg m^2 = 194 rad/s^2 (docs/firmware.md §1.3): kp 29, ki 39, kd 0.58; yaw rate kp 8, ki 5 (PX4's
  0.2 would be 2.7 here, too sluggish; 8 is MC_YAWRATE_P 0.585, inside PX4's maximum 0.6 at this
  airframe's 13.7 rad/s^2 per unit yaw torque). Thrust and tilt in PX4's form
  (velocity_pid.thrust_form px4: collective projected on the desired tilt), so that 'quadtune export
  --format px4' flies as simulated: every value inside PX4's documented ranges, no --clamp. Checked
  with 'quadtune simulate' on the step and sine scenarios: flies as is (also with the airframe's rotor
  drag).
loop_rates_hz:
  position: 50  # Hz
  attitude: 250  # Hz
  rate: 500  # Hz
position_p:
  x: 0.95  # 1/s
  y: 0.95  # 1/s
  z: 1  # 1/s
velocity_pid:
  x:
    kp: 1.8  # 1/s
    ki: 0.4  # 1/s^2
    kd: 0.2  # 1
  y:
    kp: 1.8  # 1/s
    ki: 0.4  # 1/s^2
    kd: 0.2  # 1
  z:
    kp: 4  # 1/s
    ki: 2  # 1/s^2
    kd: 0  # 1
  derivative_cutoff_rad_s: 50  # rad/s
  integrator_limit_m_s2: 5  # m/s^2
  output_limit_m_s2: 20  # m/s^2
  tilt_limit_deg: 35  # deg
  thrust_form: px4  # thrust and tilt from the acceleration: paper_eq20 | px4 | ardupilot
attitude_p:
  roll: 6.5  # 1/s
  pitch: 6.5  # 1/s
  yaw: 2.8  # 1/s
rate_pid:
  roll:
    kp: 29  # 1/s
    ki: 39  # 1/s^2
    kd: 0.58  # 1
  pitch:
    kp: 29  # 1/s
    ki: 39  # 1/s^2
    kd: 0.58  # 1
  yaw:
    kp: 8  # 1/s
    ki: 5  # 1/s^2
    kd: 0  # 1
  derivative_cutoff_rad_s: 100  # rad/s
  integrator_limit_rad_s2: 10  # rad/s^2
  output_limit_rad_s2: 200  # rad/s^2
