name: s5-wind
robot: default
reference:
  base:
    start:
    - 0.0
    - 0.0
    - 1.0
    segments:
    - t_start: 5.0
      t_end: 9.0
      target:
      - 1.0
      - 0.0
      - 1.5
    - t_start: 15.0
      t_end: 19.0
      target:
      - 1.0
      - 1.0
      - 1.5
    - t_start: 25.0
      t_end: 29.0
      target:
      - 0.0
      - 1.0
      - 1.0
    - t_start: 33.0
      t_end: 37.0
      target:
      - 0.0
      - 0.0
      - 1.0
  yaw:
    start: 0.0
    segments:
    - t_start: 5.0
      t_end: 9.0
      target: 0.7853981633974483
    - t_start: 15.0
      t_end: 19.0
      target: 1.5707963267948966
    - t_start: 25.0
      t_end: 29.0
      target: 0.0
  end_effector:
    start: home
    segments:
    - t_start: 10.0
      t_end: 13.0
      target:
      - 0.3
      - -0.08
      - -0.25
    - t_start: 20.0
      t_end: 23.0
      target:
      - 0.22
      - 0.0
      - -0.36
    - t_start: 30.0
      t_end: 33.0
      target:
      - 0.26
      - 0.08
      - -0.3
    - t_start: 34.0
      t_end: 37.0
      target: home
duration_s: 14.0
seed: 0
integrator: rk4
initial:
  base_position:
  - 0.0
  - 0.0
  - 1.0
  yaw: 0.0
  joints: null
uncertainty:
  enabled: true
  links: null
  mass_scale: 0.9
  inertia_scale: 0.9
  drop_products_of_inertia: true
  com_offsets: {}
actuators:
  thrust_range: null
  motor_time_constant: null
rates:
  physics_hz: 1000.0
  control_hz: 200.0
controller:
  type: wbc-qp
  profile: paper
  integral: true
  solver: daqp
  gains:
    kp_base:
    - 4.0
    - 4.0
    - 9.0
    kv_base:
    - 4.0
    - 4.0
    - 6.0
    kp_yaw:
    - 9.0
    - 9.0
    - 9.0
    kv_yaw:
    - 6.0
    - 6.0
    - 6.0
    kp_ee:
    - 49.0
    - 49.0
    - 49.0
    kv_ee:
    - 14.0
    - 14.0
    - 14.0
    lambda_p:
    - 100.0
    - 100.0
    - 100.0
    lambda_v:
    - 10.0
    - 10.0
    - 20.0
  weights:
    base:
    - 100.0
    - 100.0
    - 100.0
    yaw:
    - 50.0
    - 50.0
    - 50.0
    ee:
    - 500.0
    - 500.0
    - 500.0
    thrust_direction:
    - 500.0
    - 500.0
    - 500.0
  regularisation:
    weight_base_position: 100.0
    weight_base_attitude: 50.0
    weight_joints: 0.01
    damping_base_position: 1.0
    damping_base_attitude: 10.0
    damping_joints: 100.0
    weight_rotor_redundancy: 0.01
  integral_action:
    mass_gain: 10.0
    identity_gain: 0.001
    saturation: 0.3
  joint_limits:
    margin_rad: 0.0262
    braking_acceleration: 40.0
    barrier_gain: null
  posture:
    enabled: false
    weight: 0.1
    kp: 4.0
    kv: 4.0
  integral_tilt: false
  thrust_direction_min_norm: 0.5
sensing:
  enabled: false
  controller_input: estimate
  imu:
    rate_hz: 200.0
    accelerometer:
      measurement_range: 156.9064
      resolution: 0.004787
      constant_bias:
      - 0.0
      - 0.0
      - 0.0
      axes_misalignment:
      - - 100.0
        - 0.0
        - 0.0
      - - 0.0
        - 100.0
        - 0.0
      - - 0.0
        - 0.0
        - 100.0
      noise_density: 0.000686
      bias_instability: 0.001
      bias_instability_numerator:
      - 1.0
      bias_instability_denominator:
      - 1.0
      - -0.5
      random_walk: 0.0
      noise_type: double-sided
    gyroscope:
      measurement_range: 34.9066
      resolution: 0.001065
      constant_bias:
      - 0.0
      - 0.0
      - 0.0
      axes_misalignment:
      - - 100.0
        - 0.0
        - 0.0
      - - 0.0
        - 100.0
        - 0.0
      - - 0.0
        - 0.0
        - 100.0
      noise_density: 4.89e-05
      bias_instability: 0.0002
      bias_instability_numerator:
      - 1.0
      bias_instability_denominator:
      - 1.0
      - -0.5
      random_walk: 0.0
      noise_type: double-sided
    mount_position:
    - 0.0
    - 0.0
    - 0.0
  gnss:
    rate_hz: 10.0
    horizontal_position_accuracy: 0.02
    vertical_position_accuracy: 0.02
    velocity_accuracy: 0.05
    decay_factor: 0.999
    model: matlab
  encoder:
    bits: 12
  joint_velocity_filter:
    time_constant_s: 0.02
  estimator:
    k_R: 1.0
    k_v: 0.3
    k_pv: 1.0
    k_p: 1.0
    k_b: 0.02
    k_ba: 0.0
    reference: gnss
    reorthonormalize_every: 200
    imu_gate_sigma: 6.0
    accel_noise_std: 0.00709
    gyro_noise_std: 0.000622
    max_jerk: 200.0
    max_angular_acceleration: 50.0
    gnss_gate: 16.0
    gnss_gate_acceleration: 0.1
health:
  lost_base_error_m: 0.5
  lost_ee_error_m: 0.15
  lost_yaw_error_rad: 1.0
  lost_after_s: 1.0
  warn_base_error_m: 0.15
  warn_ee_error_m: 0.05
  warn_yaw_error_rad: 0.75
  warn_saturation_fraction: 0.05
  recovery_base_error_m: 0.05
  recovery_ee_error_m: 0.01
  hover_margin: 0.1
disturbances:
- t_start: 1.0
  t_end: null
  type: wind
  mean:
  - 5.0
  - 0.0
  - 0.0
  gusts:
  - t_start: 12.0
    duration_s: 2.0
    amplitude:
    - 0.0
    - 3.0
    - 0.0
  turbulence:
    intensity: moderate
    sigma: null
    altitude_m: null
    airspeed_m_s: null
  on_links: false
