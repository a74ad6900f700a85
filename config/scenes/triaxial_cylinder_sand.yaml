# Drained triaxial compression in a cylindrical cell (docs/lab-tests.md, "The cylindrical cell"):
#   soil_dem labtest triaxial config/scenes/triaxial_cylinder_sand.yaml
# The sample of triaxial_sand.yaml (1000 spheres of 1.6-2.4 mm, the same materials, laws, loading
# and consolidation) in a cylinder of 28.2 mm diameter and height (the cube's 17.6 cm^3 and its
# height-to-width ratio of 1) instead of the 26 mm cube: the cylinder's radius is
# servo-controlled to hold the confining pressure, the two platens consolidate the sample and
# then close at the axial strain rate.
name: triaxial_cylinder_sand

materials:
  - {name: sand, density: 2650, youngs_modulus: 5.0e7, poisson_ratio: 0.25}
  - {name: platen, density: 7800, youngs_modulus: 5.0e7, poisson_ratio: 0.3}

interactions:
  - {materials: [sand, sand], normal: scaled_linear, restitution: 0.3, friction: 0.5, rolling_friction: 0.1}
  # Smooth platens and membrane: the cell carries normal stress only.
  - {materials: [sand, platen], normal: scaled_linear, restitution: 0.3, friction: 0.0}

domain: {min: [-0.03, -0.03, -0.02], max: [0.03, 0.03, 0.05]}

particles:
  - random:
      material: sand
      region: {cylinder: {base_center: [0, 0, 0.0012], radius: 0.0129, height: 0.0258}}
      grading: {uniform: {min_diameter: 0.0016, max_diameter: 0.0024}}
      count: 1000

walls:
  - {name: membrane, material: platen, cylinder: {axis_point: [0, 0, 0], axis_direction: [0, 0, 1], radius: 0.0141}}
  - {name: base, material: platen, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}
  - {name: cap, material: platen, plane: {point: [0, 0, 0.0282], normal: [0, 0, -1]}}

simulation:
  gravity: [0, 0, 0]
  time_step: {fraction_of_critical: 0.2}
  duration: 1.0      # not used by `soil_dem labtest` (the axial strain sets the loading time)
  seed: 1
  global_damping: 0.1
  threads: 0

labtest:
  kind: triaxial
  cell: {shape: cylinder, cylinder: membrane, bottom: base, top: cap}
  confining_pressures: [50.0e3, 100.0e3, 200.0e3]
  axial_strain_rate: 2.0
  max_axial_strain: 0.15
  record_strain_interval: 0.002
  residual_fraction: 0.2
  dilatancy_window: 0.01
  inertial_number_limit: 1.0e-3
  servo: {fraction: 0.05, max_speed: 0.25}
  consolidation: {friction: 0.0, global_damping: 0.5, tolerance: 0.01, kinetic_ratio: 1.0e-4, max_time: 1.0}
