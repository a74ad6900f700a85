# A sphere on a 20 degree incline (gravity tilted; the plane stays z = 0). Free rotation and
# mu = 0.8: it rolls without slipping, a = 5/7 g sin(theta) = 2.40 m/s^2 along +x.
# Set interactions.0.rolling_friction=0.5 (> tan 20 deg = 0.364) and it is held instead.
name: incline_rolling
materials:
  - {name: ball, density: 2600, youngs_modulus: 1.0e7, poisson_ratio: 0.3}
interactions:
  - {materials: [ball, ball], normal: hertz, restitution: 0.3, friction: 0.8, rolling_friction: 0.0}
domain: {min: [-1, -1, -0.01], max: [2, 1, 1]}
particles:
  - explicit:
      material: ball
      spheres:
        - {position: [0, 0, 0.00499], radius: 0.005}
walls:
  - {name: incline, material: ball, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}
simulation:
  gravity: [3.3552, 0, -9.2184]
  time_step: {fraction_of_critical: 0.1}
  duration: 0.5
outputs:
  traces: {file: traces.csv, interval: 0.01, ids: [0]}
