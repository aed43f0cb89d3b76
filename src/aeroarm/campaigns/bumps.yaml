# Does a bump on the arm crash the vehicle? (docs/campaigns.md#the-bundled-bumps-campaign)
# One push at the end effector per run (2-4 N for 0.3 s, from a direction uniform on the sphere, at a random time
# of S2's first 18 s: hovering, moving and yawing, or reaching with the arm), on top of +-30 % arm model errors,
# rotor lag and wind, with the joint-torque observer on (docs/controller.md#joint-torque-observer; without it see the
# README). 40 draws, the same for the two whole-body controllers and both profiles (paired): 160 runs, 22 s each.
# Units SI; vectors world ENU or link frame.
name: bumps
base: s2-tracking
runs: 40
seed: 0
paired: true
grid:
  controller.type: [wbc-qp, wbc-hqp]
  controller.profile: [tuned, paper]
overrides:
  - duration_s=22
  # The momentum observer of the external joint torques, 100 1/s (a 10 ms time constant at the 200 Hz loop).
  - controller.joint_observer_gain=100
  # 0.06 rad (3.4 deg) from the joint stops instead of 1.5 deg: a push that ends or starts leaves the light wrist
  # (3e-5 kg m^2) one observer time constant of wrong torque, which carried it up to 41 mrad past a 1.5 deg margin.
  - controller.joint_limits.margin_rad=0.06
  # The off-nominal entries, at nominal values that the parameters below replace in every run.
  - >-
    disturbances=[
    {type: push, target: end_effector, force: [0.0, 0.0, 0.0], t_start: 6.0, duration_s: 0.3},
    {type: wind, t_start: 1.0, mean: [0.0, 0.0, 0.0], turbulence: {intensity: light}}]
parameters:
  # The bump: 2-4 N at the end-effector point, from any direction, starting at any time of 2-18 s.
  disturbances.0.force: {direction: {norm: {uniform: [2.0, 4.0]}}}
  disturbances.0.t_start: {uniform: [2.0, 18.0]}
  # Model errors: arm link masses and inertias +-30 %, every arm link's centre of mass (link frame).
  uncertainty.mass_scale: {uniform: [0.7, 1.3]}
  uncertainty.inertia_scale: {uniform: [0.7, 1.3]}
  uncertainty.com_offsets.link1: {uniform: [-0.01, 0.01], size: 3}
  uncertainty.com_offsets.link2: {uniform: [-0.01, 0.01], size: 3}
  uncertainty.com_offsets.link3: {uniform: [-0.01, 0.01], size: 3}
  uncertainty.com_offsets.link4: {uniform: [-0.01, 0.01], size: 3}
  uncertainty.com_offsets.link5: {uniform: [-0.01, 0.01], size: 3}
  # Rotor lag: a first-order motor time constant of 5-35 ms (the controller does not model it).
  actuators.motor_time_constant: {uniform: [0.005, 0.035]}
  # Mean wind 0-8 m/s from any direction, light Dryden turbulence on top (from t = 1 s).
  disturbances.1.mean: {horizontal: {speed: {uniform: [0.0, 8.0]}}}
