# S1 (docs/simulation.md#bundled-scenarios): set-point stabilisation under the paper's uncertainty, integral on.
# Hold the base at (0, 0, 1) m; yaw 0 -> 0.3 rad and the end effector home -> (0.25, 0.05, -0.33) m
# (base frame), each along a 3 s quintic from the start.
name: s1-setpoint
duration_s: 20.0
initial: {base_position: [0.0, 0.0, 1.0], yaw: 0.0}
reference:
  base: {start: [0.0, 0.0, 1.0]}
  yaw:
    start: 0.0
    segments:
      - {target: 0.3, t_start: 0.0, t_end: 3.0}
  end_effector:
    start: home
    segments:
      - {target: [0.25, 0.05, -0.33], t_start: 0.0, t_end: 3.0}
