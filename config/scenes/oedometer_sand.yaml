# Confined (oedometric) compression of a sand-like sample (docs/lab-tests.md, seed 003):
#   soil_dem labtest oedometer config/scenes/oedometer_sand.yaml
# 400 spheres of 1.6-2.4 mm generated loose in a cylinder of 20 mm diameter, seated by the top
# plate at 2 % of the target force (with the grains' friction, damping 0.5: a loose sample), then
# loaded at 20 mm/s to 300 N (955 kPa, E/p about 520) and unloaded at the same speed. The
# size-scaled linear law is scale invariant (seed 000): the curve depends on the stiffness number
# E/p and the inertial number, not on the grain size, so the small grains stand for a sand of any
# size with the same E/p. The seed's 600 kN act on a rock aggregate in a far larger cylinder;
# only the stress and E/p carry over.
name: oedometer_sand

materials:
  - {name: sand, density: 2650, youngs_modulus: 5.0e8, poisson_ratio: 0.25}
  - {name: steel, density: 7800, youngs_modulus: 5.0e8, poisson_ratio: 0.3}

interactions:
  - {materials: [sand, sand], normal: scaled_linear, restitution: 0.3, friction: 0.5, rolling_friction: 0.1}
  # Smooth cylinder and plates: no wall friction, so the plates carry the same force.
  - {materials: [sand, steel], normal: scaled_linear, restitution: 0.3, friction: 0.0}

domain: {min: [-0.02, -0.02, -0.01], max: [0.02, 0.02, 0.05]}

particles:
  - random:
      material: sand
      region: {cylinder: {base_center: [0, 0, 0.0012], radius: 0.0088, height: 0.0236}}
      grading: {uniform: {min_diameter: 0.0016, max_diameter: 0.0024}}
      count: 400

walls:
  - {name: ring, material: steel, cylinder: {axis_point: [0, 0, 0], axis_direction: [0, 0, 1], radius: 0.010}}
  - {name: base, material: steel, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}
  - {name: plate, material: steel, plane: {point: [0, 0, 0.026], normal: [0, 0, -1]}}

simulation:
  gravity: [0, 0, 0]
  time_step: {fraction_of_critical: 0.2}
  duration: 1.0      # not used by `soil_dem labtest` (the target force ends the loading)
  seed: 1
  global_damping: 0.1
  threads: 0

labtest:
  kind: oedometer
  cylinder: ring
  bottom: base
  top: plate
  plate_speed: 0.02          # m/s (20 mm/s)
  target_force: 300.0        # N
  seating_force_fraction: 0.02
  unload_force_fraction: 0.01
  record_strain_interval: 2.0e-4
  tangent_stress_fractions: [0.25, 0.5, 0.75]
  modulus_window: 0.1
  unload_window: 0.5
  k0_stress_fraction: 0.2
  inertial_number_limit: 1.0e-3
  servo: {fraction: 0.05, max_speed: 0.5}
  consolidation: {global_damping: 0.5, tolerance: 0.1, kinetic_ratio: 1.0e-2, check_interval: 2.0e-4, max_time: 1.0}
