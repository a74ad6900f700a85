# Dynamic torsional shear of a sand-like sample (docs/lab-tests.md, seed 004):
#   soil_dem labtest torsional_shear config/scenes/torsional_shear_sand.yaml
# 500 spheres of 1.6-2.4 mm generated loose in a cylinder of 20 mm diameter (10 grains across),
# seated by the top platen at 100 kPa (without grain friction and with damping 0.5 first: a dense
# sample), then turned harmonically at 50 Hz, three cycles at each shear strain amplitude; the
# last cycle of each gives G and D. The platens are rough (friction 1.5 against the grains) so
# that they carry the torque; the cylinder is smooth (a membrane's role: it must not resist the
# twist). The size-scaled linear law is scale invariant (seed 000): G / p and D depend on E/p,
# the friction and the inertial number, not on the grain size.
name: torsional_shear_sand

materials:
  - {name: sand, density: 2650, youngs_modulus: 5.0e8, poisson_ratio: 0.25}
  - {name: platen, density: 7800, youngs_modulus: 5.0e8, poisson_ratio: 0.3}
  - {name: membrane, density: 7800, youngs_modulus: 5.0e8, poisson_ratio: 0.3}

interactions:
  - {materials: [sand, sand], normal: scaled_linear, restitution: 0.3, friction: 0.5, rolling_friction: 0.1}
  - {materials: [sand, platen], normal: scaled_linear, restitution: 0.3, friction: 1.5}
  - {materials: [sand, membrane], normal: scaled_linear, restitution: 0.3, friction: 0.0}

domain: {min: [-0.02, -0.02, -0.01], max: [0.02, 0.02, 0.05]}

particles:
  - random:
      material: sand
      region: {cylinder: {base_center: [0, 0, 0.0012], radius: 0.0088, height: 0.0296}}
      grading: {uniform: {min_diameter: 0.0016, max_diameter: 0.0024}}
      count: 500

walls:
  - {name: ring, material: membrane, cylinder: {axis_point: [0, 0, 0], axis_direction: [0, 0, 1], radius: 0.010}}
  - {name: base, material: platen, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}
  - {name: cap, material: platen, plane: {point: [0, 0, 0.032], normal: [0, 0, -1]}}

simulation:
  gravity: [0, 0, 0]
  time_step: {fraction_of_critical: 0.2}
  duration: 1.0      # not used by `soil_dem labtest` (the cycles end the test)
  seed: 1
  global_damping: 0.1   # seating only: the cycles run without global damping
  threads: 0

labtest:
  kind: torsional_shear
  cylinder: ring
  bottom: base
  top: cap
  vertical_stress: 1.0e5              # Pa
  shear_strain_amplitudes: [1.0e-4, 1.0e-3, 5.0e-3]
  frequency: 50.0                     # Hz
  cycles: 3
  analysed_cycles: 1
  records_per_cycle: 64
  radius_fraction: 0.6667             # R_eq = 2 R / 3
  frequency_ratio_limit: 0.1
  min_particles_across: 8
  inertial_number_limit: 1.0e-3
  servo: {fraction: 0.05, max_speed: 0.5}
  consolidation: {friction: 0.0, global_damping: 0.5, tolerance: 0.05, kinetic_ratio: 1.0e-3, check_interval: 2.0e-4, max_time: 1.0}
