# The standard "settle" scene (the peer benchmark shared with other DEM engines, kept outside this
# repository; `soil_dem bench settle`): 10,000 glass-like spheres,
# R = 5 mm, released from a loose jittered lattice into a box and settled under gravity.
name: settle
materials:
  - {name: glass, density: 2600, youngs_modulus: 1.0e7, poisson_ratio: 0.3}
interactions:
  - {materials: [glass, glass], normal: hertz, restitution: 0.5, friction: 0.5}
domain: {min: [-0.011, -0.011, -0.011], max: [0.231, 0.231, 0.572]}
particles:
  - lattice:
      material: glass
      region: {min: [0, 0, 0], max: [0.22, 0.22, 0.275]}
      radius: 0.005
      spacing: 0.011
      jitter: 0.00025
      counts: [20, 20, 25]
walls:
  - name: box
    material: glass
    box: {min: [0, 0, 0], max: [0.22, 0.22, 0.286], faces: [xmin, xmax, ymin, ymax, zmin]}
simulation:
  gravity: [0, 0, -9.81]
  time_step: {dt: 8.8e-5}
  duration: 0.44
  seed: 12345
outputs:
  timeseries:
    file: timeseries.csv
    interval: 0.01
    quantities: [time, kinetic_energy, gravitational_energy, elastic_energy, damping_dissipation,
                 friction_dissipation, energy_balance, contact_count, coordination_number,
                 wall_forces]
  traces: {file: traces.csv, interval: 0.01, ids: [0, 4999, 9999]}
  frames: {file: frames.h5, interval: 0.11, contacts: true, compression: 4}
