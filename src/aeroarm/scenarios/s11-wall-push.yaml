# S11 (docs/contact.md#s11-wall-push): push a vertical wall with the tool. Hover at (0, 0, 1) m with the arm at home,
# the tool 3 cm from a wall in front (normal -x); at t = 3 s approach it at 5 cm/s until the wrist F/T sensor reads
# 0.5 N, ramp to 3 N over 2 s, hold 10 s, release and retreat 5 cm. The push needs a tilt of atan(3 / (m g)) = 8.7 deg.
# Paper uncertainty, integral on. Units SI, world ENU.
name: s11-wall-push
duration_s: 20.0
initial: {base_position: [0.0, 0.0, 1.0], yaw: 0.0}
reference:
  base: {start: [0.0, 0.0, 1.0]}
  yaw: {start: 0.0}
  end_effector: {start: home}
surfaces:
  - {type: plane, position: [0.3363, 0.0, 1.0], rpy: [0.0, -1.5707963267948966, 0.0], size: [1.0, 1.0, 0.05]}
contact:
  surface: 0
  start_s: 3.0
  approach_speed: 0.05
  force: 3.0
  ramp_s: 2.0
  hold_s: 10.0
  retreat_m: 0.05
