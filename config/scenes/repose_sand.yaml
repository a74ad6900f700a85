# Angle of repose of a sand-like material by a lifted tube (docs/lab-tests.md, "Angle of repose"):
#   soil_dem labtest repose config/scenes/repose_sand.yaml
# 1000 spheres of 1.6-2.4 mm rained into a steel tube of 22 mm diameter (11 grains across) standing
# on a rough floor, a column about 23 mm high; the tube is lifted at 10 mm/s (inertial number about
# 0.03), the grains flow out into a heap, and once it is still the flank's slope is fitted in 8
# sectors, for three seeds. The grains' rolling friction stands for the angular shape of sand
# grains that spheres lack. The linear contacts are soft (overlap under the column's weight about
# 0.3 % of a diameter) for a long time step: the angle depends on the friction, the rolling
# friction and the lift's inertial number, hardly on the stiffness while the overlaps are small.
name: repose_sand

materials:
  - {name: sand, density: 2650, youngs_modulus: 5.0e7, poisson_ratio: 0.25}
  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.3}
  - {name: rough_base, density: 2650, youngs_modulus: 5.0e7, poisson_ratio: 0.25}

interactions:
  - {materials: [sand, sand], normal: linear, normal_stiffness: 500, restitution: 0.3, friction: 0.5, rolling_friction: 0.1}
  # The tube: smooth-ish steel.
  - {materials: [sand, steel], normal: linear, normal_stiffness: 500, restitution: 0.3, friction: 0.2}
  # The floor: a roughened base (sand glued on a plate) that keeps the heap's foot from sliding.
  - {materials: [sand, rough_base], normal: linear, normal_stiffness: 500, restitution: 0.3, friction: 0.6, rolling_friction: 0.3}

domain: {min: [-0.05, -0.05, -0.002], max: [0.05, 0.05, 0.08]}

particles:
  - random:
      material: sand
      region: {cylinder: {base_center: [0, 0, 0.0012], radius: 0.0096, height: 0.06}}
      grading: {uniform: {min_diameter: 0.0016, max_diameter: 0.0024}}
      count: 1000

walls:
  - {name: floor, material: rough_base, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}

simulation:
  gravity: [0, 0, -9.81]
  time_step: {fraction_of_critical: 0.2}
  duration: 1.0      # not used by `soil_dem labtest` (the lift and the settling end the test)
  seed: 1
  threads: 0

# The tube's fill: the grains fall into it and settle.
deposition: {kinetic_energy_per_particle: 1.0e-13, max_time: 1.0, check_interval: 0.01}

labtest:
  kind: repose
  floor: floor
  material: steel
  centre: [0, 0]
  radius: 0.011              # m, inner
  height: 0.06               # m
  facets: 48
  lift_speed: 0.01           # m/s
  lift_clearance: 2          # mean diameters above the fill at the lift's end
  min_particles_across: 10
  kinetic_ratio: 1.0e-5      # settled: translational kinetic energy per grain below 1e-5 m g d
  settle_max_time: 5.0       # s
  check_interval: 0.01       # s
  sectors: 8
  bin_width: 0               # one mean diameter
  toe_height: 1.5            # mean diameters
  fit_from: 0.2              # fractions of each sector's foot radius
  fit_to: 0.8
  seeds: [1, 2, 3]
  inertial_number_limit: 0.05
  refuse_dynamic: false
