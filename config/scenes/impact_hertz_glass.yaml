# Chung & Ooi (2011) case 1a: two identical glass spheres, each at 10 m/s head-on, elastic.
# Expected: contact time 40.3 us, peak overlap 274.1 um, peak force 10.70 kN.
name: impact_hertz_glass
materials:
  - {name: glass, density: 2800, youngs_modulus: 4.8e10, poisson_ratio: 0.2}
interactions:
  - {materials: [glass, glass], normal: hertz, restitution: 1.0, friction: 0.0}
domain: {min: [-0.1, -0.1, -0.1], max: [0.1, 0.1, 0.1]}
particles:
  - explicit:
      material: glass
      spheres:
        - {position: [-0.0101, 0, 0], radius: 0.01, velocity: [10, 0, 0]}
        - {position: [0.0101, 0, 0], radius: 0.01, velocity: [-10, 0, 0]}
simulation:
  gravity: [0, 0, 0]
  time_step: {fraction_of_critical: 0.01}
  duration: 1.0e-4
outputs:
  traces: {file: traces.csv, interval: 1.0e-7, ids: [0, 1]}
