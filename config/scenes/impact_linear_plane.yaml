# A sphere on a plane with the linear spring-dashpot law, restitution 0.7. Closed forms:
# t_c = pi / sqrt(k/m - (c/2m)^2), e = exp(-c t_c / 2m).
name: impact_linear_plane
materials:
  - {name: ball, density: 2500, youngs_modulus: 1.0e8, poisson_ratio: 0.25}
  - {name: floor, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.3}
interactions:
  - {materials: [ball, ball], normal: linear, normal_stiffness: 1.0e5, restitution: 0.7, friction: 0.0}
  - {materials: [ball, floor], normal: linear, normal_stiffness: 1.0e5, restitution: 0.7, friction: 0.0}
domain: {min: [-0.1, -0.1, -0.01], max: [0.1, 0.1, 0.2]}
particles:
  - explicit:
      material: ball
      spheres:
        - {position: [0, 0, 0.0101], radius: 0.01, velocity: [0, 0, -1]}
walls:
  - {name: floor, material: floor, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}
simulation:
  gravity: [0, 0, 0]
  time_step: {fraction_of_critical: 0.02}
  duration: 5.0e-3
outputs:
  traces: {file: traces.csv, interval: 1.0e-5, ids: [0]}
