# quadtune gains (SI units; degrees where a key ends in _deg). Written by quadtune.

controller: cascade
airframe: paper_table1
description: >-
  The C++ defaults (cascade: CascadeParams{}), written by app::SaveGains so that the file equals them
  exactly. Loops at 1 kHz as in the paper (docs/ambiguities.md A33). Not tuned: a starting point for quadtune
  tune.
loop_rates_hz:
  position: 1000  # Hz
  attitude: 1000  # Hz
  rate: 1000  # Hz
position_p:
  x: 1  # 1/s
  y: 1  # 1/s
  z: 1  # 1/s
velocity_pid:
  x:
    kp: 2  # 1/s
    ki: 0.5  # 1/s
    kd: 0  # 1/s
  y:
    kp: 2  # 1/s
    ki: 0.5  # 1/s
    kd: 0  # 1/s
  z:
    kp: 3  # 1/s
    ki: 1  # 1/s
    kd: 0  # 1/s
  derivative_cutoff_rad_s: 50  # rad/s
  integrator_limit_m_s2: 5  # m/s^2
  output_limit_m_s2: 20  # m/s^2
  tilt_limit_deg: 35  # deg
attitude_p:
  roll: 6  # 1/s
  pitch: 6  # 1/s
  yaw: 4  # 1/s
rate_pid:
  roll:
    kp: 20  # 1/s
    ki: 2  # 1/s
    kd: 0  # 1/s
  pitch:
    kp: 20  # 1/s
    ki: 2  # 1/s
    kd: 0  # 1/s
  yaw:
    kp: 20  # 1/s
    ki: 2  # 1/s
    kd: 0  # 1/s
  derivative_cutoff_rad_s: 100  # rad/s
  integrator_limit_rad_s2: 10  # rad/s^2
  output_limit_rad_s2: 200  # rad/s^2
