# Biaxial (plane-strain) compression of the sample of triaxial_sand.yaml (docs/lab-tests.md):
#   soil_dem labtest biaxial config/scenes/biaxial_sand.yaml
# The sample is consolidated isotropically; for the loading the y faces stop (e2 = 0).
# 1000 spheres of 1.6-2.4 mm, generated loose in a 26 mm cubic cell whose six faces then
# consolidate them (frictionless, for a dense sample) to each confining pressure; the axial
# loading follows at 2 /s. The size-scaled linear law (Obermayr & Dressler n.d., eq. 1) is scale
# invariant: the curves depend on the stiffness number E/p and the inertial number, not on the
# grain size, so the small grains stand for sand of any size with the same E/p.
name: biaxial_sand

materials:
  - {name: sand, density: 2650, youngs_modulus: 5.0e7, poisson_ratio: 0.25}
  - {name: platen, density: 7800, youngs_modulus: 5.0e7, poisson_ratio: 0.3}

interactions:
  - {materials: [sand, sand], normal: scaled_linear, restitution: 0.3, friction: 0.5, rolling_friction: 0.1}
  # Smooth platens and sides: the cell's faces carry normal stress only.
  - {materials: [sand, platen], normal: scaled_linear, restitution: 0.3, friction: 0.0}

domain: {min: [-0.02, -0.02, -0.02], max: [0.054, 0.054, 0.054]}

particles:
  - random:
      material: sand
      region: {box: {min: [0.0012, 0.0012, 0.0012], max: [0.0248, 0.0248, 0.0248]}}
      grading: {uniform: {min_diameter: 0.0016, max_diameter: 0.0024}}
      count: 1000

walls:
  - {name: cell, material: platen, box: {min: [0, 0, 0], max: [0.026, 0.026, 0.026]}}

simulation:
  gravity: [0, 0, 0]
  time_step: {fraction_of_critical: 0.2}
  duration: 1.0      # not used by `soil_dem labtest` (the axial strain sets the loading time)
  seed: 1
  global_damping: 0.1
  threads: 0

labtest:
  kind: biaxial
  cell: cell
  confining_pressures: [50.0e3, 100.0e3, 200.0e3]
  axial_strain_rate: 2.0
  max_axial_strain: 0.15
  record_strain_interval: 0.002
  residual_fraction: 0.2
  dilatancy_window: 0.01
  inertial_number_limit: 1.0e-3
  servo: {fraction: 0.05, max_speed: 0.25}
  consolidation: {friction: 0.0, global_damping: 0.5, tolerance: 0.01, kinetic_ratio: 1.0e-4, max_time: 1.0}
