# S1 (DESIGN.md §5): set-point stabilisation under the paper's uncertainty, integral on.
name: s1-setpoint
reference: s1-setpoint
duration_s: 20.0
initial: {base_position: [0.0, 0.0, 1.0], yaw: 0.0}
