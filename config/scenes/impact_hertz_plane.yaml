# Chung & Ooi (2011) case 2a: an aluminium-alloy sphere (R = 0.1 m) hits a rigid plane at
# 0.2 m/s. Expected: contact time 731 us, peak overlap 49.72 um, peak force 11.37 kN.
name: impact_hertz_plane
materials:
  - {name: aluminium, density: 2699, youngs_modulus: 7.0e10, poisson_ratio: 0.3}
  - {name: rigid, density: 7800, youngs_modulus: 1.0e30, poisson_ratio: 0.3}
interactions:
  - {materials: [aluminium, aluminium], normal: hertz, restitution: 1.0, friction: 0.0}
  - {materials: [aluminium, rigid], normal: hertz, restitution: 1.0, friction: 0.0}
domain: {min: [-0.5, -0.5, -0.01], max: [0.5, 0.5, 0.5]}
particles:
  - explicit:
      material: aluminium
      spheres:
        - {position: [0, 0, 0.1001], radius: 0.1, velocity: [0, 0, -0.2]}
walls:
  - {name: plane, material: rigid, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}
simulation:
  gravity: [0, 0, 0]
  time_step: {fraction_of_critical: 0.01}
  duration: 2.0e-3
outputs:
  timeseries: {file: timeseries.csv, interval: 1.0e-6, quantities: [time, wall_forces, max_overlap_ratio]}
