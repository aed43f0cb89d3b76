# S2 (DESIGN.md §5): multi-set-point tracking under the paper's uncertainty, integral on.
name: s2-tracking
reference: s2-tracking
duration_s: 40.0
initial: {base_position: [0.0, 0.0, 1.0], yaw: 0.0}
