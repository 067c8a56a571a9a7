# quadtune gains (SI units; degrees where a key ends in _deg). Written by quadtune.

controller: cascade
airframe: paper_table1
description: >-
  Tuned by quadtune tune: problem cascade_paper_ardupilot (cascade_paper_ardupilot.yaml), GN_DIRECT_L
  (600) + LN_BOBYQA (300) evaluations, seeds 1/1; cost 6.46335 -> 1.72451 (-73.3 %). Made with
  'quadtune tune --problem configs/problems/cascade_paper_ardupilot.yaml --out DIR' (then DIR/gains.yaml
  copied here); the tuned, more aggressive counterpart of cascade_paper_table1_ardupilot.yaml (at
  ArduPilot's bounds, the 1 m steps saturate) for the export round trip on tuned gains
  (tests/app/export_roundtrip_test.cpp), read from here so that the test does not tune (13.7 s, 129 s
  under the sanitizers).
loop_rates_hz:
  position: 1000  # Hz
  attitude: 1000  # Hz
  rate: 1000  # Hz
position_p:
  x: 2  # 1/s
  y: 2  # 1/s
  z: 2.981463933301503  # 1/s
velocity_pid:
  x:
    kp: 6  # 1/s
    ki: 0.02239812533554894  # 1/s^2
    kd: 0  # 1
  y:
    kp: 6  # 1/s
    ki: 0.02239812533554894  # 1/s^2
    kd: 0  # 1
  z:
    kp: 7.664214014775015  # 1/s
    ki: 0.03354695369946219  # 1/s^2
    kd: 0  # 1
  derivative_cutoff_rad_s: 50  # rad/s
  integrator_limit_m_s2: 5  # m/s^2
  output_limit_m_s2: 20  # m/s^2
  tilt_limit_deg: 35  # deg
  thrust_form: ardupilot  # thrust and tilt from the acceleration: paper_eq20 | px4 | ardupilot
attitude_p:
  roll: 12  # 1/s
  pitch: 12  # 1/s
  yaw: 6.127009113489169  # 1/s
rate_pid:
  roll:
    kp: 67.49552282308665  # 1/s
    ki: 36.36469471033251  # 1/s^2
    kd: 0  # 1
  pitch:
    kp: 67.49552282308665  # 1/s
    ki: 36.36469471033251  # 1/s^2
    kd: 0  # 1
  yaw:
    kp: 34.76548127132384  # 1/s
    ki: 2  # 1/s^2
    kd: 0  # 1
  derivative_cutoff_rad_s: 100  # rad/s
  integrator_limit_rad_s2: 10  # rad/s^2
  output_limit_rad_s2: 200  # rad/s^2
