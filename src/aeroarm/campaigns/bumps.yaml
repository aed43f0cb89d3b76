# Does a bump on the arm crash the vehicle? (docs/campaigns.md#the-bundled-bumps-campaign)
# Three pushes at the end effector (2-4 N for 0.3 s, each in a direction uniform on the sphere) during the first
# 20 s of S2: while the base moves and yaws (6 s), while the arm reaches (11.5 s) and during the second move
# (17 s), on top of model errors, rotor lag, wind, an unknown
# payload and, in 30 % of the runs, an unknown partial rotor fault. 30 draws, the same for the two whole-body
# controllers and both profiles (paired): 120 runs. Units SI; vectors world ENU or link frame.
name: bumps
base: s2-tracking
runs: 30
seed: 0
paired: true
grid:
  controller.type: [wbc-qp, wbc-hqp]
  controller.profile: [tuned, paper]
overrides:
  - duration_s=20
  # The off-nominal entries, at nominal values that the parameters below replace in every run.
  - >-
    disturbances=[
    {type: push, target: end_effector, force: [0.0, 0.0, 0.0], t_start: 6.0, t_end: 6.3},
    {type: push, target: end_effector, force: [0.0, 0.0, 0.0], t_start: 11.5, t_end: 11.8},
    {type: push, target: end_effector, force: [0.0, 0.0, 0.0], t_start: 17.0, t_end: 17.3},
    {type: wind, t_start: 1.0, mean: [0.0, 0.0, 0.0], turbulence: {intensity: light}},
    {type: payload, mass: 0.1, t_start: 10.0, known_to_controller: false},
    {type: rotor_fault, rotor: 1, efficiency: 1.0, t_start: 10.0, known_to_controller: false}]
parameters:
  # The bumps: 2-4 N at the end-effector point, each from any direction.
  disturbances.0.force: {direction: {norm: {uniform: [2.0, 4.0]}}}
  disturbances.1.force: {direction: {norm: {uniform: [2.0, 4.0]}}}
  disturbances.2.force: {direction: {norm: {uniform: [2.0, 4.0]}}}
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
  disturbances.3.mean: {horizontal: {speed: {uniform: [0.0, 8.0]}}}
  # A payload of up to 150 g grasped (unknown to the controller) at a random time, held to the end.
  disturbances.4.mass: {uniform: [0.0, 0.15]}
  disturbances.4.t_start: {uniform: [2.0, 18.0]}
  # In 30 % of the runs one rotor, at random, loses 0-25 % of its thrust at a random time (unknown).
  disturbances.5.efficiency: {with_probability: {p: 0.3, then: {uniform: [0.75, 1.0]}, otherwise: 1.0}}
  disturbances.5.rotor: {choice: [1, 2, 3, 4]}
  disturbances.5.t_start: {uniform: [2.0, 18.0]}
