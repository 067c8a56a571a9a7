# quadtune gains (SI units; degrees where a key ends in _deg). Written by quadtune.

controller: dclipid
airframe: paper_table1
description: >-
  The C++ defaults (dclipid: DclipidParams{}), written by app::SaveGains so that the file equals them
  exactly. Loops at 1 kHz as in the paper (docs/ambiguities.md A33). Not tuned: a starting point for quadtune
  tune.
loop_rates_hz:
  position: 1000  # Hz
  attitude: 1000  # Hz
  rate: 1000  # Hz
position_tanh:
  x:
    gain_1_s: 5  # 1/s
    limit_m_s: 1.3  # m/s
  y:
    gain_1_s: 5  # 1/s
    limit_m_s: 1.3  # m/s
  z:
    gain_1_s: 5  # 1/s
    limit_m_s: 1  # m/s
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
attitude_tanh:
  roll:
    gain_1_s: 10  # 1/s
    limit_rad_s: 4  # rad/s
  pitch:
    gain_1_s: 10  # 1/s
    limit_rad_s: 4  # rad/s
  yaw:
    gain_1_s: 6  # 1/s
    limit_rad_s: 3  # rad/s
hsic:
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
  k1: 2
  k2: 0.5
  error_small_rad_s: 0.5  # rad/s
  error_large_rad_s: 5  # rad/s
  output_limit_rad_s2: 200  # rad/s^2
  preset: canonical  # HSIC rule table: canonical | paper_literal
