# S4 (docs/simulation.md#bundled-scenarios): a short, aggressive move on weaker rotors, where the limits bind.
# Rotors de-rated to [0.5, 9.0] N (thrust-to-weight 1.8 instead of 3, as with a heavier payload; 0.5 N idle:
# a rotor in flight does not stop). Hover needs 4.93 N per rotor, inside the range less the 10 % margin.
# In 1.1 s the base climbs 1 m and moves 1 m forward (peak reference acceleration 4.8 m/s^2 per axis: a
# total thrust of 31 N of the 32.6 N the margin allows) while it yaws 1.2 rad in 1 s (the yaw torque the
# rotors can add at hover is about 0.26 N m) and the arm reaches out to a posture 20 mrad from the elbow's
# lower limit (less its margin); then a slow return. Positions in m (base: world; end effector: base frame),
# yaw in rad, times in s. With wbc-qp, rotor rows are active on about 9 % of the control steps and the joint
# position rows on about 2 %.
name: s4-limits
duration_s: 8.0
actuators: {thrust_range: [0.5, 9.0]}
initial: {base_position: [0.0, 0.0, 1.0], yaw: 0.0}
reference:
  base:
    start: [0.0, 0.0, 1.0]
    segments:
      - {target: [1.0, 0.0, 2.0], t_start: 1.0, t_end: 2.1}
      - {target: [0.0, 0.0, 1.0], t_start: 3.5, t_end: 6.5}
  yaw:
    start: 0.0
    segments:
      - {target: 1.2, t_start: 1.0, t_end: 2.0}
      - {target: 0.0, t_start: 4.0, t_end: 5.5}
  end_effector:
    start: home
    segments:
      - {target: [0.353, 0.0, -0.132], t_start: 1.0, t_end: 2.0}
      - {target: home, t_start: 6.5, t_end: 7.5}
