# quadtune gains (SI units; degrees where a key ends in _deg). Written by quadtune.

controller: pid
airframe: paper_table1
description: >-
  The C++ defaults (pid: PidControllerParams{}), written by app::SaveGains so that the file equals
  them exactly. Loops at 1 kHz as in the paper (docs/ambiguities.md A33). Not tuned: a starting point for
  quadtune tune.
loop_rates_hz:
  position: 1000  # Hz
  attitude: 1000  # Hz
  rate: 1000  # Hz
position_pid:
  x:
    kp: 3  # 1/s^2
    ki: 1  # 1/s^2
    kd: 3.5  # 1/s^2
  y:
    kp: 3  # 1/s^2
    ki: 1  # 1/s^2
    kd: 3.5  # 1/s^2
  z:
    kp: 3  # 1/s^2
    ki: 1  # 1/s^2
    kd: 3.5  # 1/s^2
  derivative_cutoff_rad_s: 50  # rad/s
  integrator_limit_m_s2: 2  # m/s^2
  output_limit_m_s2: 20  # m/s^2
  tilt_limit_deg: 35  # deg
attitude_pid:
  roll:
    kp: 100  # 1/s^2
    ki: 0  # 1/s^2
    kd: 20  # 1/s^2
  pitch:
    kp: 100  # 1/s^2
    ki: 0  # 1/s^2
    kd: 20  # 1/s^2
  yaw:
    kp: 50  # 1/s^2
    ki: 0  # 1/s^2
    kd: 14  # 1/s^2
  derivative_cutoff_rad_s: 200  # rad/s
  integrator_limit_rad_s2: 10  # rad/s^2
  output_limit_rad_s2: 200  # rad/s^2
