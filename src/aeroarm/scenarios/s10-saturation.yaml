# S10 (docs/simulation.md#bundled-scenarios): a fast yaw reversal during a climb while the arm reaches out, on
# the de-rated rotors of s4 ([0.5, 9.0] N, thrust-to-weight 1.8): the rotors cannot give all three at once, so
# each controller shows what it gives up. The climb (0.8 m in 1.2 s, peak reference acceleration 3.2 m/s^2)
# asks about 6.5 N per rotor; the yaw reversal (+0.8 then -0.8 rad, each in 0.8 s: peak reference yaw
# acceleration 14 rad/s^2) asks a yaw torque of about 0.65 N m, 2.5 times the 0.26 N m the rotors' differential
# thrust can add at hover and about five times what the climb leaves; the arm reaches to [0.32, 0.08, -0.2] m
# (base frame) during the reversal and comes home after it. Then a slow descent and yaw back to 0. Positions in
# m (base: world; end effector: base frame), yaw in rad, times in s.
name: s10-saturation
duration_s: 8.0
actuators: {thrust_range: [0.5, 9.0]}
initial: {base_position: [0.0, 0.0, 1.0], yaw: 0.0}
reference:
  base:
    start: [0.0, 0.0, 1.0]
    segments:
      - {target: [0.0, 0.0, 1.8], t_start: 1.0, t_end: 2.2}
      - {target: [0.0, 0.0, 1.0], t_start: 4.0, t_end: 6.5}
  yaw:
    start: 0.0
    segments:
      - {target: 0.8, t_start: 1.0, t_end: 1.8}
      - {target: -0.8, t_start: 1.8, t_end: 2.6}
      - {target: 0.0, t_start: 4.0, t_end: 6.0}
  end_effector:
    start: home
    segments:
      - {target: [0.32, 0.08, -0.2], t_start: 1.0, t_end: 2.0}
      - {target: home, t_start: 3.0, t_end: 4.0}
