# How often, and where, does the whole-body QP fail on S2 off-nominal? (docs/campaigns.md#the-bundled-robustness-campaign)
# 200 runs per controller profile, the same 200 draws for both (paired). Units SI; vectors world ENU or link frame.
name: robustness
base: s2-tracking
runs: 200
seed: 0
paired: true
grid:
  controller.profile: [tuned, paper]
overrides:
  # The three off-nominal entries, at nominal values that the parameters below replace in every run.
  - >-
    disturbances=[
    {type: wind, t_start: 1.0, mean: [0.0, 0.0, 0.0], turbulence: {intensity: light}},
    {type: payload, mass: 0.1, t_start: 20.0, known_to_controller: false},
    {type: rotor_fault, rotor: 1, efficiency: 1.0, t_start: 20.0, known_to_controller: false}]
parameters:
  # Model errors: arm link masses and inertias, and every arm link's centre of mass (link frame).
  uncertainty.mass_scale: {uniform: [0.8, 1.2]}
  uncertainty.inertia_scale: {uniform: [0.8, 1.2]}
  uncertainty.com_offsets.link1: {uniform: [-0.01, 0.01], size: 3}
  uncertainty.com_offsets.link2: {uniform: [-0.01, 0.01], size: 3}
  uncertainty.com_offsets.link3: {uniform: [-0.01, 0.01], size: 3}
  uncertainty.com_offsets.link4: {uniform: [-0.01, 0.01], size: 3}
  uncertainty.com_offsets.link5: {uniform: [-0.01, 0.01], size: 3}
  # Mean wind 0-6 m/s from any direction, light Dryden turbulence on top (from t = 1 s).
  disturbances.0.mean: {horizontal: {speed: {uniform: [0.0, 6.0]}}}
  # A payload of up to 150 g grasped (unknown to the controller) at a random time, held to the end.
  disturbances.1.mass: {uniform: [0.0, 0.15]}
  disturbances.1.t_start: {uniform: [2.0, 36.0]}
  # In 30 % of the runs one rotor, at random, loses 0-25 % of its thrust at a random time (unknown).
  disturbances.2.efficiency: {with_probability: {p: 0.3, then: {uniform: [0.75, 1.0]}, otherwise: 1.0}}
  disturbances.2.rotor: {choice: [1, 2, 3, 4]}
  disturbances.2.t_start: {uniform: [2.0, 36.0]}
