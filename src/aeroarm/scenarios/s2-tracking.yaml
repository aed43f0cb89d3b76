# S2 (docs/simulation.md#bundled-scenarios): multi-set-point tracking under the paper's uncertainty, integral on.
# Positions in m (base: world frame; end effector: base frame), yaw in rad, times in s.
name: s2-tracking
duration_s: 40.0
initial: {base_position: [0.0, 0.0, 1.0], yaw: 0.0}
reference:
  base:
    start: [0.0, 0.0, 1.0]
    segments:
      - {target: [1.0, 0.0, 1.5], t_start: 5.0, t_end: 9.0}
      - {target: [1.0, 1.0, 1.5], t_start: 15.0, t_end: 19.0}
      - {target: [0.0, 1.0, 1.0], t_start: 25.0, t_end: 29.0}
      - {target: [0.0, 0.0, 1.0], t_start: 33.0, t_end: 37.0}
  yaw:
    start: 0.0
    segments:
      - {target: 0.7853981633974483, t_start: 5.0, t_end: 9.0}   # pi/4
      - {target: 1.5707963267948966, t_start: 15.0, t_end: 19.0}  # pi/2
      - {target: 0.0, t_start: 25.0, t_end: 29.0}
  end_effector:
    start: home
    segments:
      - {target: [0.30, -0.08, -0.25], t_start: 10.0, t_end: 13.0}
      - {target: [0.22, 0.0, -0.36], t_start: 20.0, t_end: 23.0}
      - {target: [0.26, 0.08, -0.30], t_start: 30.0, t_end: 33.0}
      - {target: home, t_start: 34.0, t_end: 37.0}
