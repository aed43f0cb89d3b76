# aeroarm default airframe (docs/robot.md#default-robot). Frames FLU, SI units.
urdf: robot.urdf
base_link: base_link
end_effector: end_effector
# PX4 quad-X numbering (docs/robot.md#quad-x-numbering):
# 1 front-right CCW, 2 rear-left CCW, 3 front-left CW, 4 rear-right CW.
rotors:
  - {position: [0.159, -0.159, 0.0], spin: ccw}
  - {position: [-0.159, 0.159, 0.0], spin: ccw}
  - {position: [0.159, 0.159, 0.0], spin: cw}
  - {position: [-0.159, -0.159, 0.0], spin: cw}
thrust_range: [0.0, 15.0]          # per rotor [N]
yaw_moment_coefficient: 0.016      # c = k_m / k_f [m]
motor_time_constant: null          # first-order rotor lag [s]; null = ideal rotors (0.03 typical)
joint_damping: 5.0e-4              # plant-only viscous damping [N m s/rad], scalar or {joint: value}
home_posture: [0.0, -0.6, -0.5, 0.0, -0.3]   # [rad], one per actuated joint
# Quadratic drag F = 1/2 rho |v_r| R diag(CdA) R^T v_r, v_r = air minus body velocity (docs/robot.md#drag);
# it acts only when a scenario's wind blows. Omitted fields take these defaults.
drag:
  air_density: 1.225                         # [kg/m^3], ISA sea level
  base_area_coefficients: [0.04, 0.04, 0.08] # CdA along base x, y, z [m^2] (~0.45 m quad-X, 10" props)
  link_area_coefficients: {}                 # isotropic CdA per arm link [m^2], e.g. {link2: 0.007}; absent: 0
# Contact shapes, used only when a scenario has surfaces (docs/robot.md#collision-geometry); these are the defaults.
collision:
  tool_radius: 0.01                  # tool-tip sphere at the end effector [m]
  base_half_size: [0.06, 0.06, 0.03] # base box, base frame [m]
  rotor_radius: 0.127                # 10" propeller disc [m]
  link_radius: 0.015                 # arm link capsules [m]
